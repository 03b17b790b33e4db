// The render benchmark's peers (render/commands/bench_taps.cpp): the homography of the OpenCV
// shift-and-sum against the renderer's own ray geometry, the shift-and-sum against render_cpu of
// the same scene, and the tap-limit program's image against it too (it must do the row's taps).
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "bench.hpp"
#include "field_program.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "lf/scene.hpp"
#include "lf/synthetic.hpp"

namespace lf {
namespace {

// The view texel pixel (x, y) of the output reads, the renderer's way: detail::pixel_ray, then
// the ray's intersection with the ST plane, in view pixel coordinates (centres at integers).
std::array<double, 2> texel_by_ray(const Vec3& eye, const Rect& screen, int w, int h,
                                   const Rect& st, int vw, int vh, int x, int y) {
  const auto hit = intersect_plane(detail::pixel_ray(eye, screen, x, y, w, h), st);
  EXPECT_TRUE(hit.has_value());
  if (!hit) return {NAN, NAN};
  return {hit->a * vw - 0.5, (1.0 - hit->b) * vh - 0.5};
}

// The largest distance, in texels, between the homography's texel and the ray's over a grid of
// output pixels (corners included).
double worst_disagreement(const Vec3& eye, const Rect& screen, const Rect& st) {
  const int w = 48, h = 32, vw = 64, vh = 40;  // nothing square, so no axis can be swapped
  const Homography hm = view_homography(eye, screen, w, h, st, vw, vh);
  double worst = 0.0;
  for (int y = 0; y < h; y += 3)
    for (int x = 0; x < w; x += 3) {
      for (int k = 0; k < 2; ++k) {
        const int px = k ? w - 1 - x : x, py = k ? h - 1 - y : y;
        const auto want = texel_by_ray(eye, screen, w, h, st, vw, vh, px, py);
        const auto got = apply_homography(hm, px, py);
        worst = std::max({worst, std::abs(got[0] - want[0]), std::abs(got[1] - want[1])});
      }
    }
  return worst;
}

TEST(BenchShiftAndSum, HomographyMapsPixelsToTheTexelsOfTheRenderersRays) {
  // A light field's ST plane 1 m in front of the cameras, and one sheared and tilted.
  const Rect st = Rect::from_center(Vec3(0, 0, -1), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0));
  const Rect st_skew{Vec3(-0.5, -0.45, -1.1), Vec3(1.0, 0.05, 0.12), Vec3(0.08, 0.9, -0.05)};
  // Cameras 4 cm apart: an eye on one, an eye at the midpoint of four.
  const Vec3 on_camera(0.04, -0.08, 0.0), between(0.02, 0.06, 0.0);
  const Rect parallel = Rect::from_center(Vec3(0, 0, -0.8), Vec3(0.4, 0, 0), Vec3(0, 0.4, 0));
  const double yaw = 25.0 * M_PI / 180.0, pitch = 10.0 * M_PI / 180.0;
  const Rect tilted = Rect::from_center(Vec3(0.03, -0.02, -0.9),
                                        Vec3(0.4 * std::cos(yaw), 0.0, 0.4 * std::sin(yaw)),
                                        Vec3(0.0, 0.4 * std::cos(pitch), 0.4 * std::sin(pitch)));
  for (const Vec3& eye : {on_camera, between}) {
    for (const Rect* s : {&st, &st_skew})
      for (const Rect* screen : {&parallel, &tilted}) {
        const double worst = worst_disagreement(eye, *screen, *s);
        std::printf("eye (%g, %g), %s screen, %sST: worst %.3g texel\n", eye.x, eye.y,
                    screen == &tilted ? "tilted" : "parallel", s == &st ? "" : "skew ", worst);
        EXPECT_LT(worst, 1e-6) << "eye (" << eye.x << ", " << eye.y << "), "
                               << (screen == &tilted ? "tilted" : "parallel") << " screen, "
                               << (s == &st ? "" : "skew ") << "ST";
      }
    // A screen parallel to the ST plane gives an affine map (warpAffine); a tilted one does not.
    EXPECT_TRUE(is_affine(view_homography(eye, parallel, 48, 32, st, 64, 40), 48, 32));
    const Homography h = view_homography(eye, tilted, 48, 32, st, 64, 40);
    EXPECT_FALSE(is_affine(h, 48, 32));
    EXPECT_GT(std::abs(h[6]) * 48 + std::abs(h[7]) * 32, 1e-3);  // far from affine
  }
}

// A 7x7 capture of the synthetic spheres, 96x96 views, cameras 3 cm apart, ST 1 m away.
class BenchShiftScenes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    CaptureOptions c;
    c.rows = c.cols = 7;
    c.spacing = 0.03;
    c.st_depth = 1.0;
    c.st_half_width = c.st_half_height = 0.5;
    c.width = c.height = 96;
    c.source = "synthetic:bench-test";
    SynthScene scene = synth_backdrop();
    const SynthScene front = synth_spheres();
    scene.spheres.insert(scene.spheres.end(), front.spheres.begin(), front.spheres.end());
    scene.planes.insert(scene.planes.end(), front.planes.begin(), front.planes.end());
    Capture cap = render_capture(scene, c);
    lfs_ = new LightFieldMap{{"/mem/b.lf", LightField::from_views(cap.info, cap.views)}};
  }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;

  // A disk aperture of 16 samples, 7 cm across (between cameras), focused at 0.8 m; every ray
  // meets the ST rectangle.
  static std::string disk_scene() {
    return "lightfield L = load(\"/mem/b.lf\")\nrender sum(i in disk(center: (0, 0, 0), right: "
           "(0.07, 0, 0), up: (0, 0.07, 0), samples: 16)) project(i, plane(center: (0, 0, -0.8), "
           "right: (0.3, 0, 0), up: (0, 0.3, 0)), L)\n";
  }
  // Every camera through a screen turned 20 degrees about y: warpPerspective's case.
  static std::string tilted_scene() {
    std::ostringstream s;
    const double a = 20.0 * M_PI / 180.0;
    s << std::setprecision(17)
      << "lightfield L = load(\"/mem/b.lf\")\nrender sum(i in cameras(L)) project(i, plane(center: "
         "(0, 0, -0.9), right: ("
      << 0.3 * std::cos(a) << ", 0, " << 0.3 * std::sin(a) << "), up: (0, 0.3, 0)), L)\n";
    return s.str();
  }
  static Image cpu_render(const std::string& text, int size) {
    Scene scene = parse_scene_text(text, "/mem/bench-test.lfs");
    RenderOptions ro;
    ro.width = ro.height = size;
    ro.quiet = true;
    ro.backend = Backend::Cpu;
    SceneNeeds needs = analyze_scene(scene, ro, lfs_);
    load_needed_views(needs, true);
    return render_cpu(scene, needs, ro);
  }
};
LightFieldMap* BenchShiftScenes::lfs_ = nullptr;

