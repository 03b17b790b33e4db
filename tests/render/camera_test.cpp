// The scene's camera (`camera T`) and lfedit view's camera motion (add_view_motion): a rigid
// motion of every projection's eye, screen and lens samples, against the same projections
// written out moved; the statement's text and its errors; both backends.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <sstream>

#include "eval_support.hpp"
#include "field_program.hpp"
#include "lf/scene.hpp"

namespace lf::test {
namespace {

const Vec3 kC(0.01, -0.02, -1.0), kR(0.4, 0.0, 0.0), kU(0.0, 0.4, 0.0);

class Camera : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthScene scene = synth_backdrop();
    scene.spheres = synth_spheres().spheres;
    lfs_ = new LightFieldMap{{"/mem/l.lf", synthetic_lightfield(scene, 5, 32)}};
  }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;

  static std::string scene(const std::string& body) {
    return "lightfield L = load(\"/mem/l.lf\")\n" + body + "\n";
  }
  static Image cpu(const std::string& body) { return render_text(scene(body), *lfs_, 24, 24); }

  // A scene object rendered on a backend, with the needs made for it.
  static Image render_scene(Scene& s, Backend backend) {
    RenderOptions o;
    o.width = o.height = 24;
    o.quiet = true;
    o.backend = backend;
    SceneNeeds needs = analyze_scene(s, o, lfs_);
    load_needed_views(needs, true);
    if (backend == Backend::Cpu) return render_cpu(s, needs, o);
    GpuRenderer gpu(s, needs, o);
    return gpu.draw();
  }
};
LightFieldMap* Camera::lfs_ = nullptr;

// A rigid motion: a translation and a rotation about a tilted axis.
Mat4 motion() {
  return glm::translate(Mat4(1.0), Vec3(0.03, -0.02, 0.15)) *
         glm::rotate(Mat4(1.0), glm::radians(12.0), glm::normalize(Vec3(0.3, 1.0, 0.2)));
}
const char* kMotion = "translate(0.03, -0.02, 0.15) * rotate(axis: (0.3, 1.0, 0.2), degrees: 12)";

TEST_F(Camera, MovesTheEyeAndTheScreenOfAPinhole) {
  const Mat4 m = motion();
  const Vec3 e(0.01, 0.0, 0.0);
  Image moved =
      cpu("render project(" + vec(transform_point(m, e)) + ", " +
          plane(transform_point(m, kC), transform_dir(m, kR), transform_dir(m, kU)) + ", L)");
  Image camera = cpu(std::string("camera ") + kMotion + "\nrender project(" + vec(e) + ", " +
                     plane(kC, kR, kU) + ", L)");
  expect_images_near(camera, moved, 2e-5f, "camera vs moved projection");
  // And it is not the identity: the motion changes the picture.
  Image still = cpu("render project(" + vec(e) + ", " + plane(kC, kR, kU) + ", L)");
  EXPECT_LT(psnr_rgba(camera, still), 30.0);
}

TEST_F(Camera, MovesEveryLensSampleOfASum) {
  const Mat4 m = motion();
  const Vec3 a(-0.02, 0.0, 0.0), b(0.02, 0.01, 0.0), c(0.0, -0.02, 0.0);
  const std::string lens = "points(" + vec(a) + ", " + vec(b) + ", " + vec(c) + ")";
  const std::string moved_lens = "points(" + vec(transform_point(m, a)) + ", " +
                                 vec(transform_point(m, b)) + ", " + vec(transform_point(m, c)) +
                                 ")";
  Image moved =
      cpu("render sum(i in " + moved_lens + ") project(i, " +
          plane(transform_point(m, kC), transform_dir(m, kR), transform_dir(m, kU)) + ", L)");
  // The statement may stand after `render`.
  Image camera = cpu("render sum(i in " + lens + ") project(i, " + plane(kC, kR, kU) +
                     ", L)\ncamera " + kMotion);
  expect_images_near(camera, moved, 2e-5f, "camera vs moved lens");
}

TEST_F(Camera, TakesParamsAndLeavesTheNameFree) {
  // `camera` is a statement only where a statement starts: as a name it is free.
  const std::string body =
      "lightfield camera = L\nparam x = 0 in [-1, 1]\ncamera translate(x, 0, 0)\n"
      "render project(camera)";
  Scene s = parse_scene_text(scene(body), "/mem/cam.lfs");
  ASSERT_TRUE(s.camera);
  set_param(s, "x", 0.05);
  Image set = render_scene(s, Backend::Cpu);
  Image moved =
      cpu("render project((0.05, 0, 0), plane(center: (0.05, 0, -1), right: (1, 0, 0), "
          "up: (0, 1, 0)), L)");
  expect_images_near(set, moved, 2e-5f, "camera with a param set");
  EXPECT_NEAR(projection_view(s, analyze_scene(s, RenderOptions{}, lfs_)).camera[3][0], 0.05,
              1e-15);
}

