// The GPU's direct path (render/gpu/gpu_direct.hpp): frames whose eyes sit on the camera plane
// drawn as a list of texture taps. Each case is drawn three ways — the direct path, the general
// program (RenderOptions::direct_path off) and the CPU reference evaluator — and the direct path
// must agree with both, in colour and alpha, and must have taken exactly the taps the lens needs.
#include "gpu_direct.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "eval_support.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"

namespace lf::test {
namespace {

// 8-bit sRGB, as ingest writes them: spheres over clear (alpha varies), 5 x 5 cameras 2 cm apart.
std::shared_ptr<LightField> capture(int grid, int res) {
  return synthetic_lightfield(synth_spheres(), grid, res, ColorSpace::Srgb);
}

struct Drawn {
  Image image;
  RenderStats stats;
};

Drawn draw(const std::string& text, const LightFieldMap& lfs, Backend backend, bool direct,
           int size = 48, int max_layers = 0, long long budget = 1LL << 26) {
  RenderOptions o;
  o.width = o.height = size;
  o.quiet = true;
  o.backend = backend;
  o.direct_path = direct;
  o.max_layers = max_layers;
  o.max_samples_per_draw = budget;
  Drawn d;
  d.image = render_scene_text(text, "/mem/direct.lfs", lfs, o, &d.stats);
  EXPECT_EQ(d.stats.nonfinite_fixed, 0);
  return d;
}

class DirectPath : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { lfs_ = new LightFieldMap{{"/mem/s.lf", capture(5, 32)}}; }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;
  static Vec3 cam(int v) { return lfs_->begin()->second->info().camera_position(v); }

  static std::string vec(const Vec3& v) {
    std::ostringstream s;
    s << std::setprecision(17) << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return s.str();
  }

