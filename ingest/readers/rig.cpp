// The rig reader: raw camera images plus the homographies that rectify each onto the ST plane
// (schema in lf/readers.hpp). Each image is warped, premultiplied, with a windowed-sinc filter,
// and all views are cropped to the part of the ST rectangle every camera sees. A camera with a
// lens distortion is undistorted and rectified in one resampling: every ST texel is traced back
// through the homography and the distortion to its point in the raw image, sampled once there.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "capture.hpp"
#include "lf/camera.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "parallel.hpp"

namespace lf {

namespace fs = std::filesystem;
using detail::JsonFields;
using json = JsonFields::json;

namespace {

// Condition numbers above this mean the homography has lost a dimension (det ~ 0) as far as
// double precision goes.
constexpr double kMaxCondition = 1e12;

struct RigCamera {
  std::string name;
  std::string field;  // "cameras[3]", how errors name it
  fs::path image;
  fs::path matte;  // empty without --alpha
  int row = 0;
  int col = 0;
  std::array<double, 2> position{};
  cv::Matx33d h;  // image corner-pixel coordinates -> ST texel coordinates, unit norm
  cv::Matx33d h_inv;
  double condition = 0.0;
  int width = 0;  // image size
  int height = 0;
  bool has_alpha = false;
  // The lens (optional fields): with a non-zero distortion the homography acts on undistorted
  // camera points and `undistort` is set.
  bool has_intrinsics = false;
  bool undistort = false;
  Intrinsics intrinsics;
  Distortion distortion;
  std::optional<double> rms_px;
  std::string lens;  // "lens.model" when given
};

// Errors of a camera's own fields: "RIG.json: cameras[3].FIELD: camera NAME: what".
[[noreturn]] void fail_camera(const JsonFields& f, const RigCamera& cam, const std::string& field,
                              const std::string& what) {
  f.fail(cam.field + "." + field, "camera " + cam.name + ": " + what);
}

double camera_number(const JsonFields& f, const RigCamera& cam, const json& j,
                     const std::string& field) {
  if (!j.is_number() || !std::isfinite(j.get<double>()))
    fail_camera(f, cam, field, "expected a finite number, got " + JsonFields::found(j));
  return j.get<double>();
}

double camera_nonnegative(const JsonFields& f, const RigCamera& cam, const json& j,
                          const std::string& field) {
  const double v = camera_number(f, cam, j, field);
  if (!(v >= 0.0)) fail_camera(f, cam, field, "must not be negative, got " + JsonFields::found(j));
  return v;
}

std::vector<double> camera_numbers(const JsonFields& f, const RigCamera& cam, const json& j,
                                   const std::string& field, size_t n) {
  const std::string expected = "expected an array of " + std::to_string(n) + " numbers";
  if (!j.is_array()) fail_camera(f, cam, field, expected + ", got " + JsonFields::found(j));
  if (j.size() != n) {
    fail_camera(
        f, cam, field,
        expected + ", got " + std::to_string(j.size()) + " element" + (j.size() == 1 ? "" : "s"));
  }
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i)
    out.push_back(camera_number(f, cam, j[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

const json& camera_object(const JsonFields& f, const RigCamera& cam, const json& c,
                          const char* key) {
  const json& j = c[key];
  if (!j.is_object()) fail_camera(f, cam, key, "expected an object, got " + JsonFields::found(j));
  return j;
}

// The optional lens and calibration fields of camera `c` (schema in lf/readers.hpp).
void read_lens(const JsonFields& f, const json& c, RigCamera& cam) {
  if (f.has(c, "intrinsics")) {
    const json& k = camera_object(f, cam, c, "intrinsics");
    auto get = [&](const char* key) {
      const std::string field = std::string("intrinsics.") + key;
      if (!k.contains(key)) fail_camera(f, cam, field, "missing field");
      return camera_number(f, cam, k[key], field);
    };
    cam.intrinsics.fx = get("fx");
    cam.intrinsics.fy = get("fy");
    cam.intrinsics.cx = get("cx");
    cam.intrinsics.cy = get("cy");
    for (const auto& [key, v] :
         {std::pair{"fx", cam.intrinsics.fx}, std::pair{"fy", cam.intrinsics.fy}}) {
      if (!(v > 0.0)) {
        fail_camera(f, cam, std::string("intrinsics.") + key,
                    "the focal length must be positive, got " + JsonFields::found(k[key]));
      }
    }
    cam.has_intrinsics = true;
  }
  if (f.has(c, "distortion")) {
    if (!cam.has_intrinsics) {
      fail_camera(f, cam, "distortion",
                  "needs \"intrinsics\" (the distortion acts on normalized coordinates)");
    }
    const auto d = camera_numbers(f, cam, c["distortion"], "distortion", 5);
    std::copy(d.begin(), d.end(), cam.distortion.k.begin());
    cam.undistort = !cam.distortion.is_zero();
  }
  if (f.has(c, "center")) camera_numbers(f, cam, c["center"], "center", 3);
  if (f.has(c, "rotation")) {
    const json& j = c["rotation"];
    std::vector<double> r;
    if (j.is_array() && !j.empty() && j[0].is_array()) {
      if (j.size() != 3) {
        fail_camera(f, cam, "rotation",
                    "expected 3 rows of 3 numbers, got " + std::to_string(j.size()) + " rows");
      }
      for (size_t i = 0; i < 3; ++i) {
        const auto row = camera_numbers(f, cam, j[i], "rotation[" + std::to_string(i) + "]", 3);
        r.insert(r.end(), row.begin(), row.end());
      }
    } else {
      r = camera_numbers(f, cam, j, "rotation", 9);  // also 9 numbers, row-major
    }
    // A rotation: orthonormal rows, determinant +1 (to what a printed calibration keeps).
    double worst = 0.0;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        double dot = 0.0;
        for (int i = 0; i < 3; ++i) dot += r[size_t(a * 3 + i)] * r[size_t(b * 3 + i)];
        worst = std::max(worst, std::abs(dot - (a == b ? 1.0 : 0.0)));
      }
    }
    const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                       r[2] * (r[3] * r[7] - r[4] * r[6]);
    if (!(worst <= 1e-4) || !(det > 0.0)) {
      std::ostringstream m;
      m << "not a rotation (largest entry of R R^T - I is " << worst << ", determinant " << det
        << ")";
      fail_camera(f, cam, "rotation", m.str());
    }
  }
  if (f.has(c, "rms_px")) cam.rms_px = camera_nonnegative(f, cam, c["rms_px"], "rms_px");
  if (f.has(c, "lens")) {
    // The distortion model calib fitted, and why: reported, not needed.
    const json& lens = camera_object(f, cam, c, "lens");
    if (!lens.contains("model") || !lens["model"].is_string())
      fail_camera(f, cam, "lens.model", "expected one of \"k1\", \"k1k2\", \"k1k2p\", \"full\"");
    const std::string model = lens["model"].get<std::string>();
    if (model != "k1" && model != "k1k2" && model != "k1k2p" && model != "full")
      fail_camera(f, cam, "lens.model",
                  "expected one of \"k1\", \"k1k2\", \"k1k2p\", \"full\", got \"" + model + "\"");
    if (lens.contains("reason") && !lens["reason"].is_string())
      fail_camera(f, cam, "lens.reason",
                  "expected a string, got " + JsonFields::found(lens["reason"]));
    cam.lens = model;
  }
  if (f.has(c, "sigma")) {
    const json& sigma = camera_object(f, cam, c, "sigma");
    for (const char* key : {"fx", "fy", "cx", "cy", "center_m"}) {
      if (sigma.contains(key)) camera_nonnegative(f, cam, sigma[key], std::string("sigma.") + key);
    }
  }
}

// Where ST texel point (s, t) (corner convention) lies in camera `cam`'s raw image (corner
// convention): through the inverse homography to the (undistorted) camera point, then, for a
// camera with a distortion, through the lens model. `camera_point` receives the point before
// the distortion.
Vec2 raw_point(const RigCamera& cam, double s, double t, Vec2* camera_point = nullptr) {
  const cv::Vec3d p = cam.h_inv * cv::Vec3d(s, t, 1.0);
  const Vec2 q(p[0] / p[2], p[1] / p[2]);
  if (camera_point) *camera_point = q;
  if (!cam.undistort) return q;
  const Vec2 n = to_normalized(cam.intrinsics, opencv_point(q));
  return corner_point(to_pixel(cam.intrinsics, distort(cam.distortion, n)));
}

cv::Matx33d read_homography(const JsonFields& f, const json& cam, const std::string& at) {
  const std::string path = at + ".homography";
  const json& j = f.field(cam, at, "homography");
  std::vector<double> v;
  if (j.is_array() && !j.empty() && j[0].is_array()) {
    if (j.size() != 3) {
      f.fail(path, "expected 3 rows of 3 numbers, got " + std::to_string(j.size()) + " rows");
    }
    for (size_t r = 0; r < 3; ++r) {
      const auto row = f.numbers(j[r], path + "[" + std::to_string(r) + "]", 3);
      v.insert(v.end(), row.begin(), row.end());
    }
  } else {
    v = f.numbers(j, path, 9);  // also accepts 9 numbers, row-major
  }
  return cv::Matx33d(v.data());
}

// Checks a homography and fills h (unit norm), h_inv and condition; errors name the field.
void check_homography(const JsonFields& f, RigCamera& cam, cv::Matx33d h, int width, int height) {
  const std::string path = cam.field + ".homography";
  const double norm = cv::norm(h);
  if (!(norm > 0.0) || !std::isfinite(norm)) f.fail(path, "camera " + cam.name + ": is zero");
  h *= 1.0 / norm;
  cv::Matx31d w;
  cv::SVD::compute(h, w, cv::SVD::NO_UV);
  cam.condition = w(2) > 0.0 ? w(0) / w(2) : std::numeric_limits<double>::infinity();
  if (!(cam.condition <= kMaxCondition)) {
    std::ostringstream s;
    s << "camera " << cam.name << ": the homography is singular or ill-conditioned (condition "
      << "number " << cam.condition << ", determinant " << cv::determinant(h)
      << " at unit norm; at most " << kMaxCondition << " is accepted)";
    f.fail(path, s.str());
  }
  cam.h = h;
  cam.h_inv = h.inv();
  // The preimage's homogeneous w is affine in (s, t), so its sign over the ST rectangle is
  // decided at the corners: a change of sign means the horizon crosses the rectangle.
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const double s : {0.0, double(width)}) {
    for (const double t : {0.0, double(height)}) {
      const double pw = cam.h_inv(2, 0) * s + cam.h_inv(2, 1) * t + cam.h_inv(2, 2);
      lo = std::min(lo, pw);
      hi = std::max(hi, pw);
    }
  }
  const double scale = std::max(std::abs(lo), std::abs(hi));
  if (!(lo * hi > 0.0) || std::min(std::abs(lo), std::abs(hi)) < 1e-12 * scale) {
    f.fail(path, "camera " + cam.name +
                     ": the homography sends part of the ST rectangle to infinity (its horizon "
                     "crosses the rectangle)");
  }
}

// Texels of the whole ST rectangle whose centres map inside a camera's pixel-centre hull, as a
// summed-area table ((w+1) x (h+1)) so that "is this rectangle all covered" costs four reads.
struct Coverage {
  int width = 0;
  int height = 0;
  std::vector<int> sum;
  int64_t count = 0;