TEST_F(Camera, ACameraThatLooksAwaySeesClearOnBothBackends) {
  // No ray of the frame meets the light field: pruning reads none of its views, and the GPU
  // program reads it as clear rather than failing for want of its texture.
  const std::string text = scene("camera translate(3, 0, 0)\nrender project(L)");
  Scene s = parse_scene_text(text, "/mem/away.lfs");
  for (Backend b : {Backend::Cpu, Backend::Gpu}) {
    const Image im = render_scene(s, b);
    float most = 0.0f;
    for (const Rgba& p : im.pixels) most = std::max({most, p.r, p.g, p.b, p.a});
    EXPECT_EQ(most, 0.0f) << (b == Backend::Cpu ? "cpu" : "gpu");
  }
}

TEST_F(Camera, ErrorsNameTheirPlace) {
  auto error_of = [&](const std::string& body) {
    try {
      parse_scene_text(scene(body), "/mem/bad.lfs");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string vec_camera = error_of("camera (1, 2, 3)\nrender project(L)");
  EXPECT_NE(vec_camera.find("bad.lfs:2:8: error: the camera must be a transform"),
            std::string::npos)
      << vec_camera;
  const std::string twice =
      error_of("camera translate(0, 0, 1)\ncamera scale(2)\nrender project(L)");
  EXPECT_NE(twice.find("bad.lfs:3:1: error: a scene has at most one 'camera' statement"),
            std::string::npos)
      << twice;
  const std::string missing = error_of("camera\nrender project(L)");
  EXPECT_NE(missing.find("bad.lfs:3:1: error: expected an expression after 'camera'"),
            std::string::npos)
      << missing;
}

TEST_F(Camera, StatementTextRoundTripsEveryRotation) {
  // camera_statement(M) parses back to M: small angles, 90 and 180 degrees (where the
  // quaternion's w vanishes), and random motions.
  std::vector<Mat4> motions = {Mat4(1.0),
                               glm::translate(Mat4(1.0), Vec3(0.1, 0, 0)),
                               glm::rotate(Mat4(1.0), 1e-7, Vec3(0, 1, 0)),
                               glm::rotate(Mat4(1.0), M_PI / 2, Vec3(1, 0, 0)),
                               glm::rotate(Mat4(1.0), M_PI, Vec3(0, 0, 1)),
                               glm::rotate(Mat4(1.0), M_PI, glm::normalize(Vec3(1, 1, 0))),
                               glm::rotate(Mat4(1.0), M_PI - 1e-9, glm::normalize(Vec3(0, 1, 1)))};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 40; ++k) {
    const Vec3 axis = glm::normalize(Vec3(u(rng), u(rng), u(rng)));
    motions.push_back(glm::translate(Mat4(1.0), Vec3(u(rng), u(rng), u(rng))) *
                      glm::rotate(Mat4(1.0), M_PI * u(rng), axis));
  }
  for (const Mat4& m : motions) {
    const std::string text = camera_statement(m);
    Scene s = parse_scene_text(scene(text + "\nrender project(L)"), "/mem/rt.lfs");
    const Mat4 back = projection_view(s, analyze_scene(s, RenderOptions{}, lfs_)).camera;
    double worst = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) worst = std::max(worst, std::abs(back[i][j] - m[i][j]));
    EXPECT_LT(worst, 1e-7) << text;
  }
  EXPECT_EQ(camera_statement(Mat4(1.0)), "camera translate(0, 0, 0)");
  EXPECT_EQ(camera_statement(glm::translate(Mat4(1.0), Vec3(0.5, 0, -2))),
            "camera translate(0.5, 0, -2)");
  // Not rigid: refused.
  EXPECT_THROW(camera_statement(glm::scale(Mat4(1.0), Vec3(2.0))), Error);
}

TEST_F(Camera, ViewMotionComposesAfterTheScenesCameraOnBothBackends) {
  // The scene's camera C, then the view's motion V in C's frame: the image of camera C * V.
  const Mat4 c = glm::translate(Mat4(1.0), Vec3(0.0, 0.01, 0.05)) *
                 glm::rotate(Mat4(1.0), glm::radians(-6.0), Vec3(1, 0, 0));
  const Mat4 v = motion();
  const std::string body = "render sum(i in cameras(L)) project(i, " + plane(kC, kR, kU) + ", L)";
  Scene viewed = parse_scene_text(scene(camera_statement(c) + "\n" + body), "/mem/v.lfs");
  const int first = add_view_motion(viewed);
  // The view's params are hidden: not settable by name.
  EXPECT_THROW(set_param(viewed, viewed.params[size_t(first)].name, 0.5), Error);
  Image identity = render_scene(viewed, Backend::Cpu);
  Image plain = cpu(camera_statement(c) + "\n" + body);
  expect_images_near(identity, plain, 1e-6f, "view motion at the identity");
  set_view_motion(viewed, first, v);
  Scene whole = parse_scene_text(scene(camera_statement(c * v) + "\n" + body), "/mem/w.lfs");
  Image want = render_scene(whole, Backend::Cpu);
  Image got = render_scene(viewed, Backend::Cpu);
  expect_images_near(got, want, 1e-5f, "C then V against camera C * V");
  EXPECT_LT(psnr_rgba(got, plain), 30.0);
  // The GPU program takes the motion as uniforms and agrees with the CPU.
  Image gpu = render_scene(viewed, Backend::Gpu);
  EXPECT_GT(psnr_rgba(gpu, want), 40.0);
  // A motion that is not rigid is refused.
  EXPECT_THROW(set_view_motion(viewed, first, glm::scale(Mat4(1.0), Vec3(1.0, 2.0, 1.0))), Error);
}