  // Draws `render` (the line after the declarations) three ways; returns the direct path's
  // taps per pixel.
  long long expect_agree(const std::string& render, int max_layers = 0,
                         const std::string& what = "") {
    const std::string text =
        "lightfield S = load(\"/mem/s.lf\")\nparam z = 0.9 in [0.1, 10]\n" + render + "\n";
    const Drawn direct = draw(text, *lfs_, Backend::Gpu, true, 48, max_layers);
    const Drawn general = draw(text, *lfs_, Backend::Gpu, false, 48, max_layers);
    const Drawn cpu = draw(text, *lfs_, Backend::Cpu, true);
    EXPECT_EQ(general.stats.taps_per_pixel, 0) << what;
    EXPECT_GT(psnr_rgba(direct.image, cpu.image), 45.0) << what << ": direct against the CPU";
    EXPECT_GT(psnr_rgba(direct.image, general.image), 45.0) << what << ": direct against general";
    expect_images_near(direct.image, cpu.image, 0.02f, what + ": direct against the CPU");
    // Not an empty picture agreeing with an empty picture.
    double alpha = 0.0;
    for (const auto& p : cpu.image.pixels) alpha += p.a;
    EXPECT_GT(alpha / double(cpu.image.pixels.size()), 0.05) << what;
    return direct.stats.taps_per_pixel;
  }
};
LightFieldMap* DirectPath::lfs_ = nullptr;

const char* kDirectScreen =
    "plane(center: (0, 0, -z), right: (0.5 * z, 0, 0), up: (0, 0.5 * z, 0))";

TEST_F(DirectPath, RefocusThroughEveryCameraTakesOneTapPerCamera) {
  EXPECT_EQ(
      expect_agree(std::string("render sum(i in cameras(S)) project(i, ") + kDirectScreen + ", S)"),
      25);
}

TEST_F(DirectPath, PinholeAtACameraIsOneTapAndBetweenFourIsFour) {
  EXPECT_EQ(expect_agree("render project(" + vec(cam(12)) + ", " + kDirectScreen + ", S)"), 1);
  const Vec3 mid = 0.25 * (cam(6) + cam(7) + cam(11) + cam(12));
  EXPECT_EQ(expect_agree("render project(" + vec(mid) + ", " + kDirectScreen + ", S)"), 4);
  // Halfway between two cameras of a row: two.
  EXPECT_EQ(expect_agree("render project(" + vec(0.5 * (cam(7) + cam(8))) + ", " + kDirectScreen +
                         ", S)"),
            2);
}

TEST_F(DirectPath, LensWithSamplesOnAndOffCamerasTakesTheirTaps) {
  // One sample on a camera (1 tap), one between four (4), one between two (2), one outside the
  // camera array's rectangle (it reads clear: no tap).
  const Vec3 mid = 0.25 * (cam(0) + cam(1) + cam(5) + cam(6));
  const Vec3 edge = 0.5 * (cam(18) + cam(19));
  const std::string lens =
      "points(" + vec(cam(12)) + ", " + vec(mid) + ", " + vec(edge) + ", (0.5, 0, 0))";
  EXPECT_EQ(expect_agree("render sum(i in " + lens + ") project(i, " + kDirectScreen + ", S)"), 7);
}

TEST_F(DirectPath, DiskApertureTakesAtMostFourTapsASample) {
  const long long taps = expect_agree(
      std::string("render sum(i in disk(center: (0, 0, 0), right: (0.03, 0, 0), up: (0, 0.03, "
                  "0), samples: 16)) project(i, ") +
      kDirectScreen + ", S)");
  EXPECT_GT(taps, 16);
  EXPECT_LE(taps, 4 * 16);
}

TEST_F(DirectPath, TiltedScreenIsAProjectiveMap) {
  // The screen turned 25 degrees about y: where a ray meets the ST plane is projective in the
  // pixel, not affine.
  EXPECT_EQ(expect_agree("render sum(i in cameras(S)) project(i, plane(center: (0, 0, -0.9), "
                         "right: (0.408, 0, -0.19), up: (0, 0.45, 0)), S)"),
            25);
}

TEST_F(DirectPath, RigidTransformsThatKeepEyesOnThePlaneStayDirect) {
  // A light field moved within its camera plane by a param, its cameras moved with it: one tap
  // each.
  EXPECT_EQ(expect_agree(std::string("render sum(i in cameras(S at translate(0.01 * z, 0, 0))) "
                                     "project(i, ") +
                         kDirectScreen + ", S at translate(0.01 * z, 0, 0))"),
            25);
  // The same light field seen from the unmoved cameras: every eye lies between two columns of
  // the moved one (two taps; one past the last column).
  const long long between = expect_agree(std::string("render sum(i in cameras(S)) project(i, ") +
                                         kDirectScreen + ", S at translate(0.01 * z, 0, 0))");
  EXPECT_GT(between, 25);
  EXPECT_LE(between, 50);
  // A warp that moves with the lens variable: the eye i lands at 1.5 i, still on the plane.
  EXPECT_GT(expect_agree(std::string("render sum(i in cameras(S)) project(i, ") + kDirectScreen +
                         ", warp(S, transform(translate(0.5 * i))))"),
            0);
}

TEST_F(DirectPath, TiledViewsClampToTheirOwnTiles) {
  // At most 4 layers: the 25 views share layers as tiles, each clamped to its own edge texels.
  EXPECT_EQ(
      expect_agree(std::string("render sum(i in cameras(S)) project(i, ") + kDirectScreen + ", S)",
                   4, "tiled"),
      25);
}

TEST_F(DirectPath, EyesOffThePlaneTakeTheGeneralProgram) {
  const std::string text = std::string("lightfield S = load(\"/mem/s.lf\")\nparam z = 0.9\n") +
                           "render project((0.01, 0, 0.05), " + kDirectScreen + ", S)\n";
  const Drawn gpu = draw(text, *lfs_, Backend::Gpu, true);
  EXPECT_EQ(gpu.stats.taps_per_pixel, 0);  // drawn by the general program
  EXPECT_GT(psnr_rgba(gpu.image, draw(text, *lfs_, Backend::Cpu, true).image), 45.0);
}

TEST_F(DirectPath, SplitFramesEqualTheWholeFrame) {
  const std::string text = std::string("lightfield S = load(\"/mem/s.lf\")\nparam z = 0.9\n") +
                           "render sum(i in cameras(S)) project(i, " + kDirectScreen + ", S)\n";
  const Drawn whole = draw(text, *lfs_, Backend::Gpu, true, 128);
  EXPECT_EQ(whole.stats.passes, 1);
  // 10 taps of 128 x 128 pixels a draw: 3 chunks of taps.
  const Drawn chunks = draw(text, *lfs_, Backend::Gpu, true, 128, 0, 10 * 128 * 128);
  EXPECT_EQ(chunks.stats.passes, 3);
  // One tap a draw: tiles of 64 x 64 and 25 chunks each.
  const Drawn split = draw(text, *lfs_, Backend::Gpu, true, 128, 0, 1);
  EXPECT_EQ(split.stats.passes, 4 * 25);
  EXPECT_LE(max_abs_diff(chunks.image, whole.image), 1e-5f);
  EXPECT_LE(max_abs_diff(split.image, whole.image), 1e-5f);
}

TEST_F(DirectPath, ParamsMoveTheFocusBetweenFramesWithoutANewRenderer) {
  Scene scene = parse_scene_text(std::string("lightfield S = load(\"/mem/s.lf\")\n"
                                             "param z = 0.9 in [0.1, 10]\n"
                                             "render sum(i in cameras(S)) project(i, ") +
                                     kDirectScreen + ", S)\n",
                                 "/mem/focus.lfs");
  RenderOptions o;
  o.width = o.height = 48;
  o.quiet = true;
  SceneNeeds needs = analyze_scene(scene, o, lfs_);
  load_needed_views(needs, true);
  GpuRenderer gpu(scene, needs, o);
  const Image near = gpu.draw();
  scene.params[0].value = 1.3;
  RenderStats st;
  const Image far = gpu.draw(&st);
  EXPECT_EQ(st.taps_per_pixel, 25);
  EXPECT_GT(max_abs_diff(near, far), 0.01f);  // the focus moved
  // --explain says which path drew the frame; the general program was never compiled.
  const std::string explained = gpu.explain();
  for (const char* part : {"  operators compiled in: cameras project sum (direct path)\n",
                           "  general program: not compiled (no frame has needed it)\n",
                           "  direct path: 25 texture taps per pixel", "draw calls per frame: 1\n"})
    EXPECT_NE(explained.find(part), std::string::npos) << part << " not in:\n" << explained;
  RenderOptions cpu = o;
  cpu.backend = Backend::Cpu;
  EXPECT_GT(psnr_rgba(far, render_cpu(scene, needs, cpu)), 45.0);
}

TEST(DirectTaps, HomographyMapsPixelsWhereTheRaysMeetTheStPlane) {
  // The taps' rows against the geometry: for pixels of a tilted screen, the ray from an eye
  // between cameras meets the ST plane at the (s, t) the rows give.
  LightFieldMap lfs{{"/mem/s.lf", capture(3, 8)}};
  Scene scene = parse_scene_text(
      "lightfield S = load(\"/mem/s.lf\")\n"
      "render project((0.007, -0.004, 0), plane(center: (0.05, 0, -0.8), right: (0.3, 0, -0.1), "
      "up: (0.02, 0.3, 0.05)), S)\n",
      "/mem/rows.lfs");
  RenderOptions o;
  SceneNeeds needs = analyze_scene(scene, o, &lfs);
  detail::EvalContext cx{&scene, &needs, true};
  const auto plan = gpu::plan_direct(cx, *scene.render);
  ASSERT_TRUE(plan.has_value());
  const LightField& lf = *needs.lightfields[0].lf;
  TextureLayout layout;
  layout.slot_of_view.resize(9);
  for (int v = 0; v < 9; ++v) layout.slot_of_view[size_t(v)] = v;
  const auto frame = gpu::direct_taps(cx, *plan, lf, layout);
  ASSERT_TRUE(frame.has_value());
  EXPECT_FALSE(frame->affine);
  ASSERT_EQ(frame->taps.size(), 4u);
  double weights = 0.0;
  for (const auto& t : frame->taps) weights += t.weight;
  EXPECT_NEAR(weights, 1.0, 1e-6);
  const Rect screen = Rect::from_center({0.05, 0, -0.8}, {0.3, 0, -0.1}, {0.02, 0.3, 0.05});
  for (int y = 0; y < 16; y += 5)
    for (int x = 0; x < 16; x += 3) {
      const Ray r = detail::pixel_ray({0.007, -0.004, 0}, screen, x, y, 16, 16);
      const auto hit = intersect_plane(r, lf.info().st);
      ASSERT_TRUE(hit.has_value());
      // ndc of the pixel centre, y up.
      const double nx = (x + 0.5) / 16 * 2 - 1, ny = 1 - (y + 0.5) / 16 * 2;
      for (const auto& t : frame->taps) {
        const double w = t.w[0] * nx + t.w[1] * ny + t.w[2];
        EXPECT_NEAR((t.s[0] * nx + t.s[1] * ny + t.s[2]) / w, hit->a, 1e-9);
        EXPECT_NEAR((t.t[0] * nx + t.t[1] * ny + t.t[2]) / w, 1.0 - hit->b, 1e-9);
      }
    }
}

}  // namespace
}  // namespace lf::test