  int at(int x, int y) const { return sum[size_t(y) * (width + 1) + x]; }
  // Covered texels in [x0, x1) x [y0, y1).
  int64_t covered(int x0, int y0, int x1, int y1) const {
    return int64_t(at(x1, y1)) - at(x0, y1) - at(x1, y0) + at(x0, y0);
  }
};

// What a camera makes of each texel of the whole ST rectangle.
enum TexelState : uint8_t {
  kOutside = 0,  // its raw-image point is outside the pixel-centre hull (or not finite)
  kCovered = 1,  // inside, and the lens model is invertible there (for a distortion)
  kFolded = 2,   // inside, but the distortion folds over: that raw point is another texel's
};

// A raw point within this many pixels of where undistort() takes it back counts as invertible.
constexpr double kRoundTripPx = 1e-3;
constexpr int kNeighbours[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

TexelState texel_state(const RigCamera& cam, int x, int y) {
  constexpr double eps = 1e-9;
  Vec2 q;
  const Vec2 raw = raw_point(cam, x + 0.5, y + 0.5, &q);
  const bool in = raw.x >= 0.5 - eps && raw.x <= cam.width - 0.5 + eps && raw.y >= 0.5 - eps &&
                  raw.y <= cam.height - 0.5 + eps;
  if (!in) return kOutside;
  if (!cam.undistort) return kCovered;
  // The texel is this raw point's only preimage when the Newton inverse, started from the raw
  // point, comes back to it; past a fold it finds the preimage inside the fold (or none).
  const Vec2 n = to_normalized(cam.intrinsics, opencv_point(q));
  const std::optional<Vec2> back =
      undistort(cam.distortion, to_normalized(cam.intrinsics, opencv_point(raw)));
  if (!back) return kFolded;
  const double px = std::max(std::abs(back->x - n.x) * cam.intrinsics.fx,
                             std::abs(back->y - n.y) * cam.intrinsics.fy);
  return px <= kRoundTripPx ? kCovered : kFolded;
}

// The camera's coverage of the whole ST rectangle; clears the texels it does not cover in
// `common`. A covered texel next to a folded one means the distortion folds over inside the
// image, where this view samples it: an error naming the camera.
Coverage coverage_of(const JsonFields& f, const RigCamera& cam, int width, int height,
                     std::vector<uint8_t>* common) {
  std::vector<uint8_t> state(size_t(width) * height);
  const auto fill_row = [&](size_t y) {
    for (int x = 0; x < width; ++x) state[y * width + size_t(x)] = texel_state(cam, x, int(y));
  };
  if (cam.undistort) {
    parallel_for(0, size_t(height), fill_row, 8);  // Newton's method per texel
  } else {
    for (size_t y = 0; y < size_t(height); ++y) fill_row(y);
  }
  Coverage c;
  c.width = width;
  c.height = height;
  c.sum.assign(size_t(width + 1) * (height + 1), 0);
  for (int y = 0; y < height; ++y) {
    int row_sum = 0;
    for (int x = 0; x < width; ++x) {
      const uint8_t st = state[size_t(y) * width + x];
      const bool in = st == kCovered;
      if (in && cam.undistort) {
        for (const auto& d : kNeighbours) {
          const int nx = x + d[0], ny = y + d[1];
          if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
          if (state[size_t(ny) * width + nx] != kFolded) continue;
          const Vec2 raw = raw_point(cam, nx + 0.5, ny + 0.5);
          std::ostringstream m;
          m.precision(4);
          m << std::fixed << "the distortion folds over inside the image, where this view "
            << "samples it: ST texel (" << nx << ", " << ny << "), beside texel (" << x << ", " << y
            << ") that the camera covers, lands on raw point (" << raw.x << ", " << raw.y
            << "), which the lens model gives to another direction (past the fold the "
            << "distortion polynomial turns back before the image's edge)";
          fail_camera(f, cam, "distortion", m.str());
        }
      }
      row_sum += in;
      c.count += in;
      if (!in) (*common)[size_t(y) * width + x] = 0;
      c.sum[size_t(y + 1) * (width + 1) + x + 1] = c.sum[size_t(y) * (width + 1) + x + 1] + row_sum;
    }
  }
  return c;
}

// The largest all-ones axis-aligned rectangle of a mask (area; the first found on ties), by the
// histogram-and-stack method row by row. Returns false when the mask is all zero.
bool largest_rectangle(const std::vector<uint8_t>& mask, int width, int height, int* x0, int* y0,
                       int* x1, int* y1) {
  std::vector<int> run(size_t(width) + 1, 0);  // ones ending at this row; sentinel 0 at the end
  std::vector<int> stack;
  int64_t best = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x)
      run[size_t(x)] = mask[size_t(y) * width + x] ? run[size_t(x)] + 1 : 0;
    stack.clear();
    for (int x = 0; x <= width; ++x) {
      while (!stack.empty() && run[size_t(stack.back())] >= run[size_t(x)]) {
        const int h = run[size_t(stack.back())];
        stack.pop_back();
        const int left = stack.empty() ? 0 : stack.back() + 1;
        const int64_t area = int64_t(h) * (x - left);
        if (area > best) {
          best = area;
          *x0 = left;
          *x1 = x;
          *y0 = y + 1 - h;
          *y1 = y + 1;
        }
      }
      stack.push_back(x);
    }
  }
  return best > 0;
}

cv::Matx33d translation(double dx, double dy) { return cv::Matx33d(1, 0, dx, 0, 1, dy, 0, 0, 1); }

}  // namespace

