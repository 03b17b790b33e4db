// Numerical stability: extreme and degenerate geometry never yields NaN or Inf, and known
// answers hold at extreme scales.
#include <gtest/gtest.h>

#include <algorithm>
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
  void SetUp() override { lfs_ = {{"/mem/l.lf", synthetic_lightfield(synth_spheres(), 3, 16)}}; }
  Image render(const std::string& body, RenderStats* stats = nullptr) {
    Image im =
        render_text("lightfield L = load(\"/mem/l.lf\")\n" + body + "\n", lfs_, 16, 16, stats);
    EXPECT_TRUE(all_finite(im)) << body;
    return im;
  }
  LightFieldMap lfs_;
};

TEST_F(Stability, RaysParallelToThePlanesReadClear) {
  // The screen stands at x = 1 facing the eye, which looks down +x: the rays of the middle row
  // (15 rows, row 7) run exactly parallel to the UV and ST planes, and read transparent black.
  Image side = render_text(
      "lightfield L = load(\"/mem/l.lf\")\nrender project((0, 0, -0.5), plane(center: (1, 0, "
      "-0.5), "
      "right: (0, 0.5, 0), up: (0, 0, 0.5)), L)\n",
      lfs_, 15, 15);
  EXPECT_TRUE(all_finite(side));
  for (int x = 0; x < 15; ++x) EXPECT_EQ(side.at(x, 7), Rgba(0.0f)) << "pixel " << x;
}

// 3x3 cameras whose views are each one colour, linear in the camera's x: quadrilinear sampling
// of a ray meeting the UV plane at x between the outer cameras gives exactly kBase + kSlope * x.
constexpr float kBase = 0.4f, kSlope = 10.0f;
std::shared_ptr<LightField> camera_ramp() {
  auto shape = make_lightfield(3, 3, 4, 4, [](int, int, int) { return Rgba(0.0f); });
  return make_lightfield(3, 3, 4, 4, [shape](int v, int, int) {
    const float value = kBase + kSlope * float(shape->info().camera_position(v).x);
    return Rgba(value, 0.5f, 0.25f, 1.0f);
  });
}

// The point where the ray from `eye` through the centre of pixel (x, y) of a w x h screen meets
// the plane z = 0 (the UV plane of these light fields).
Vec3 uv_hit(const Vec3& eye, const Vec3& center, const Vec3& right, const Vec3& up, int x, int y,
            int w, int h) {
  const double nx = 2.0 * (x + 0.5) / w - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / h;
  const Vec3 screen = center + nx * right + ny * up;
  return eye + (0.0 - eye.z) / (screen.z - eye.z) * (screen - eye);
}

TEST(StabilityUv, EyeOnTheUvPlaneReadsOnePointOfItOrNothing) {
  LightFieldMap lfs = {{"/mem/ramp.lf", camera_ramp()}};
  const std::string decl = "lightfield L = load(\"/mem/ramp.lf\")\n";
  // Inside the UV rectangle: every ray crosses it at the eye, so every pixel is the mean of the
  // cameras around (0.01, -0.005), whose colour is the ramp at x = 0.01.
  Image inside = render_text(decl +
                                 "render project((0.01, -0.005, 0), plane(center: (0, 0, -1), "
                                 "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
                             lfs);
  for (const auto& p : inside.pixels) {
    ASSERT_NEAR(p.r, kBase + kSlope * 0.01f, 1e-5f);
    ASSERT_NEAR(p.a, 1.0f, 1e-6f);
  }
  // (0.5, 0.5, 0) is outside the UV rectangle: every ray misses it.
  Image outside = render_text(decl +
                                  "render project((0.5, 0.5, 0), plane(center: (0, 0, -1), "
                                  "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
                              lfs);
  for (const auto& p : outside.pixels) ASSERT_EQ(p, Rgba(0.0f));
}

