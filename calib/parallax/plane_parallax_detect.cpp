// Plane + parallax input from images: checkerboard corners by OpenCV, read through lfedit's
// image reader, and made to follow the reference camera's corner order (lf/plane_parallax.hpp).
#include <algorithm>
#include <array>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/plane_parallax.hpp"

namespace lf {
namespace {

// 8-bit grey (sRGB-encoded luma, OpenCV's weights) of an opaque image.
cv::Mat to_grey8(const Image& img) {
  cv::Mat g(img.height, img.width, CV_8UC1);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgba& p = img.at(x, y);
      const double v = 0.299 * linear_to_srgb8(p.r) + 0.587 * linear_to_srgb8(p.g) +
                       0.114 * linear_to_srgb8(p.b);
      g.at<uint8_t>(y, x) = uint8_t(std::clamp(v + 0.5, 0.0, 255.0));
    }
  return g;
}

}  // namespace

std::vector<Vec2> detect_checkerboard(const std::filesystem::path& image, int cols, int rows) {
  if (cols < 2 || rows < 2)
    throw Error("checkerboard: the board size " + std::to_string(cols) + "x" +
                std::to_string(rows) + " must be at least 2x2 inner corners");
  ReadOptions options;
  options.alpha = AlphaMode::Opaque;
  const cv::Mat grey = to_grey8(read_image(image, options));
  std::vector<cv::Point2f> corners;
  const bool found =
      cv::findChessboardCorners(grey, cv::Size(cols, rows), corners,
                                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found || corners.size() != size_t(cols) * size_t(rows))
    throw Error(image.string() + ": no checkerboard of " + std::to_string(cols) + "x" +
                std::to_string(rows) + " inner corners found");
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 1e-3));
  std::vector<Vec2> out;
  out.reserve(corners.size());
  for (const cv::Point2f& c : corners) out.emplace_back(double(c.x), double(c.y));
  return out;
}

std::vector<Vec2> align_board_order(const std::vector<Vec2>& corners,
                                    const std::vector<Vec2>& reference_corners, int cols,
                                    int rows) {
  const size_t n = size_t(cols) * size_t(rows);
  LF_CHECK(cols >= 1 && rows >= 1 && corners.size() == n && reference_corners.size() == n,
           "align_board_order: corner counts");
  Vec2 c0(0.0), c1(0.0);
  for (size_t k = 0; k < n; ++k) {
    c0 += corners[k];
    c1 += reference_corners[k];
  }
  c0 /= double(n);
  c1 /= double(n);
  // Candidate k -> source index maps: the board symmetries that keep the cols x rows shape.
  auto source = [&](int sym, int c, int r) -> size_t {
    switch (sym) {
      case 0:
        return size_t(r) * size_t(cols) + size_t(c);  // identity
      case 1:
        return size_t(rows - 1 - r) * size_t(cols) + size_t(cols - 1 - c);  // 180 degrees
      case 2:
        return size_t(c) * size_t(cols) + size_t(cols - 1 - r);  // 90 (square)
      default:
        return size_t(rows - 1 - c) * size_t(cols) + size_t(r);  // 270 (square)
    }
  };
  const int symmetries = cols == rows ? 4 : 2;
  int best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int sym = 0; sym < symmetries; ++sym) {
    double cost = 0.0;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const Vec2 d = (corners[source(sym, c, r)] - c0) -
                       (reference_corners[size_t(r) * size_t(cols) + size_t(c)] - c1);
        cost += glm::dot(d, d);
      }
    if (cost < best_cost) {
      best_cost = cost;
      best = sym;
    }
  }
  std::vector<Vec2> out(n);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      out[size_t(r) * size_t(cols) + size_t(c)] = corners[source(best, c, r)];
  return out;
}

PlaneParallaxInput plane_parallax_input_from_images(const PlaneParallaxImages& images) {
  const size_t n = images.plane_shots.size();
  if (n == 0) throw Error("plane + parallax: no plane shots given");
  if (images.reference < 0 || size_t(images.reference) >= n)
    throw Error("plane + parallax: reference camera " + std::to_string(images.reference) +
                " is not one of the " + std::to_string(n) + " cameras");
  if (!images.offplane_shots.empty() && images.offplane_shots.size() != n)
    throw Error("plane + parallax: " + std::to_string(images.offplane_shots.size()) +
                " off-plane shots for " + std::to_string(n) + " plane shots (one per camera)");
  PlaneParallaxInput input;
  input.reference = images.reference;
  input.camera_names = images.camera_names;
  auto detect_all = [&](const std::vector<std::filesystem::path>& shots) {
    std::vector<std::vector<Vec2>> pts(n);
    const size_t r = size_t(images.reference);
    pts[r] = detect_checkerboard(shots[r], images.cols, images.rows);
    for (size_t i = 0; i < n; ++i) {
      if (i == r) continue;
      pts[i] = align_board_order(detect_checkerboard(shots[i], images.cols, images.rows), pts[r],
                                 images.cols, images.rows);
    }
    return pts;
  };
  input.plane_points = detect_all(images.plane_shots);
  if (!images.offplane_shots.empty()) input.offplane_points = detect_all(images.offplane_shots);
  return input;
}

}  // namespace lf