std::string RigReport::summary() const {
  std::ostringstream s;
  s.precision(4);
  s << "common ST rectangle: texels [" << x0 << ", " << x1 << ") x [" << y0 << ", " << y1 << ") of "
    << full_width << "x" << full_height << " (" << (x1 - x0) << "x" << (y1 - y0) << " views)\n";
  for (const RigCameraReport& c : cameras) {
    s << "  " << c.name << ": covers " << 100.0 * c.coverage << "% of the ST rectangle, "
      << c.margin << " texels past the common rectangle, homography condition " << c.condition;
    if (c.undistorted)
      s << ", undistorted (the lens moves its points up to " << c.distortion_px << " px)";
    if (c.rms_px) s << ", calibration RMS " << *c.rms_px << " px";
    if (!c.lens.empty()) s << ", lens model " << c.lens;
    s << "\n";
  }
  return s.str();
}

namespace {

// Everything a rig's views are made from, before any image is read.
struct RigSetup {
  std::vector<RigCamera> cameras;
  std::vector<int> slot;  // camera index of each grid place (row-major view)
  RigReport report;
  LightFieldInfo info;  // the light field's geometry: grid, positions, the common rectangle
  ReadOptions read;
  bool opaque = true;
  int filter = cv::INTER_LANCZOS4;
};

RigSetup prepare_rig(const fs::path& rig_json, const fs::path& images_dir,
                     const IngestOptions& options) {
  RigSetup setup;
  const JsonFields f(rig_json);
  const json root = f.parse();
  if (f.has(root, "format") && f.string(root["format"], "format") != "lfedit-rig")
    f.fail("format", "expected \"lfedit-rig\", got " + f.found(root["format"]));
  std::error_code ec;
  if (!fs::is_directory(images_dir, ec))
    throw Error(images_dir.string() + ": not a folder (expected the rig's camera images)");

  const json& grid = f.object(root, "", "grid");
  const int rows = f.integer(f.field(grid, "grid", "rows"), "grid.rows", 1);
  const int cols = f.integer(f.field(grid, "grid", "cols"), "grid.cols", 1);
  if (int64_t(rows) * cols > 1 << 20) f.fail("grid", "more than 2^20 cameras");
  const json& st_json = f.object(root, "", "st");
  detail::StPlane st;
  st.depth = f.positive(f.field(st_json, "st", "depth"), "st.depth");
  st.half_width = f.positive(f.field(st_json, "st", "half_width"), "st.half_width");
  st.half_height = f.positive(f.field(st_json, "st", "half_height"), "st.half_height");
  const json& size = f.object(root, "", "view_size");
  const int full_w = f.integer(f.field(size, "view_size", "width"), "view_size.width", 1);
  const int full_h = f.integer(f.field(size, "view_size", "height"), "view_size.height", 1);
  if (int64_t(full_w) * full_h > (int64_t(1) << 28))
    f.fail("view_size", std::to_string(full_w) + "x" + std::to_string(full_h) + " is " +
                            std::to_string(int64_t(full_w) * full_h) +
                            " texels a view, more than the 268435456 (2^28) lfedit rectifies");
  int& filter = setup.filter;
  if (f.has(root, "filter")) {
    const std::string name = f.string(root["filter"], "filter");
    if (name == "cubic") {
      filter = cv::INTER_CUBIC;
    } else if (name != "lanczos4") {
      f.fail("filter", "expected \"lanczos4\" or \"cubic\", got \"" + name + "\"");
    }
  }

  const json& cams = f.array(root, "", "cameras");
  if (cams.size() != size_t(rows) * cols) {
    f.fail("cameras", "expected " + std::to_string(rows * cols) + " cameras (grid " +
                          std::to_string(rows) + "x" + std::to_string(cols) + "), got " +
                          std::to_string(cams.size()));
  }
  std::vector<int>& slot = setup.slot;
  slot.assign(cams.size(), -1);
  std::vector<RigCamera>& cameras = setup.cameras;
  for (size_t i = 0; i < cams.size(); ++i) {
    RigCamera cam;
    cam.field = "cameras[" + std::to_string(i) + "]";
    const json& c = cams[i];
    if (!c.is_object()) f.fail(cam.field, "expected an object, got " + f.found(c));
    const std::string image = f.string(f.field(c, cam.field, "image"), cam.field + ".image");
    cam.name = f.has(c, "name") ? f.string(c["name"], cam.field + ".name") : image;
    cam.image = images_dir / image;
    cam.row = f.integer(f.field(c, cam.field, "row"), cam.field + ".row", 0);
    cam.col = f.integer(f.field(c, cam.field, "col"), cam.field + ".col", 0);
    if (cam.row >= rows)
      f.fail(cam.field + ".row", "outside the grid's " + std::to_string(rows) + " rows");
    if (cam.col >= cols)
      f.fail(cam.field + ".col", "outside the grid's " + std::to_string(cols) + " cols");
    int& s = slot[size_t(cam.row) * cols + cam.col];
    if (s >= 0) {
      f.fail(cam.field, "camera " + cam.name + " takes row " + std::to_string(cam.row) + ", col " +
                            std::to_string(cam.col) + ", already taken by cameras[" +
                            std::to_string(s) + "]");
    }
    s = int(i);
    const auto p = f.numbers(f.field(c, cam.field, "position"), cam.field + ".position", 2);
    cam.position = {p[0], p[1]};
    check_homography(f, cam, read_homography(f, c, cam.field), full_w, full_h);
    read_lens(f, c, cam);

    auto input = OIIO::ImageInput::open(cam.image.string());
    if (!input) {
      throw Error(cam.image.string() + ": cannot open the image of camera " + cam.name + " (" +
                  rig_json.string() + ": " + cam.field + ".image): " + OIIO::geterror());
    }
    cam.width = input->spec().width;
    cam.height = input->spec().height;
    cam.has_alpha = input->spec().alpha_channel >= 0;
    if (!options.alpha_dir.empty()) {
      cam.matte = options.alpha_dir / cam.image.filename();
      if (!fs::is_regular_file(cam.matte, ec))
        throw Error(cam.matte.string() + ": missing matte of camera " + cam.name);
    }
    cameras.push_back(std::move(cam));
  }

  // Other images in the folder are common (other shots, the calibration's boards): named in a
  // warning, never an error, so that a wrong "image" field is not silent.
  {
    std::set<fs::path> named;
    for (const RigCamera& cam : cameras) named.insert(cam.image.lexically_normal());
    std::vector<std::string> unused;
    for (const auto& e : fs::directory_iterator(images_dir)) {
      if (e.is_regular_file(ec) && is_image_file(e.path()) &&
          !named.count(e.path().lexically_normal()))
        unused.push_back(e.path().filename().string());
    }
    if (!unused.empty()) {
      std::sort(unused.begin(), unused.end());
      detail::warn(options, images_dir.string() + ": " + std::to_string(unused.size()) + " image" +
                                (unused.size() == 1 ? "" : "s") + " that " + rig_json.string() +
                                " does not name, left out: " + detail::list_names(unused));
    }
  }

  // The common rectangle: texels every camera covers, then the largest rectangle of them.
  std::vector<uint8_t> common(size_t(full_w) * full_h, 1);
  std::vector<Coverage> covers;
  for (const RigCamera& cam : cameras)
    covers.push_back(coverage_of(f, cam, full_w, full_h, &common));
  RigReport& rep = setup.report;
  rep.full_width = full_w;
  rep.full_height = full_h;
  if (!largest_rectangle(common, full_w, full_h, &rep.x0, &rep.y0, &rep.x1, &rep.y1)) {
    f.fail("cameras", "no part of the ST rectangle is seen by every camera");
  }
  for (size_t i = 0; i < cameras.size(); ++i) {
    RigCameraReport c;
    c.name = cameras[i].name;
    c.condition = cameras[i].condition;
    c.coverage = double(covers[i].count) / (double(full_w) * full_h);
    c.rms_px = cameras[i].rms_px;
    c.lens = cameras[i].lens;
    c.undistorted = cameras[i].undistort;
    if (c.undistorted) {
      // How far the lens moves the points this view samples (its largest correction).
      for (int y = rep.y0; y < rep.y1; ++y) {
        for (int x = rep.x0; x < rep.x1; ++x) {
          Vec2 q;
          const Vec2 raw = raw_point(cameras[i], x + 0.5, y + 0.5, &q);
          c.distortion_px = std::max(c.distortion_px, glm::length(raw - q));
        }
      }
    }
    // Grow the common rectangle until it leaves this camera's region (or the ST rectangle).
    for (int r = 1;; ++r) {
      const int x0 = std::max(0, rep.x0 - r), y0 = std::max(0, rep.y0 - r);
      const int x1 = std::min(full_w, rep.x1 + r), y1 = std::min(full_h, rep.y1 + r);
      const bool all = covers[i].covered(x0, y0, x1, y1) == int64_t(x1 - x0) * (y1 - y0);
      const bool clipped = x0 == 0 && y0 == 0 && x1 == full_w && y1 == full_h;
      if (!all) break;
      c.margin = r;
      if (clipped) break;
    }
    rep.cameras.push_back(c);
  }

  detail::GridPositions xy(cameras.size());
  for (size_t i = 0; i < slot.size(); ++i) xy[i] = cameras[size_t(slot[i])].position;
  const int width = rep.x1 - rep.x0, height = rep.y1 - rep.y0;
  LightFieldInfo& info = setup.info;
  info = detail::grid_geometry(rows, cols, xy, 0.0, st, width, height,
                               rig_json.string() + ": cameras[].position");
  const Rect full = info.st;
  info.st = Rect{full.at(double(rep.x0) / full_w, 1.0 - double(rep.y1) / full_h),
                 full.right * (double(width) / full_w), full.up * (double(height) / full_h)};
  rep.st = info.st;

  ReadOptions& read = setup.read;
  {
    std::string ext = cameras[0].image.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return char(std::tolower(ch)); });
    read.color_space =
        f.has(root, "color_space")
            ? f.color_space(root["color_space"], "color_space")
            : (ext == ".exr" || ext == ".hdr" ? ColorSpace::Linear : ColorSpace::Srgb);
  }
  if (f.has(root, "alpha")) read.alpha = f.alpha(root["alpha"], "alpha");
  const bool any_alpha =
      std::any_of(cameras.begin(), cameras.end(), [](const RigCamera& c) { return c.has_alpha; });
  const bool opaque = setup.opaque =
      options.alpha_dir.empty() && (read.alpha == AlphaMode::Opaque || (!read.alpha && !any_alpha));
  info.color_space = *read.color_space;
  info.alpha = opaque ? AlphaMode::Opaque : AlphaMode::Straight;
  info.provenance.source = "rig:" + detail::source_path(rig_json);
  info.provenance.tool = "lfedit ingest rig";
  info.provenance.matting_json =
      detail::matting_provenance(options.alpha_dir.empty() ? images_dir : options.alpha_dir);
  if (f.has(root, "calibration_rms_px")) {
    info.provenance.calibration_rms_px = f.number(root["calibration_rms_px"], "calibration_rms_px");
  }

  return setup;
}

