// `lfedit bench render`: rendering time against error on both backends, and what the render
// commands' benchmarks share. Private to the render commands; not part of the public API.
#pragma once

#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lf/geometry.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/render.hpp"

namespace lf {

struct BenchOptions {
  bool quick = false;  // small sizes, for a smoke run
  std::string csv;     // also write the table here when set
  bool quiet = false;
  std::string backend = "both";  // cpu, gpu or both (side by side, with their ratio)
  bool paper_sizes = true;       // also the paper's light field sizes
  std::string hci;               // an HCI cotton folder, for the OpenCV shift-and-sum peer
  bool scale = true;             // the scale table (bench_scale) at the end of a full run
  int scale_grid = 32;           // its capture: scale_grid^2 views of scale_view^2
  int scale_view = 1024;
  std::string program;  // the lfedit that bench_scale runs for each step; empty: this program
};

// The middle value (the upper of the two middle ones for an even count); NaN for none.
double median(std::vector<double> v);
// Seconds since t0 on the steady clock.
double seconds_since(std::chrono::steady_clock::time_point t0);
// A table cell: fixed-point with `precision` digits, "-" for NaN (not measured), "inf".
std::string fmt(double v, int precision);

// A temporary folder of this process's own (two benchmarks at once do not share one), removed
// with everything in it when the run ends, by error or not.
class TempDir {
 public:
  explicit TempDir(const std::string& what) {
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() /
            ("lfedit-" + what + "-" + std::to_string(::getpid()) + "-" + std::to_string(stamp));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The scale table: a synthetic capture of scale_grid^2 views of scale_view^2 (32x32x1024²: 4 GiB
// as RGBA8) made, ingested (ingest grid), packed (pack --format bc1) and rendered (a 64-sample
// disk refocus, GPU at 512² where there is one, CPU at 128²), each step a child lfedit whose
// time and own peak resident memory are its row. Temporary files in a TempDir; skipped (said so)
// without the disk for them. (bench_scale.cpp)
std::string bench_scale(const BenchOptions& options);

// `lfedit bench render`: rendering time against error on both backends; returns the table.
std::string bench_render(const BenchOptions& options);

// ---------------------------------------------------------------------------------------------
// What a row would cost elsewhere (bench_taps.cpp): the OpenCV shift-and-sum a user would write
// instead of lfedit, and the tap limit, a GL program that does only the texture taps a row needs.

// A plane-to-plane homography, row-major 3x3: (u, v, 1) ~ H (x, y, 1).
using Homography = std::array<double, 9>;

// Where output pixel (x, y) (image coordinates, y down, pixel centres at integers) of a
// width x height image seen from `eye` through `screen` meets the ST plane `st` of a light field
// with views of view_width x view_height, in view pixel coordinates (OpenCV's convention: texel
// (i, j) has its centre at (i, j), row 0 the view's top row). The ray is detail::pixel_ray's (the
// eye through the screen point a = (x + 0.5) / width, b = 1 - (y + 0.5) / height); the ST point
// (a, b) is view pixel (a * view_width - 0.5, (1 - b) * view_height - 0.5). A central
// projection of one plane onto another, so a homography; affine when the screen is parallel to
// the ST plane. Normalised so that H[8] = 1 where it is not 0.
Homography view_homography(const Vec3& eye, const Rect& screen, int width, int height,
                           const Rect& st, int view_width, int view_height);
// H applied to (x, y); NaN where the point maps to infinity.
std::array<double, 2> apply_homography(const Homography& h, double x, double y);
// True when H's last row is (0, 0, 1) to within what moves a point of a width x height image by
// less than 1e-9 of a texel: OpenCV's warpAffine then does the same warp.
bool is_affine(const Homography& h, int width, int height);

// One warp of the shift-and-sum: view `view` taken through `to_view`, weighted.
struct ShiftSumTap {
  int view = 0;
  double weight = 0.0;  // the lens sample's weight times the camera's bilinear weight
  Homography to_view;   // output pixel -> view pixel (the same for every tap of a sample)
  int sample = 0;       // the lens sample it belongs to
};

// The shift-and-sum form of a scene `sum(i in LENS) project(i, SCREEN, L)` or
// `project(EYE, SCREEN, L)` with every eye on L's UV plane: per lens sample (eval_lens of the
// root sum's lens), the up to four cameras LightField::uv_taps gives its eye, each with its
// homography. Taps of weight 0 are left out. lf::Error for a scene of another form.
struct ShiftSumPlan {
  std::shared_ptr<LightField> lf;  // its needed views loaded (load_needed_views)
  std::vector<int> views;          // the views the renderer uploads (SceneNeeds), sorted
  int width = 0, height = 0;       // of the output
  int lens_samples = 0;
  std::vector<ShiftSumTap> taps;  // in lens-sample order
};
ShiftSumPlan plan_shift_and_sum(const std::string& scene_text, const LightFieldMap& lfs, int width,
                                int height);

// The OpenCV shift-and-sum: per tap, cv::warpAffine (affine taps) or cv::warpPerspective of the
// view (float linear premultiplied RGBA, INTER_LINEAR, BORDER_CONSTANT transparent) by the
// tap's homography, added with its weight; cv::setNumThreads(worker_count()). The float views
// are made once, when first needed, and kept.
class ShiftAndSum {
 public:
  explicit ShiftAndSum(std::shared_ptr<LightField> lf);
  ~ShiftAndSum();
  ShiftAndSum(const ShiftAndSum&) = delete;
  ShiftAndSum& operator=(const ShiftAndSum&) = delete;
  // One frame.
  Image render(const ShiftSumPlan& plan);
  // The median of `repeats` frames after a warm-up frame, in ms; the last frame in *image.
  double time(const ShiftSumPlan& plan, int repeats, Image* image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The tap limit of a plan on the GPU: the plan's light field uploaded as GpuRenderer uploads it
// (gpu::plan_layout_for of plan.views with max_layers, gpu::ArrayTexture::upload), drawn into a
// plan.width x plan.height gpu::RenderTarget by a fragment shader that only sums the plan's
// taps, and timed as GpuRenderer::draw is (bind, clear, draw, glFinish, read-back of the RGBA32F
// target): the median of `repeats` frames after a warm-up, in ms. Per lens sample a uniform
// block gives an offset, and per tap a layer and a weight (and the view's corner where views
// share layers); a tap is textureLod of the sampler2DArray at gl_FragCoord mapped by the
// sample's homography, taken as affine at the image centre (exact for the benchmark's screens,
// parallel to the ST plane). The taps of one sample share their coordinate, as they do in the
// light field: one ray meets the ST plane once. It makes a context of its own. The last frame
// goes to *image when given: the plan's refocus, but with no test of the ST rectangle (a tap
// outside it reads the view's clamped edge, not transparent).
double tap_limit_ms(const ShiftSumPlan& plan, int max_layers, int repeats, Image* image = nullptr);

}  // namespace lf
