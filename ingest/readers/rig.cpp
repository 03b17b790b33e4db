// The rig reader: raw camera images plus the homographies that rectify each onto the ST plane
// (schema in lf/readers.hpp). Each image is warped, premultiplied, with a windowed-sinc filter,
// and all views are cropped to the part of the ST rectangle every camera sees.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "capture.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"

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
};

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

Coverage coverage_of(const RigCamera& cam, int width, int height, std::vector<uint8_t>* common) {
  Coverage c;
  c.width = width;
  c.height = height;
  c.sum.assign(size_t(width + 1) * (height + 1), 0);
  const double eps = 1e-9;
  for (int y = 0; y < height; ++y) {
    int row_sum = 0;
    for (int x = 0; x < width; ++x) {
      const cv::Vec3d p = cam.h_inv * cv::Vec3d(x + 0.5, y + 0.5, 1.0);
      const double px = p[0] / p[2], py = p[1] / p[2];
      const bool in = px >= 0.5 - eps && px <= cam.width - 0.5 + eps && py >= 0.5 - eps &&
                      py <= cam.height - 0.5 + eps;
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
      << c.margin << " texels past the common rectangle, homography condition " << c.condition
      << "\n";
  }
  return s.str();
}

LightFieldInfo ingest_rig(const fs::path& rig_json, const fs::path& images_dir, const fs::path& out,
                          const IngestOptions& options, RigReport* report) {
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
  const json& st_json = f.object(root, "", "st");
  detail::StPlane st;
  st.depth = f.positive(f.field(st_json, "st", "depth"), "st.depth");
  st.half_width = f.positive(f.field(st_json, "st", "half_width"), "st.half_width");
  st.half_height = f.positive(f.field(st_json, "st", "half_height"), "st.half_height");
  const json& size = f.object(root, "", "view_size");
  const int full_w = f.integer(f.field(size, "view_size", "width"), "view_size.width", 1);
  const int full_h = f.integer(f.field(size, "view_size", "height"), "view_size.height", 1);
  if (int64_t(full_w) * full_h > (int64_t(1) << 28)) f.fail("view_size", "too large");
  int filter = cv::INTER_LANCZOS4;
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
  std::vector<int> slot(cams.size(), -1);  // camera index of each grid place
  std::vector<RigCamera> cameras;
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

  // The common rectangle: texels every camera covers, then the largest rectangle of them.
  std::vector<uint8_t> common(size_t(full_w) * full_h, 1);
  std::vector<Coverage> covers;
  for (const RigCamera& cam : cameras) covers.push_back(coverage_of(cam, full_w, full_h, &common));
  RigReport rep;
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
  LightFieldInfo info = detail::grid_geometry(rows, cols, xy, 0.0, st, width, height,
                                              rig_json.string() + ": cameras[].position");
  const Rect full = info.st;
  info.st = Rect{full.at(double(rep.x0) / full_w, 1.0 - double(rep.y1) / full_h),
                 full.right * (double(width) / full_w), full.up * (double(height) / full_h)};
  rep.st = info.st;

  ReadOptions read;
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
  const bool opaque =
      options.alpha_dir.empty() && (read.alpha == AlphaMode::Opaque || (!read.alpha && !any_alpha));
  info.color_space = *read.color_space;
  info.alpha = opaque ? AlphaMode::Opaque : AlphaMode::Straight;
  info.provenance.source = "rig:" + fs::absolute(rig_json, ec).lexically_normal().string();
  info.provenance.tool = "lfedit ingest rig";
  if (f.has(root, "calibration_rms_px")) {
    info.provenance.calibration_rms_px = f.number(root["calibration_rms_px"], "calibration_rms_px");
  }

  write_lightfield(
      out, info,
      [&](int v) {
        const RigCamera& cam = cameras[size_t(slot[size_t(v)])];
        Image raw = detail::read_view(cam.image, read, cam.matte);
        if (raw.width != cam.width || raw.height != cam.height)
          throw Error(cam.image.string() + ": changed size while being read");
        // OpenCV puts pixel centres at integers, the rig's convention at +0.5; the crop moves
        // the origin to the common rectangle's corner.
        const cv::Matx33d to_crop =
            translation(-0.5 - rep.x0, -0.5 - rep.y0) * cam.h * translation(0.5, 0.5);
        const cv::Mat src(raw.height, raw.width, CV_32FC4, raw.pixels.data());
        Image view(width, height);
        cv::Mat dst(height, width, CV_32FC4, view.pixels.data());
        // Premultiplied, so that colour and coverage are filtered alike and a soft edge blends
        // towards clear, not towards black; replicated borders keep the filter's taps that fall
        // just outside the image from darkening the crop's edge.
        cv::warpPerspective(src, dst, cv::Mat(to_crop), dst.size(), filter, cv::BORDER_REPLICATE);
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
      },
      options.quiet);
  if (report) *report = rep;
  return read_manifest(out / "lightfield.json");
}

}  // namespace lf