TEST_F(BenchShiftScenes, OpenCvShiftAndSumMatchesTheCpuRenderer) {
  const int size = 64;
  ShiftAndSum cv(lfs_->begin()->second);
  {
    const ShiftSumPlan plan = plan_shift_and_sum(disk_scene(), *lfs_, size, size);
    EXPECT_EQ(plan.lens_samples, 16);
    // Eyes between cameras: more than one camera a sample, weights summing to 1.
    EXPECT_GT(plan.taps.size(), 32u);
    EXPECT_LE(plan.taps.size(), 64u);
    double total = 0.0;
    for (const auto& t : plan.taps) {
      total += t.weight;
      EXPECT_TRUE(is_affine(t.to_view, size, size));
    }
    EXPECT_NEAR(total, 1.0, 1e-6);
    const double db = psnr_srgb(cv.render(plan), cpu_render(disk_scene(), size));
    std::printf("disk refocus: OpenCV against render_cpu %.2f dB (%zu taps)\n", db,
                plan.taps.size());
    EXPECT_GT(db, 40.0);
  }
  {
    const ShiftSumPlan plan = plan_shift_and_sum(tilted_scene(), *lfs_, size, size);
    EXPECT_EQ(plan.lens_samples, 49);
    EXPECT_EQ(plan.taps.size(), 49u);  // eyes on cameras: one tap each
    for (const auto& t : plan.taps) EXPECT_FALSE(is_affine(t.to_view, size, size));
    const double db = psnr_srgb(cv.render(plan), cpu_render(tilted_scene(), size));
    std::printf("tilted screen, every camera: OpenCV against render_cpu %.2f dB\n", db);
    EXPECT_GT(db, 40.0);
  }
}

TEST_F(BenchShiftScenes, TapLimitProgramDoesTheRowsTaps) {
  const int size = 64;
  const ShiftSumPlan plan = plan_shift_and_sum(disk_scene(), *lfs_, size, size);
  Image taps;
  double ms = NAN;
  try {
    ms = tap_limit_ms(plan, 0, 2, &taps);
  } catch (const Error& e) {
    GTEST_SKIP() << "no OpenGL context: " << e.what();
  }
  EXPECT_TRUE(std::isfinite(ms) && ms > 0.0) << ms;
  // Its taps are the refocus's own (every ray of this scene meets the ST rectangle, where the
  // program's missing test of it changes nothing): the same image as the CPU renderer's.
  const Image cpu = cpu_render(disk_scene(), size);
  const double db = psnr_srgb(taps, cpu);
  std::printf("tap-limit program against render_cpu: %.2f dB, %.2f ms\n", db, ms);
  EXPECT_GT(db, 40.0);
  // With at most 4 layers the views share layers, in tiles: each tap adds its view's corner.
  Image tiled;
  tap_limit_ms(plan, 4, 1, &tiled);
  const double tiled_db = psnr_srgb(tiled, cpu);
  std::printf("tiled: %.2f dB\n", tiled_db);
  EXPECT_GT(tiled_db, 40.0);
}

}  // namespace
}  // namespace lf
