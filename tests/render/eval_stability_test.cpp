// Numerical stability: extreme and degenerate geometry never yields NaN or Inf, and known
// answers hold at extreme scales.
#include <gtest/gtest.h>

#include <sstream>

#include "eval_support.hpp"
#include "lf/error.hpp"

namespace lf::test {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

class Stability : public ::testing::Test {
 protected:
  void SetUp() override {
    lfs_ = {{"/mem/l.lf", synthetic_lightfield(synth_spheres(), 3, 16)}};
  }
  Image render(const std::string& body, RenderStats* stats = nullptr) {
    Image im = render_text("lightfield L = load(\"/mem/l.lf\")\n" + body + "\n", lfs_, 16, 16, stats);
    EXPECT_TRUE(all_finite(im)) << body;
    return im;
  }
  LightFieldMap lfs_;
};

TEST_F(Stability, RaysParallelToThePlanesReadClear) {
  // The screen stands at x = 1 facing the eye, which looks down +x: the rays of the middle row
  // (15 rows, row 7) run exactly parallel to the UV and ST planes, and read transparent black.
  Image side = render_text(
      "lightfield L = load(\"/mem/l.lf\")\nrender project((0, 0, -0.5), plane(center: (1, 0, -0.5), "
      "right: (0, 0.5, 0), up: (0, 0, 0.5)), L)\n",
      lfs_, 15, 15);
  EXPECT_TRUE(all_finite(side));
  for (int x = 0; x < 15; ++x) EXPECT_EQ(side.at(x, 7), Rgba(0.0f)) << "pixel " << x;
}

TEST_F(Stability, EyeOnTheUvPlaneAndOnTheStPlane) {
  Image on_uv = render("render project((0.5, 0.5, 0), plane(center: (0, 0, -1), right: (0.5, 0, 0), "
                       "up: (0, 0.5, 0)), L)");
  // (0.5, 0.5, 0) is outside the UV rectangle: every ray misses it.
  for (const auto& p : on_uv.pixels) EXPECT_EQ(p, Rgba(0.0f));
  // An eye on the ST plane: every ray meets ST at the eye, so all pixels agree in texel and only
  // the camera (UV point) changes.
  render("render project((0, 0, -1), plane(center: (0, 0, -2), right: (0.5, 0, 0), up: (0, 0.5, 0)), L)");
  // The eye exactly on the screen's centre pixel line: a zero-length ray for that pixel.
  render("render project((0, 0, -1), plane(center: (0, 0, -1), right: (0.5, 0, 0), up: (0, 0.5, 0)), L)");
}

TEST_F(Stability, FocalPlanesAtOneMicronAndAThousandKilometres) {
  for (double z : {1e-6, 1e6}) {
    RenderStats stats;
    Image im = render("param z = " + num(z) +
                          "\nrender sum(i in cameras(L)) project(i, plane(center: (0, 0, -z), "
                          "right: (0.5 * z, 0, 0), up: (0, 0.5 * z, 0)), L)",
                      &stats);
    EXPECT_EQ(stats.nonfinite_fixed, 0);
  }
  // At 1e6 m every camera looks along (almost) the same direction: the refocused image is the
  // mean of the views sampled at (almost) the same ST point, which is what a plane at 1e6 m
  // through one camera shows, averaged. Check against the pinhole mean directly.
  Image far = render(
      "render sum(i in cameras(L)) project(i, plane(center: (0, 0, -1e6), right: (5e5, 0, 0), up: "
      "(0, 5e5, 0)), L)");
  Image mean(16, 16);
  auto lf = lfs_.at("/mem/l.lf");
  for (int v = 0; v < 9; ++v) {
    Vec3 e = lf->info().camera_position(v);
    std::string x = num(e.x), y = num(e.y);
    Image p = render("render project((" + x + ", " + y + ", 0), plane(center: (" + x + ", " + y +
                     ", -1e6), right: (5e5, 0, 0), up: (0, 5e5, 0)), L)");
    for (size_t k = 0; k < mean.pixels.size(); ++k) mean.pixels[k] += p.pixels[k] / 9.0f;
  }
  expect_images_near(far, mean, 2e-3f, "refocus at 1e6 m");
}

TEST_F(Stability, CoordinatesAtOneHundredKilometres) {
  // The same view, with the light field, the eye and the screen all moved 1e5 m away.
  Image here = render("render project((0.01, 0, 0), plane(center: (0, 0, -0.9), right: (0.45, 0, 0), "
                      "up: (0, 0.45, 0)), L)");
  Image there = render(
      "render project((100000.01, 100000, -100000), plane(center: (100000, 100000, -100000.9), "
      "right: (0.45, 0, 0), up: (0, 0.45, 0)), L at translate(100000, 100000, -100000))");
  expect_images_near(there, here, 1e-4f, "at 1e5 m");
}

TEST(StabilityGrids, OneByOneOneByNAndOnePixelViews) {
  // 1x1 grid: a pinhole at the camera reproduces the view, and one off it still reads it.
  auto one = make_lightfield(1, 1, 4, 4, [](int, int x, int y) {
    return Rgba(0.1f * x, 0.2f * y, 0.3f, 1.0f);
  });
  LightFieldMap lfs = {{"/mem/one.lf", one}};
  Image im = render_text(
      "lightfield L = load(\"/mem/one.lf\")\nrender project((0, 0, 0), plane(center: (0, 0, -1), "
      "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
      lfs, 4, 4);
  expect_images_near(im, one->view_image(0), 1e-6f, "1x1 grid");
  // 1xN grid: half way between two cameras is the mean of the two views.
  auto row = make_lightfield(1, 3, 4, 4, [](int v, int x, int) {
    return Rgba(0.25f * v, 0.1f * x, 0.0f, 1.0f);
  });
  lfs["/mem/row.lf"] = row;
  Image mid = render_text(
      "lightfield L = load(\"/mem/row.lf\")\nrender project((0.01, 0, 0), plane(center: (0.01, 0, -1), "
      "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
      lfs, 4, 4);
  Image want(4, 4);
  Image v1 = row->view_image(1), v2 = row->view_image(2);
  for (size_t k = 0; k < want.pixels.size(); ++k) want.pixels[k] = 0.5f * (v1.pixels[k] + v2.pixels[k]);
  // The screen is shifted with the eye, so the ST points are those of the views' pixels shifted
  // by 0.01 m on a 1 m wide plane of 4 texels: compare the colour channel that does not vary in x.
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_NEAR(mid.at(x, y).r, want.at(x, y).r, 1e-6);
  // One-pixel views: every ray inside the ST rectangle reads that pixel.
  auto dot = make_lightfield(2, 2, 1, 1, [](int v, int, int) { return Rgba(0.2f * v, 0.5f, 0.1f, 1.0f); });
  lfs["/mem/dot.lf"] = dot;
  Image d = render_text(
      "lightfield L = load(\"/mem/dot.lf\")\nrender project((-0.01, 0.01, 0), plane(center: (0, 0, -1), "
      "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
      lfs, 8, 8);
  for (const auto& p : d.pixels) EXPECT_NEAR(p.r, 0.0f, 1e-6);  // camera 0 (top left) only
}

TEST_F(Stability, ZeroDivisionAndDegenerateFormsAreErrorsNotNaN) {
  EXPECT_THROW(render("param z = 0\nrender project((0, 0, 0), plane(center: (0, 0, -1), right: (1 / z, 0, 0), "
                      "up: (0, 1, 0)), L)"),
               Error);
  EXPECT_THROW(render("render project((0, 0, 0), plane(center: (0, 0, -1), right: (0, 0, 0), up: (0, 1, 0)), L)"),
               Error);
  EXPECT_THROW(render("param s = 0\nrender project(L at scale(s))"), Error);
  EXPECT_THROW(render("render project(L at rotate(axis: (0, 0, 0), degrees: 10))"), Error);
}

}  // namespace
}  // namespace lf::test