TEST(StabilityUv, RaysMissingTheUvRectangleAreTransparentBlackAndHitsAreExact) {
  auto lf = camera_ramp();
  LightFieldMap lfs = {{"/mem/ramp.lf", lf}};
  // An eye 0.5 m behind the cameras looking through a wide screen: the middle rays cross the
  // UV plane between the cameras, the outer ones far beside the array.
  const Vec3 eye(0.0, 0.0, 0.5), center(0.0, 0.0, -1.0), right(0.2, 0.0, 0.0), up(0.0, 0.2, 0.0);
  const int n = 32;
  Image im = render_text(
      "lightfield L = load(\"/mem/ramp.lf\")\nrender project((0, 0, 0.5), "
      "plane(center: (0, 0, -1), right: (0.2, 0, 0), up: (0, 0.2, 0)), L)\n",
      lfs, n, n);
  double cam_min = 1e9, cam_max = -1e9;
  for (int v = 0; v < lf->info().view_count(); ++v) {
    cam_min = std::min(cam_min, lf->info().camera_position(v).x);
    cam_max = std::max(cam_max, lf->info().camera_position(v).x);
  }
  const double spacing = (cam_max - cam_min) / 2.0;
  int hits = 0, misses = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const Vec3 p = uv_hit(eye, center, right, up, x, y, n, n);
      const Rgba got = im.at(x, y);
      if (std::abs(p.x) < cam_max - 1e-3 && std::abs(p.y) < cam_max - 1e-3) {
        ++hits;
        EXPECT_NEAR(got.r, kBase + kSlope * float(p.x), 2e-5f) << "pixel " << x << ", " << y;
        EXPECT_NEAR(got.a, 1.0f, 1e-6f) << "pixel " << x << ", " << y;
      } else if (std::abs(p.x) > cam_max + spacing || std::abs(p.y) > cam_max + spacing) {
        ++misses;
        EXPECT_EQ(got, Rgba(0.0f)) << "pixel " << x << ", " << y;
      }
    }
  // Both kinds are there in numbers (the band around the rectangle's edge is not judged).
  EXPECT_GE(hits, 16);
  EXPECT_GE(misses, 256);
}

TEST(StabilitySt, EyeOnTheStPlaneSeesOneTexelThroughEveryCamera) {
  // An eye at the centre of the ST plane: every ray meets ST at the eye, so all pixels read the
  // same ST point and only the camera (where the ray crosses UV) changes. Through views that
  // differ only in ST, every pixel is the sample at the ST centre: the mean of the four middle
  // texels of the 4x4 views.
  auto texel = [](int x, int y) { return Rgba(0.05f * x + 0.2f * y, 0.1f * x, 0.3f, 1.0f); };
  LightFieldMap lfs = {
      {"/mem/st.lf", make_lightfield(3, 3, 4, 4, [&](int, int x, int y) { return texel(x, y); })},
      {"/mem/ramp.lf", camera_ramp()}};
  const Rgba centre = 0.25f * (texel(1, 1) + texel(2, 1) + texel(1, 2) + texel(2, 2));
  // The screen beyond the eye is narrow enough that every ray crosses UV between the cameras.
  const std::string view =
      "render project((0, 0, -1), plane(center: (0, 0, -2), right: (0.01, 0, 0), "
      "up: (0, 0.01, 0)), L)\n";
  Image st = render_text("lightfield L = load(\"/mem/st.lf\")\n" + view, lfs, 8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(st.at(x, y)[c], centre[c], 1e-6f)
            << "pixel " << x << ", " << y << " channel " << c;
  // Through views that differ only by camera, the picture is the camera ramp where each ray
  // crosses UV: behind the eye, mirrored (x = -0.01 * ndc.x).
  Image cams = render_text("lightfield L = load(\"/mem/ramp.lf\")\n" + view, lfs, 8, 8);
  const Vec3 eye(0.0, 0.0, -1.0), c(0.0, 0.0, -2.0), r(0.01, 0.0, 0.0), u(0.0, 0.01, 0.0);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const Vec3 p = uv_hit(eye, c, r, u, x, y, 8, 8);
      EXPECT_NEAR(cams.at(x, y).r, kBase + kSlope * float(p.x), 1e-5f)
          << "pixel " << x << ", " << y;
    }
  EXPECT_GT(cams.at(0, 4).r, cams.at(7, 4).r);  // the left pixels see the right cameras
}

