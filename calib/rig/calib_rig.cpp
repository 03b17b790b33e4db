// The rig frame, the ST plane and rectangle, the homographies and RIG.json (calib_rig.hpp).
#include "calib_rig.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "lf/error.hpp"
#include "lf/image.hpp"

namespace lf {

namespace {

Vec3 row_of(const Mat3& m, int r) { return Vec3(m[0][r], m[1][r], m[2][r]); }
Mat3 from_rows(const Vec3& a, const Vec3& b, const Vec3& c) {
  return glm::transpose(Mat3(a, b, c));
}
Vec3 orthogonal_part(const Vec3& v, const Vec3& unit) { return v - glm::dot(v, unit) * unit; }

// Eigen-decomposition of the centres' scatter: eigenvectors (rows, largest eigenvalue first).
void scatter(const std::vector<Vec3>& p, const Vec3& mean, cv::Vec3d* values, cv::Matx33d* vecs) {
  cv::Matx33d s = cv::Matx33d::zeros();
  for (const Vec3& q : p) {
    const cv::Vec3d d(q.x - mean.x, q.y - mean.y, q.z - mean.z);
    s += d * d.t();
  }
  cv::Mat val, vec;
  cv::eigen(cv::Mat(s), val, vec);
  *values = cv::Vec3d(val.at<double>(0), val.at<double>(1), val.at<double>(2));
  *vecs = cv::Matx33d(vec);
}

// Whether camera `e` sees rig point `p`: in front of it, its projection inside the image, and
// the distortion model invertible there (undistort() finds the same point again). A model that
// the shots do not constrain toward the image's corners (a large k3 from a few shots) can fold
// over there; a point whose image lies in the fold is not seen, one elsewhere is, however the
// rest of the border behaves.
bool sees(const RigCameraEntry& e, const Vec3& p) {
  const auto c = to_camera(e.model, p);
  if (!c || !(c->z > 0.0)) return false;
  const Vec2 n(c->x / c->z, c->y / c->z);
  const Vec2 d = distort(e.model.distortion, n);
  const Vec2 px = to_pixel(e.model.intrinsics, d);
  if (!(px.x >= -0.5 && px.x <= e.width - 0.5 && px.y >= -0.5 && px.y <= e.height - 0.5))
    return false;
  const auto back = undistort(e.model.distortion, d);
  return back && glm::length(*back - n) <= 1e-6 * (1.0 + glm::length(n));
}

void put(std::ostringstream& s, double v) {
  LF_CHECK(std::isfinite(v), "non-finite value in RIG.json");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  s << buf;
}

// A 3x3 matrix as rows of numbers: [[m(0,0), m(0,1), m(0,2)], ...].
template <typename At>
void put_matrix(std::ostringstream& s, At at) {
  s << "[";
  for (int r = 0; r < 3; ++r) {
    s << (r ? ", [" : "[");
    for (int c = 0; c < 3; ++c) {
      if (c) s << ", ";
      put(s, at(r, c));
    }
    s << "]";
  }
  s << "]";
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", ch);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

}  // namespace

void st_homography(const CameraModel& cam, double depth, double hw, double hh, int w, int h,
                   double out[3][3]) {
  const auto k = camera_matrix(cam.intrinsics);
  const cv::Matx33d km(k[0][0], k[0][1], k[0][2], k[1][0], k[1][1], k[1][2], k[2][0], k[2][1],
                       k[2][2]);
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = cam.rotation[j][i];
  const Vec3 t = Vec3(0, 0, -depth) - cam.center;
  const cv::Matx33d plane(1, 0, t.x, 0, 1, t.y, 0, 0, t.z);  // columns e1, e2, -D e3 - C
  const cv::Matx33d plane_to_pixel = km * r * plane;
  const cv::Matx33d to_texel(w / (2 * hw), 0, w / 2.0, 0, -h / (2 * hh), h / 2.0, 0, 0, 1);
  const cv::Matx33d corner_to_opencv(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1);
  cv::Matx33d m = to_texel * plane_to_pixel.inv() * corner_to_opencv;
  if (m(2, 2) != 0.0) m *= 1.0 / m(2, 2);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = m(i, j);
}

RigFrame fit_rig_frame(const CalibProblem& problem, const CalibSolution& solution, int rows,
                       int cols, const RigFrameOptions& options) {
  const size_t n = problem.cameras.size();
  if (rows < 1 || cols < 1 || size_t(rows) * cols != n) {
    throw Error("the grid " + std::to_string(rows) + "x" + std::to_string(cols) + " needs " +
                std::to_string(rows * cols) + " cameras, the calibration has " + std::to_string(n));
  }
  LF_CHECK(solution.cameras.size() == n, "solution camera count");
  RigFrame rig;
  rig.rows = rows;
  rig.cols = cols;
  rig.board = problem.board;
  rig.rms_px = solution.rms_px;
  rig.warnings = solution.warnings;

  std::vector<Vec3> centres;
  Vec3 mean(0.0), view(0.0);
  for (const CalibCameraResult& c : solution.cameras) {
    centres.push_back(c.model.center);
    mean += c.model.center;
    view += row_of(c.model.rotation, 2);  // the camera's z axis (viewing direction)
  }
  mean /= double(n);
  view = glm::normalize(view);
  cv::Vec3d values;
  cv::Matx33d vecs;
  scatter(centres, mean, &values, &vecs);
  const Vec3 major(vecs(0, 0), vecs(0, 1), vecs(0, 2));
  const Vec3 minor(vecs(2, 0), vecs(2, 1), vecs(2, 2));
  const bool collinear = rows == 1 || cols == 1 || values[1] <= 1e-9 * values[0];
  Vec3 z;
  if (n == 1) {
    z = -view;
  } else if (collinear) {
    z = -glm::normalize(orthogonal_part(view, major));
  } else {
    z = glm::dot(minor, view) > 0 ? -minor : minor;
  }
  // Grid directions: the centres weighted by their (centred) column and row.
  Vec3 along_cols(0.0), along_rows(0.0);
  for (size_t i = 0; i < n; ++i) {
    along_cols += (double(int(i) % cols) - (cols - 1) / 2.0) * (centres[i] - mean);
    along_rows += (double(int(i) / cols) - (rows - 1) / 2.0) * (centres[i] - mean);
  }
  Vec3 x, y;
  if (cols > 1) {
    x = glm::normalize(orthogonal_part(along_cols, z));
    y = glm::cross(z, x);
  } else if (rows > 1) {
    y = -glm::normalize(orthogonal_part(along_rows, z));
    x = glm::cross(y, z);
  } else {
    x = glm::normalize(orthogonal_part(row_of(solution.cameras[0].model.rotation, 0), z));
    y = glm::cross(z, x);
  }
  rig.origin = mean;
  rig.axes = from_rows(x, y, z);

  for (size_t i = 0; i < n; ++i) {
    const CalibCameraResult& s = solution.cameras[i];
    RigCameraEntry e;
    e.name = problem.cameras[i].name;
    e.row = int(i) / cols;
    e.col = int(i) % cols;
    e.width = problem.cameras[i].width;
    e.height = problem.cameras[i].height;
    e.model = s.model;
    e.model.center = rig.axes * (s.model.center - mean);
    e.model.rotation = s.model.rotation * glm::transpose(rig.axes);
    e.rms_px = s.rms_px;
    e.detections = s.detections;
    e.sigma_fx = s.sigma_fx;
    e.sigma_fy = s.sigma_fy;
    e.sigma_cx = s.sigma_cx;
    e.sigma_cy = s.sigma_cy;
    e.sigma_center_m = s.sigma_center_m;
    e.lens = s.lens;
    e.lens_reason = s.lens_reason;
    rig.cameras.push_back(e);
  }
  for (const Pose& b : solution.boards) {
    Pose p;
    p.rotation = rig.axes * b.rotation;
    p.translation = rig.axes * (b.translation - mean);
    rig.boards.push_back(p);
  }

  // The ST plane: the median board-centre depth unless given.
  rig.st_depth = options.st_depth;
  if (!(rig.st_depth > 0.0)) {
    const BoardSpec& b = problem.board;
    const Vec3 centre_b((b.cols - 1) * b.square / 2.0, (b.rows - 1) * b.square / 2.0, 0.0);
    std::vector<double> depths;
    for (const BoardDetection& d : problem.detections)
      depths.push_back(-rig.boards[size_t(d.shot)].apply(centre_b).z);
    LF_CHECK(!depths.empty(), "no detections for the ST depth");
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    rig.st_depth = depths[depths.size() / 2];
    if (!(rig.st_depth > 0.0))
      throw Error("the boards' median depth is not in front of the rig; give --st-depth");
  }
  rig.view_width = options.view_width > 0 ? options.view_width : rig.cameras[0].width;
  rig.view_height = options.view_height > 0 ? options.view_height : rig.cameras[0].height;

  // The ST rectangle: the largest centred one (the view's aspect) inside every camera's view.
  const double aspect = double(rig.view_width) / rig.view_height;
  for (const RigCameraEntry& e : rig.cameras) {
    if (!sees(e, Vec3(0, 0, -rig.st_depth))) {
      throw Error("camera " + e.name + " does not see the centre of the ST plane (z = -" +
                  std::to_string(rig.st_depth) + " m in the rig frame)");
    }
  }
  auto all_see = [&](double hh) {
    const double hw = hh * aspect;
    const int m = 24;
    for (int i = 0; i <= m; ++i) {
      const double a = -1.0 + 2.0 * i / m;
      const Vec3 pts[4] = {Vec3(a * hw, hh, -rig.st_depth), Vec3(a * hw, -hh, -rig.st_depth),
                           Vec3(hw, a * hh, -rig.st_depth), Vec3(-hw, a * hh, -rig.st_depth)};
      for (const RigCameraEntry& e : rig.cameras)
        for (const Vec3& p : pts)
          if (!sees(e, p)) return false;
    }
    return true;
  };
  double lo = 0.0, hi = rig.st_depth;
  while (all_see(hi) && hi < 1e3 * rig.st_depth) hi *= 2.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (all_see(mid) ? lo : hi) = mid;
  }
  if (!(lo > 0.0)) throw Error("no ST rectangle is seen by every camera");
  rig.half_height = lo;
  rig.half_width = lo * aspect;
  for (RigCameraEntry& e : rig.cameras) {
    st_homography(e.model, rig.st_depth, rig.half_width, rig.half_height, rig.view_width,
                  rig.view_height, e.homography);
  }
  return rig;
}

std::string rig_json_text(const RigFrame& rig) {
  std::ostringstream s;
  s << "{\n  \"format\": \"lfedit-rig\",\n";
  s << "  \"grid\": {\"rows\": " << rig.rows << ", \"cols\": " << rig.cols << "},\n";
  s << "  \"st\": {\"depth\": ";
  put(s, rig.st_depth);
  s << ", \"half_width\": ";
  put(s, rig.half_width);
  s << ", \"half_height\": ";
  put(s, rig.half_height);
  s << "},\n  \"view_size\": {\"width\": " << rig.view_width << ", \"height\": " << rig.view_height
    << "},\n  \"calibration_rms_px\": ";
  put(s, rig.rms_px);
  s << ",\n  \"board\": {\"cols\": " << rig.board.cols << ", \"rows\": " << rig.board.rows
    << ", \"square\": ";
  put(s, rig.board.square);
  s << "},\n  \"cameras\": [";
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const RigCameraEntry& e = rig.cameras[i];
    const CameraModel& m = e.model;
    s << (i ? ",\n" : "\n") << "    {\"name\": " << quoted(e.name)
      << ", \"image\": " << quoted(e.name + ".png") << ", \"row\": " << e.row
      << ", \"col\": " << e.col << ",\n     \"position\": [";
    put(s, m.center.x);
    s << ", ";
    put(s, m.center.y);
    s << "],\n     \"homography\": ";
    put_matrix(s, [&](int r, int c) { return e.homography[r][c]; });
    s << ",\n     \"intrinsics\": {\"fx\": ";
    put(s, m.intrinsics.fx);
    s << ", \"fy\": ";
    put(s, m.intrinsics.fy);
    s << ", \"cx\": ";
    put(s, m.intrinsics.cx);
    s << ", \"cy\": ";
    put(s, m.intrinsics.cy);
    s << "},\n     \"distortion\": [";
    for (size_t k = 0; k < 5; ++k) {
      if (k) s << ", ";
      put(s, m.distortion.k[k]);
    }
    s << "],\n     \"center\": [";
    put(s, m.center.x);
    s << ", ";
    put(s, m.center.y);
    s << ", ";
    put(s, m.center.z);
    s << "],\n     \"rotation\": ";
    put_matrix(s, [&](int r, int c) { return m.rotation[c][r]; });
    s << ",\n     \"rms_px\": ";
    put(s, e.rms_px);
    s << ", \"detections\": " << e.detections << ",\n     \"sigma\": {\"fx\": ";
    put(s, e.sigma_fx);
    s << ", \"fy\": ";
    put(s, e.sigma_fy);
    s << ", \"cx\": ";
    put(s, e.sigma_cx);
    s << ", \"cy\": ";
    put(s, e.sigma_cy);
    s << ", \"center_m\": ";
    put(s, e.sigma_center_m);
    s << "},\n     \"lens\": {\"model\": \"" << lens_model_name(e.lens)
      << "\", \"reason\": " << quoted(e.lens_reason) << "}}";
  }
  s << "\n  ]\n}\n";
  return s.str();
}

void write_rig_json(const std::filesystem::path& file, const RigFrame& rig) {
  write_file_atomic(file, rig_json_text(rig));
}

}  // namespace lf
