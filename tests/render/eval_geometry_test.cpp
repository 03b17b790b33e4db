// Instancing, warps, lenses and projections against analytic answers.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <sstream>

#include "eval_support.hpp"
#include "field_program.hpp"

namespace lf::test {
namespace {

class Geometry : public ::testing::Test {
 protected:
  void SetUp() override {
    SynthScene scene = synth_backdrop();
    SynthScene front = synth_spheres();
    scene.spheres = front.spheres;
    lfs_ = {{"/mem/l.lf", synthetic_lightfield(scene, 5, 32)}};
  }
  Image render(const std::string& body, int size = 32) {
    return render_text("lightfield L = load(\"/mem/l.lf\")\n" + body + "\n", lfs_, size, size);
  }
  LightFieldMap lfs_;
};

TEST_F(Geometry, PinholeAtACameraThroughTheStPlaneReproducesThatView) {
  auto lf = lfs_.at("/mem/l.lf");
  for (int v : {0, 7, 12, 24}) {
    Vec3 eye = lf->info().camera_position(v);
    Image im = render("render project(" + vec(eye) + ", " +
                      plane({0, 0, -1}, {0.5, 0, 0}, {0, 0.5, 0}) + ", L)");
    expect_images_near(im, lf->view_image(v), 1e-6f, "view " + std::to_string(v));
  }
}

TEST_F(Geometry, InstanceEqualsMovingTheEyeTheOtherWay) {
  // (L at T)(r) = L(T^-1 r): seen from T(e) through T(S), the instance looks like L from e via S.
  const Vec3 e(0.01, -0.005, 0.0);
  const std::string t = "translate(0.3, -0.2, 0.1) * rotate(axis: (0, 1, 0), degrees: 30)";
  Mat4 m = glm::translate(Mat4(1.0), Vec3(0.3, -0.2, 0.1)) *
           glm::rotate(Mat4(1.0), glm::radians(30.0), Vec3(0, 1, 0));
  Vec3 c = transform_point(m, {0, 0, -1}), r = transform_dir(m, {0.5, 0, 0}),
       u = transform_dir(m, {0, 0.5, 0});
  Image moved = render("render project(" + vec(transform_point(m, e)) + ", " + plane(c, r, u) +
                       ", L at " + t + ")");
  Image plain = render("render project(" + vec(e) + ", " +
                       plane({0, 0, -1}, {0.5, 0, 0}, {0, 0.5, 0}) + ", L)");
  expect_images_near(moved, plain, 1e-5f, "instance");
}

TEST_F(Geometry, WarpByATransformIsTheInverseInstance) {
  Image w =
      render(std::string("render ") + kPinhole + "warp(L, transform(translate(0.05, 0.02, 0))))");
  Image a = render(std::string("render ") + kPinhole + "L at translate(-0.05, -0.02, 0))");
  expect_images_near(w, a, 1e-6f, "warp(transform) vs at");
}

TEST_F(Geometry, TwistOfZeroIsIdentityAndBlendOfOneWarpIsThatWarp) {
  Image plain = render(std::string("render ") + kPinhole + "L)");
  expect_images_near(render(std::string("render ") + kPinhole +
                            "warp(L, twist(axis: (0, 1, 0), origin: (0, 0, -1), "
                            "degrees_per_metre: 0)))"),
                     plain, 1e-6f, "twist 0");
  const std::string t = "transform(translate(0.02, 0, 0))";
  expect_images_near(render(std::string("render ") + kPinhole + "warp(L, blend(" + t + ", " + t +
                            ", w1: (0, 0, -1), w2: (0, 1, -1))))"),
                     render(std::string("render ") + kPinhole + "warp(L, " + t + "))"), 1e-6f,
                     "blend(F, F)");
}

TEST(RayOps, TwistTurnsEachPlanePointByItsHeight) {
  // Axis y through the origin; UV plane z = 0, ST plane z = -1; 90 degrees per metre.
  detail::RayOp op;
  op.kind = detail::RayOp::Kind::Twist;
  op.axis = Vec3(0, 1, 0);
  op.origin = Vec3(0, 0, 0);
  op.radians_per_metre = M_PI / 2;
  op.uv = Rect{{-1, -1, 0}, {2, 0, 0}, {0, 2, 0}};
  op.st = Rect{{-1, -1, -1}, {2, 0, 0}, {0, 2, 0}};
  // A ray at height 1 through (0.5, 1, 0) and (0.5, 1, -1).
  Ray r{{0.5, 1, 0}, {0, 0, -1}};
  ASSERT_TRUE(detail::apply_ray_ops({op}, r));
  // Both points sit at height 1: turned by 90 degrees about y, (x, z) -> (z, -x).
  Vec3 pu = r.origin;
  Vec3 ps = r.origin + r.dir;
  EXPECT_NEAR(pu.x, 0.0, 1e-12);
  EXPECT_NEAR(pu.z, -0.5, 1e-12);
  EXPECT_NEAR(ps.x, -1.0, 1e-12);
  EXPECT_NEAR(ps.z, -0.5, 1e-12);
  EXPECT_NEAR(pu.y, 1.0, 1e-12);
  // A ray parallel to the planes has no plane points: undefined, read as clear.
  Ray parallel{{0, 0, -0.5}, {1, 0, 0}};
  EXPECT_FALSE(detail::apply_ray_ops({op}, parallel));
}

TEST(RayOps, BlendFollowsTheNearerPoint) {
  detail::RayOp f1, f2, blend;
  f1.kind = f2.kind = detail::RayOp::Kind::Affine;
  f1.m = glm::translate(Mat4(1.0), Vec3(1, 0, 0));
  f2.m = glm::translate(Mat4(1.0), Vec3(0, 1, 0));
  blend.kind = detail::RayOp::Kind::Blend;
  blend.f1 = std::make_shared<detail::RayOp>(f1);
  blend.f2 = std::make_shared<detail::RayOp>(f2);
  blend.w1 = Vec3(0, 0, -1);  // on the test ray: F1 alone
  blend.w2 = Vec3(5, 0, -1);
  blend.uv = Rect{{-1, -1, 0}, {2, 0, 0}, {0, 2, 0}};
  blend.st = Rect{{-1, -1, -1}, {2, 0, 0}, {0, 2, 0}};
  Ray r{{0, 0, 0}, {0, 0, -1}};
  ASSERT_TRUE(detail::apply_ray_ops({blend}, r));
  EXPECT_NEAR(r.origin.x, 1.0, 1e-12);
  EXPECT_NEAR(r.origin.y, 0.0, 1e-12);
  // Half way between the two points: the mean of the two warps.
  blend.w1 = Vec3(-1, 0, -1);
  blend.w2 = Vec3(1, 0, -1);
  Ray m{{0, 0, 0}, {0, 0, -1}};
  ASSERT_TRUE(detail::apply_ray_ops({blend}, m));
  EXPECT_NEAR(m.origin.x, 0.5, 1e-12);
  EXPECT_NEAR(m.origin.y, 0.5, 1e-12);
}

TEST_F(Geometry, SumOverCamerasThroughTheStPlaneIsTheMeanOfTheViews) {
  auto lf = lfs_.at("/mem/l.lf");
  Image sum = render(std::string("render sum(i in cameras(L)) project(i, ") +
                     plane({0, 0, -1}, {0.5, 0, 0}, {0, 0.5, 0}) + ", L)");
  Image mean(32, 32);
  int n = lf->info().view_count();
  for (int v = 0; v < n; ++v) {
    Image view = lf->view_image(v);
    for (size_t k = 0; k < mean.pixels.size(); ++k) mean.pixels[k] += view.pixels[k] / float(n);
  }
  expect_images_near(sum, mean, 1e-5f, "sum over cameras");
}

TEST_F(Geometry, PointsLensIsTheMeanOfItsPinholes) {
  const std::string s = plane({0, 0, -0.8}, {0.4, 0, 0}, {0, 0.4, 0});
  Image both =
      render("render sum(i in points((0.01, 0, 0), (-0.02, 0.01, 0))) project(i, " + s + ", L)");
  Image p1 = render("render project((0.01, 0, 0), " + s + ", L)");
  Image p2 = render("render project((-0.02, 0.01, 0), " + s + ", L)");
  Image mean = p1;
  for (size_t k = 0; k < mean.pixels.size(); ++k)
    mean.pixels[k] = 0.5f * (p1.pixels[k] + p2.pixels[k]);
  expect_images_near(both, mean, 1e-6f, "points lens");
}

TEST_F(Geometry, DiskOfZeroRadiusIsAPinhole) {
  const std::string s = plane({0, 0, -0.8}, {0.4, 0, 0}, {0, 0.4, 0});
  expect_images_near(
      render("render sum(i in disk(center: (0.01, 0, 0), right: (0, 0, 0), up: (0, 0, 0), "
             "samples: 9)) project(i, " +
             s + ", L)"),
      render("render project((0.01, 0, 0), " + s + ", L)"), 1e-6f, "disk of radius 0");
}

TEST(Lenses, DiskSamplesFillTheEllipseEvenly) {
  Scene scene = parse_scene_text(
      "render sum(i in disk(center: (1, 2, 3), right: (0.5, 0, 0), up: (0, 0.25, 0), samples: 400))"
      " project(clear)\n",
      "/mem/disk.lfs");
  const ir::Node& lens = scene.render->lens();
  SceneNeeds needs;
  detail::EvalContext cx{&scene, &needs};
  auto samples = detail::eval_lens(cx, lens, detail::Env{});
  ASSERT_EQ(samples.size(), 400u);
  Vec3 mean(0.0);
  double weight = 0.0;
  int inner = 0;
  for (const auto& s : samples) {
    double x = (s.point.x - 1) / 0.5, y = (s.point.y - 2) / 0.25;
    EXPECT_LE(x * x + y * y, 1.0 + 1e-12);
    EXPECT_DOUBLE_EQ(s.point.z, 3.0);
    if (x * x + y * y <= 0.25) ++inner;
    mean += s.point * s.weight;
    weight += s.weight;
  }
  EXPECT_NEAR(weight, 1.0, 1e-12);
  EXPECT_NEAR(mean.x, 1.0, 0.01);
  EXPECT_NEAR(mean.y, 2.0, 0.01);
  // Area-uniform: a quarter of the samples inside half the radius.
  EXPECT_NEAR(inner, 100, 3);
}

}  // namespace
}  // namespace lf::test