// Camera `cam`'s raw image (premultiplied linear, its own size) warped onto the common rectangle.
Image rectify(const RigSetup& setup, const RigCamera& cam, const Image& raw) {
  const RigReport& rep = setup.report;
  const int width = setup.info.width, height = setup.info.height;
  const int filter = setup.filter;
  const bool opaque = setup.opaque;
  const LightFieldInfo& info = setup.info;
  // OpenCV puts pixel centres at integers, the rig's convention at +0.5; the crop moves
  // the origin to the common rectangle's corner.
  const cv::Matx33d to_crop =
      translation(-0.5 - rep.x0, -0.5 - rep.y0) * cam.h * translation(0.5, 0.5);
  // OpenCV only reads src.
  const cv::Mat src(raw.height, raw.width, CV_32FC4, const_cast<Rgba*>(raw.pixels.data()));
  Image view(width, height);
  cv::Mat dst(height, width, CV_32FC4, view.pixels.data());
  // Premultiplied, so that colour and coverage are filtered alike and a soft edge blends
  // towards clear, not towards black; replicated borders keep the filter's taps that fall
  // just outside the image from darkening the crop's edge.
  if (!cam.undistort) {
    cv::warpPerspective(src, dst, cv::Mat(to_crop), dst.size(), filter, cv::BORDER_REPLICATE);
  } else {
    // One resampling through homography and lens: each texel's point in the raw image
    // (OpenCV's convention for remap), sampled there with the same filter.
    cv::Mat map(height, width, CV_32FC2);
    for (int y = 0; y < height; ++y) {
      auto* row = map.ptr<cv::Vec2f>(y);
      for (int x = 0; x < width; ++x) {
        const Vec2 p = opencv_point(raw_point(cam, rep.x0 + x + 0.5, rep.y0 + y + 0.5));
        row[x] = cv::Vec2f(float(p.x), float(p.y));
      }
    }
    cv::remap(src, dst, map, cv::noArray(), filter, cv::BORDER_REPLICATE);
  }
  // Windowed-sinc filters ring: keep coverage in [0, 1] and colour non-negative (and, for
  // 8-bit storage, within its coverage).
  for (Rgba& p : view.pixels) {
    p.a = opaque ? 1.0f : std::clamp(p.a, 0.0f, 1.0f);
    const float top = info.color_space == ColorSpace::Srgb ? p.a : HUGE_VALF;
    p.r = std::clamp(p.r, 0.0f, top);
    p.g = std::clamp(p.g, 0.0f, top);
    p.b = std::clamp(p.b, 0.0f, top);
  }
  return view;
}

}  // namespace