TEST_F(Stability, EyeOnTheScreenCentre) {
  // The eye exactly on the screen's centre pixel line: a zero-length ray for that pixel.
  render(
      "render project((0, 0, -1), plane(center: (0, 0, -1), right: (0.5, 0, 0), up: (0, 0.5, 0)), "
      "L)");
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
  Image here = render(
      "render project((0.01, 0, 0), plane(center: (0, 0, -0.9), right: (0.45, 0, 0), "
      "up: (0, 0.45, 0)), L)");
  Image there = render(
      "render project((100000.01, 100000, -100000), plane(center: (100000, 100000, -100000.9), "
      "right: (0.45, 0, 0), up: (0, 0.45, 0)), L at translate(100000, 100000, -100000))");
  expect_images_near(there, here, 1e-4f, "at 1e5 m");
}

TEST(StabilityGrids, OneByOneOneByNAndOnePixelViews) {
  // 1x1 grid: a pinhole at the camera reproduces the view, and one off it still reads it.
  auto one = make_lightfield(
      1, 1, 4, 4, [](int, int x, int y) { return Rgba(0.1f * x, 0.2f * y, 0.3f, 1.0f); });
  LightFieldMap lfs = {{"/mem/one.lf", one}};
  Image im = render_text(
      "lightfield L = load(\"/mem/one.lf\")\nrender project((0, 0, 0), plane(center: (0, 0, -1), "
      "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
      lfs, 4, 4);
  expect_images_near(im, one->view_image(0), 1e-6f, "1x1 grid");
  // 1xN grid: half way between two cameras is the mean of the two views.
  auto row = make_lightfield(
      1, 3, 4, 4, [](int v, int x, int) { return Rgba(0.25f * v, 0.1f * x, 0.0f, 1.0f); });
  lfs["/mem/row.lf"] = row;
  Image mid = render_text(
      "lightfield L = load(\"/mem/row.lf\")\nrender project((0.01, 0, 0), plane(center: (0.01, 0, "
      "-1), "
      "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
      lfs, 4, 4);
  Image want(4, 4);
  Image v1 = row->view_image(1), v2 = row->view_image(2);
  for (size_t k = 0; k < want.pixels.size(); ++k)
    want.pixels[k] = 0.5f * (v1.pixels[k] + v2.pixels[k]);
  // The screen is shifted with the eye, so the ST points are those of the views' pixels shifted
  // by 0.01 m on a 1 m wide plane of 4 texels: compare the colour channel that does not vary in x.
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_NEAR(mid.at(x, y).r, want.at(x, y).r, 1e-6);
  // One-pixel views: every ray inside the ST rectangle reads that pixel.
  auto dot =
      make_lightfield(2, 2, 1, 1, [](int v, int, int) { return Rgba(0.2f * v, 0.5f, 0.1f, 1.0f); });
  lfs["/mem/dot.lf"] = dot;
  Image d = render_text(
      "lightfield L = load(\"/mem/dot.lf\")\nrender project((-0.01, 0.01, 0), plane(center: (0, 0, "
      "-1), "
      "right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n",
      lfs, 8, 8);
  for (const auto& p : d.pixels) EXPECT_NEAR(p.r, 0.0f, 1e-6);  // camera 0 (top left) only
}

TEST_F(Stability, ZeroDivisionAndDegenerateFormsAreErrorsNotNaN) {
  EXPECT_THROW(
      render(
          "param z = 0\nrender project((0, 0, 0), plane(center: (0, 0, -1), right: (1 / z, 0, 0), "
          "up: (0, 1, 0)), L)"),
      Error);
  EXPECT_THROW(render("render project((0, 0, 0), plane(center: (0, 0, -1), right: (0, 0, 0), up: "
                      "(0, 1, 0)), L)"),
               Error);
  EXPECT_THROW(render("param s = 0\nrender project(L at scale(s))"), Error);
  EXPECT_THROW(render("render project(L at rotate(axis: (0, 0, 0), degrees: 10))"), Error);
}

}  // namespace
}  // namespace lf::test