// ---- progressive refinement: a lens limited to fewer samples ---------------------------------

TEST(SpreadLens, KeepsTheWeightsSumAndSpreadsThePicks) {
  // A 9x9 grid of cameras with uneven weights.
  std::vector<detail::LensSample> all;
  double total = 0.0;
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 9; ++c) {
      all.push_back({Vec3(0.01 * c, 0.01 * r, 0.0), 1.0 + 0.1 * ((r * 9 + c) % 5)});
      total += all.back().weight;
    }
  for (int n : {1, 4, 8, 16, 80}) {
    const auto picks = detail::spread_lens(all, n);
    ASSERT_EQ(picks.size(), size_t(n));
    double sum = 0.0;
    for (const auto& p : picks) sum += p.weight;
    EXPECT_NEAR(sum, total, 1e-12 * total) << n;
    // The first pick is the centre camera.
    EXPECT_LT(glm::length(picks[0].point - Vec3(0.04, 0.04, 0.0)), 1e-12);
    // Spread: no two picks of n >= 4 closer than the grid spacing allows for n points in the
    // square (its side over ceil(sqrt(n)), less one spacing for the grid's rounding).
    if (n >= 4 && n <= 16) {
      double closest = HUGE_VAL;
      for (size_t i = 0; i < picks.size(); ++i)
        for (size_t j = i + 1; j < picks.size(); ++j)
          closest = std::min(closest, glm::length(picks[i].point - picks[j].point));
      EXPECT_GE(closest + 1e-12, 0.08 / std::ceil(std::sqrt(double(n))) - 0.01) << n;
    }
  }
  EXPECT_EQ(detail::spread_lens(all, 81).size(), 81u);
  EXPECT_EQ(detail::spread_lens(all, 500).size(), 81u);
}

TEST_F(Camera, FewerLensSamplesErrLessWithMoreAndTheBackendsAgree) {
  const std::string text = scene(
      "param z = 0.8 in [0.3, 3]\n"
      "render sum(i in disk(center: (0, 0, 0), right: (0.04, 0, 0), up: (0, 0.04, 0), samples: "
      "64)) project(i, plane(center: (0, 0, -z), right: (0.4 * z, 0, 0), up: (0, 0.4 * z, 0)), L)");
  auto with_limit = [&](int limit, Backend b) {
    RenderOptions o;
    o.width = o.height = 24;
    o.quiet = true;
    o.backend = b;
    o.lens_limit = limit;
    return render_scene_text(text, "/mem/limit.lfs", *lfs_, o);
  };
  const Image full = with_limit(0, Backend::Cpu);
  double last = 0.0;
  for (int n : {2, 8, 32}) {
    const Image cpu = with_limit(n, Backend::Cpu);
    const double db = psnr_rgba(cpu, full);
    EXPECT_GT(db, last) << n << " samples err no less than fewer";
    last = db;
    EXPECT_GE(psnr_rgba(with_limit(n, Backend::Gpu), cpu), 40.0) << n;
  }
  EXPECT_EQ(psnr_rgba(with_limit(64, Backend::Cpu), full), INFINITY);
  // The views read shrink with the samples: a refocus through the 25 cameras limited to 4 reads
  // the 4 cameras it picked.
  RenderOptions o;
  o.backend = Backend::Cpu;
  o.lens_limit = 4;
  Scene cams = parse_scene_text(
      scene("render sum(i in cameras(L)) project(i, plane(center: (0, 0, -1), right: (0.5, 0, 0), "
            "up: (0, 0.5, 0)), L)"),
      "/mem/cams.lfs");
  EXPECT_EQ(analyze_scene(cams, o, lfs_).lightfields[0].views.size(), 4u);
  o.lens_limit = 0;
  EXPECT_EQ(analyze_scene(cams, o, lfs_).lightfields[0].views.size(), 25u);
}

}  // namespace
}  // namespace lf::test