struct RigRectifier::Impl {
  RigSetup setup;
};

RigRectifier::RigRectifier(const fs::path& rig_json, const fs::path& images_dir)
    : impl_(std::make_unique<Impl>()) {
  IngestOptions quiet;
  quiet.quiet = true;
  impl_->setup = prepare_rig(rig_json, images_dir, quiet);
}
RigRectifier::~RigRectifier() = default;

const LightFieldInfo& RigRectifier::info() const { return impl_->setup.info; }

const RigReport& RigRectifier::report() const { return impl_->setup.report; }

const fs::path& RigRectifier::image(int view) const {
  return impl_->setup.cameras[size_t(impl_->setup.slot.at(size_t(view)))].image;
}

Image RigRectifier::rectify(int view, const Image& raw) const {
  const RigCamera& cam = impl_->setup.cameras[size_t(impl_->setup.slot.at(size_t(view)))];
  if (raw.width != cam.width || raw.height != cam.height) {
    throw Error("camera " + cam.name + ": the image is " + std::to_string(raw.width) + "x" +
                std::to_string(raw.height) + ", its camera's " + std::to_string(cam.width) + "x" +
                std::to_string(cam.height));
  }
  return lf::rectify(impl_->setup, cam, raw);
}

std::optional<Vec2> RigRectifier::to_view(int view, const Vec2& raw) const {
  const RigSetup& setup = impl_->setup;
  const RigCamera& cam = setup.cameras[size_t(setup.slot.at(size_t(view)))];
  Vec2 q = raw;
  if (cam.undistort) {
    const std::optional<Vec2> n =
        undistort(cam.distortion, to_normalized(cam.intrinsics, opencv_point(raw)));
    if (!n) return std::nullopt;
    q = corner_point(to_pixel(cam.intrinsics, *n));
  }
  const cv::Vec3d p = cam.h * cv::Vec3d(q.x, q.y, 1.0);
  if (!(std::abs(p[2]) > 0.0)) return std::nullopt;
  const Vec2 st(p[0] / p[2] - setup.report.x0, p[1] / p[2] - setup.report.y0);
  if (!(st.x >= 0.0 && st.y >= 0.0 && st.x < setup.info.width && st.y < setup.info.height))
    return std::nullopt;
  return st;
}

LightFieldInfo ingest_rig(const fs::path& rig_json, const fs::path& images_dir, const fs::path& out,
                          const IngestOptions& options, RigReport* report) {
  detail::refuse_existing_output(out, options.force);
  const RigSetup setup = prepare_rig(rig_json, images_dir, options);
  write_lightfield(
      out, setup.info,
      [&](int v) {
        const RigCamera& cam = setup.cameras[size_t(setup.slot[size_t(v)])];
        const Image raw = detail::read_view(cam.image, setup.read, cam.matte);
        if (raw.width != cam.width || raw.height != cam.height)
          throw Error(cam.image.string() + ": changed size while being read");
        return lf::rectify(setup, cam, raw);
      },
      options.quiet);
  if (report) *report = setup.report;
  return read_manifest(out / "lightfield.json");
}

}  // namespace lf
