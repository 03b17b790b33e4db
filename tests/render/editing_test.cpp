// How deformation and refocus are shown (issue 11): twists that undo each other, a synthetic
// aperture sweep that is sharpest at the depth of the textured plane, and a disk aperture that
// converges as its samples grow. Synthetic light fields in memory; the CPU reference evaluator
// and, where EGL offers one, the GPU backend (llvmpipe in CI).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "eval_support.hpp"
#include "field_program.hpp"

namespace lf::test {
namespace {

bool have_gpu() { return gpu_description().rfind("GPU: none", 0) != 0; }

std::vector<Backend> backends() {
  std::vector<Backend> b{Backend::Cpu};
  if (have_gpu()) b.push_back(Backend::Gpu);
  return b;
}

const char* backend_name(Backend b) { return b == Backend::Cpu ? "CPU" : "GPU"; }

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

struct Rendered {
  Image image;
  double seconds = 0.0;  // the whole render_scene_text call (GPU: start-up included)
  double draw_ms = 0.0;  // GPU: the frame's draws and read-back
};

Rendered render_on(const std::string& text, const LightFieldMap& lfs, Backend backend, int size) {
  RenderOptions o;
  o.width = o.height = size;
  o.quiet = true;
  o.backend = backend;
  RenderStats stats;
  const auto t0 = std::chrono::steady_clock::now();
  Rendered r;
  r.image = render_scene_text(text, "/mem/editing.lfs", lfs, o, &stats);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.draw_ms = std::accumulate(stats.draw_ms.begin(), stats.draw_ms.end(), 0.0);
  EXPECT_EQ(stats.nonfinite_fixed, 0) << "non-finite pixels were produced";
  EXPECT_TRUE(all_finite(r.image));
  return r;
}

// ---- Twists ---------------------------------------------------------------------------------

std::string twist(const std::string& axis, const std::string& origin, double k) {
  return "twist(axis: " + axis + ", origin: " + origin + ", degrees_per_metre: " + number(k) + ")";
}

class Twist : public ::testing::Test {
 protected:
  // The demo's spheres over its backdrop, 5x5 cameras 2 cm apart, ST plane z = -1, float texels.
  static void SetUpTestSuite() {
    SynthScene scene = synth_backdrop();
    scene.spheres = synth_spheres().spheres;
    lfs_ = new LightFieldMap{{"/mem/l.lf", synthetic_lightfield(scene, 5, 64)}};
  }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;

  // `field` seen from an eye between the cameras (so that neither plane point of a ray is fixed)
  // through the ST rectangle, 64x64.
  static Image show(const std::string& field, Backend b) {
    const std::string text =
        "lightfield L = load(\"/mem/l.lf\")\n"
        "render project((0.013, -0.007, 0), plane(center: (0, 0, -1), right: (0.5, 0, 0), "
        "up: (0, 0.5, 0)), " +
        field + ")\n";
    return render_on(text, *lfs_, b, 64).image;
  }
  static Image there_and_back(const std::string& axis, const std::string& origin, double k,
                              Backend b) {
    return show("warp(warp(L, " + twist(axis, origin, k) + "), " + twist(axis, origin, -k) + ")",
                b);
  }
};
LightFieldMap* Twist::lfs_ = nullptr;

TEST_F(Twist, OfZeroDegreesPerMetreIsTheIdentity) {
  // Measured: identical pixels on both backends (the turn by 0 and the rejoined ray reproduce
  // the lookups exactly); asserted to float rounding so that a compiler's contraction may differ.
  for (Backend b : backends()) {
    SCOPED_TRACE(backend_name(b));
    const Image plain = show("L", b);
    for (const char* axis : {"(0, 1, 0)", "(0.3, 1, 0.2)"}) {
      const Image zero = show("warp(L, " + twist(axis, "(0.02, 0.1, -1.05)", 0.0) + ")", b);
      const double db = psnr_rgba(zero, plain);
      std::printf("twist of 0 about %s on %s: %.2f dB, largest difference %.3g\n", axis,
                  backend_name(b), db, max_abs_diff(zero, plain));
      EXPECT_GE(db, 60.0) << axis;
      EXPECT_LE(max_abs_diff(zero, plain), 1e-6f) << axis;
    }
  }
}

TEST_F(Twist, AboutTheNormalOfThePlanesTheOppositeTwistUndoesItExactly) {
  // An axis along z turns each plane within itself (UV by k * its height, ST by k * its height,
  // different angles: a real twist), so the twisted ray meets the planes at the turned points,
  // and the opposite twist measures the same heights and turns them back.
  const char* axis = "(0, 0, 1)";
  const char* origin = "(0.03, -0.02, -0.5)";
  const double k = 30.0;
  Image cpu_once;
  for (Backend b : backends()) {
    SCOPED_TRACE(backend_name(b));
    const Image plain = show("L", b);
    const Image once = show("warp(L, " + twist(axis, origin, k) + ")", b);
    const Image back = there_and_back(axis, origin, k, b);
    const double once_db = psnr_rgba(once, plain), back_db = psnr_rgba(back, plain);
    std::printf(
        "twist about z, %g deg/m, on %s: once %.2f dB, there and back %.2f dB (largest "
        "difference %.3g)\n",
        k, backend_name(b), once_db, back_db, max_abs_diff(back, plain));
    EXPECT_LT(once_db, 25.0);  // measured 9.9 dB: the twist does move the picture
    EXPECT_GE(back_db, 60.0);  // measured: identical pixels
    if (b == Backend::Cpu)
      cpu_once = once;
    else
      EXPECT_GE(psnr_rgba(once, cpu_once), 45.0);
  }
}

TEST_F(Twist, AboutAnAxisInThePlanesTheOppositeTwistUndoesItToSecondOrder) {
  // The demo's twist: axis y through (0, 0, -1.05). A turn about an axis lying in the planes
  // carries the plane points off their planes; the twisted ray meets the planes elsewhere, at
  // other heights, so twist(-k) turns those by other angles than twist(k) turned the originals.
  // The composition is the identity to first order in k, its error ~ k^2: 12 dB per halving.
  const char* axis = "(0, 1, 0)";
  const char* origin = "(0, 0, -1.05)";
  for (Backend b : backends()) {
    SCOPED_TRACE(backend_name(b));
    const Image plain = show("L", b);
    EXPECT_LT(psnr_rgba(show("warp(L, " + twist(axis, origin, 30.0) + ")", b), plain),
              25.0);  // measured 13.5 dB
    std::vector<double> db;
    for (double k : {30.0, 15.0, 7.5}) {
      db.push_back(psnr_rgba(there_and_back(axis, origin, k, b), plain));
      std::printf("twist about y, %g deg/m, on %s: there and back %.2f dB\n", k, backend_name(b),
                  db.back());
    }
    // Measured 33.8, 45.4 and 57.3 dB on both backends.
    EXPECT_GE(db[0], 31.0);
    EXPECT_GE(db[2], 52.0);
    EXPECT_GE(db[1], db[0] + 10.0);
    EXPECT_GE(db[2], db[1] + 10.0);
  }
}

TEST(TwistRays, TheOppositeTwistIsTheInverseOnlyAboutTheNormalOfThePlanes) {
  // The ray-level reason for the two tests above. Planes z = 0 (UV) and z = -1 (ST); rays
  // through a grid of UV and ST points; the error is how far the ray after twist(k), twist(-k)
  // meets the ST plane from where the original did (the UV points are compared the same way).
  auto op = [](const Vec3& axis, const Vec3& origin, double degrees_per_metre) {
    detail::RayOp t;
    t.kind = detail::RayOp::Kind::Twist;
    t.axis = glm::normalize(axis);
    t.origin = origin;
    t.radians_per_metre = degrees_per_metre * M_PI / 180.0;
    t.uv = Rect{{-0.05, -0.05, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
    t.st = Rect{{-0.5, -0.5, -1}, {1, 0, 0}, {0, 1, 0}};
    return t;
  };
  auto worst = [&](const Vec3& axis, const Vec3& origin, double k) {
    double e = 0.0;
    for (double u : {-0.04, 0.0, 0.03})
      for (double sx : {-0.45, -0.1, 0.2, 0.45})
        for (double sy : {-0.45, 0.05, 0.3}) {
          const Vec3 pu(u, -u, 0), ps(sx, sy, -1);
          Ray r{pu, ps - pu};
          EXPECT_TRUE(detail::apply_ray_ops({op(axis, origin, k), op(axis, origin, -k)}, r));
          const double tu = -r.origin.z / r.dir.z, ts = (-1.0 - r.origin.z) / r.dir.z;
          e = std::max({e, glm::length(r.origin + tu * r.dir - pu),
                        glm::length(r.origin + ts * r.dir - ps)});
        }
    return e;
  };
  EXPECT_LT(worst({0, 0, 1}, {0.03, -0.02, -0.5}, 30.0), 1e-12);
  const double e30 = worst({0, 1, 0}, {0, 0, -1.05}, 30.0);
  const double e15 = worst({0, 1, 0}, {0, 0, -1.05}, 15.0);
  std::printf(
      "twist about y there and back: the ray moves up to %.3g m at 30 deg/m, %.3g m at "
      "15 deg/m on the ST plane\n",
      e30, e15);
  EXPECT_GT(e30, 1e-3);              // not the inverse
  EXPECT_NEAR(e30 / e15, 4.0, 0.8);  // second order in k
}

// ---- Refocus --------------------------------------------------------------------------------

// A checkered plane (10 cm squares) 2 m in front of a 7x7 array of cameras 4 cm apart (a 24 cm
// aperture), ST plane at 1 m, 128x128 float views.
constexpr double kPlaneDepth = 2.0;

class Refocus : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    CaptureOptions c;
    c.rows = c.cols = 7;
    c.spacing = 0.04;
    c.st_depth = 1.0;
    c.st_half_width = c.st_half_height = 0.5;
    c.width = c.height = 128;
    c.color_space = ColorSpace::Linear;
    Capture cap = render_capture(synth_checker_plane(kPlaneDepth, 1.5, 0.1), c);
    lfs_ = new LightFieldMap{{"/mem/p.lf", LightField::from_views(cap.info, cap.views)}};
  }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;

  // Through every point of `lens` onto the focal plane z = -d, its extent scaled with d (a 33
  // degree view, narrow enough that every ray of every eye in the aperture meets the ST
  // rectangle), 64x64.
  static Rendered focus(const std::string& lens, double d, Backend b) {
    const std::string text = "lightfield P = load(\"/mem/p.lf\")\nrender sum(i in " + lens +
                             ") project(i, plane(center: (0, 0, " + number(-d) + "), right: (" +
                             number(0.3 * d) + ", 0, 0), up: (0, " + number(0.3 * d) +
                             ", 0)), P)\n";
    return render_on(text, *lfs_, b, 64);
  }
};
LightFieldMap* Refocus::lfs_ = nullptr;

// Mean squared gradient of the luminance (central differences), away from a 2-pixel border.
double sharpness(const Image& im) {
  auto lum = [&](int x, int y) {
    const Rgba& p = im.at(x, y);
    return 0.2126 * p.r + 0.7152 * p.g + 0.0722 * p.b;
  };
  double sum = 0.0;
  long long n = 0;
  for (int y = 2; y < im.height - 2; ++y)
    for (int x = 2; x < im.width - 2; ++x) {
      const double gx = 0.5 * (lum(x + 1, y) - lum(x - 1, y));
      const double gy = 0.5 * (lum(x, y + 1) - lum(x, y - 1));
      sum += gx * gx + gy * gy;
      ++n;
    }
  return sum / double(n);
}

TEST(Sharpness, FallsWhenAnImageIsBlurred) {
  Image a(32, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      a.at(x, y) = ((x / 4 + y / 4) % 2) ? Rgba(1.0f) : Rgba(0.0f, 0.0f, 0.0f, 1.0f);
  Image b = a;
  for (int y = 1; y < 31; ++y)
    for (int x = 1; x < 31; ++x) {
      Rgba s(0.0f);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s = s + a.at(x + dx, y + dy) * (1.0f / 9.0f);
      b.at(x, y) = s;
    }
  EXPECT_LT(sharpness(b), 0.8 * sharpness(a));
  EXPECT_EQ(sharpness(Image(32, 32, Rgba(0.5f, 0.5f, 0.5f, 1.0f))), 0.0);
}

TEST_F(Refocus, SyntheticApertureThroughTheCamerasIsSharpestAtThePlanesDepth) {
  std::vector<double> depths, sharp;
  std::printf("refocus through the 49 cameras (CPU), plane at %.2f m:\n  depth  sharpness\n",
              kPlaneDepth);
  for (int k = 0; k <= 10; ++k) {
    depths.push_back(1.0 + 0.25 * k);
    sharp.push_back(sharpness(focus("cameras(P)", depths.back(), Backend::Cpu).image));
    std::printf("  %5.2f  %.5f\n", depths.back(), sharp.back());
  }
  const size_t at = size_t(std::max_element(sharp.begin(), sharp.end()) - sharp.begin());
  EXPECT_EQ(depths[at], kPlaneDepth);
  ASSERT_TRUE(at > 0 && at + 1 < sharp.size());
  // Measured 0.0344, 0.0548, 0.0412 at 1.75, 2.0, 2.25: a step away loses a quarter or more.
  EXPECT_LT(sharp[at - 1], 0.85 * sharp[at]);
  EXPECT_LT(sharp[at + 1], 0.85 * sharp[at]);
  // Falling on either side, from 1.5 to 3.5 m. Nearer still, at 1 m, the camera-to-camera
  // shift on the plane (4 cm) is 40% of a square, and the 7 copies spread over 2.4 squares
  // regain a little contrast (0.00035 against 0.00008 at 1.25 m): the side lobe of a box filter.
  for (size_t i = 2; i < at; ++i) EXPECT_LT(sharp[i], sharp[i + 1]) << depths[i];
  for (size_t i = at + 1; i < sharp.size(); ++i) EXPECT_LT(sharp[i], sharp[i - 1]) << depths[i];

  if (!have_gpu()) return;
  for (double d : {2.0, 2.5}) {
    const double db = psnr_rgba(focus("cameras(P)", d, Backend::Gpu).image,
                                focus("cameras(P)", d, Backend::Cpu).image);
    std::printf("refocus at %.2f m: GPU against CPU %.1f dB\n", d, db);
    EXPECT_GE(db, 45.0) << d;  // measured 130 dB
  }
}

TEST_F(Refocus, ADiskApertureConvergesWithItsSamples) {
  // A 20 cm disk on the camera plane focused at 1.5 m, off the plane at 2 m: a blur of 6.7 cm
  // on the plane, two thirds of a square. Each sample count against 4096 samples of the same
  // backend; times printed, never asserted.
  auto disk = [](int n) {
    return "disk(center: (0, 0, 0), right: (0.1, 0, 0), up: (0, 0.1, 0), samples: " +
           std::to_string(n) + ")";
  };
  const double d = 1.5;
  for (Backend b : backends()) {
    SCOPED_TRACE(backend_name(b));
    const Rendered ref = focus(disk(4096), d, b);
    const double focused = sharpness(focus(disk(4096), kPlaneDepth, b).image);
    std::printf(
        "disk aperture on %s, focused at %.2f m (sharpness %.4f; %.4f at the plane):\n"
        "  samples    PSNR    render s   draw ms\n"
        "     4096     ref  %10.3f %9.1f\n",
        backend_name(b), d, sharpness(ref.image), focused, ref.seconds, ref.draw_ms);
    EXPECT_LT(sharpness(ref.image), 0.7 * focused);  // measured 0.0129 against 0.0246
    std::vector<double> db;
    for (int n : {4, 16, 64, 256, 1024}) {
      const Rendered r = focus(disk(n), d, b);
      db.push_back(psnr_rgba(r.image, ref.image));
      std::printf("  %7d  %6.2f  %10.3f %9.1f\n", n, db.back(), r.seconds, r.draw_ms);
    }
    // Measured 28.4, 38.8, 53.1, 66.9, 78.1 dB on both backends: 10 dB or more per 4x.
    for (size_t i = 1; i < db.size(); ++i) EXPECT_GE(db[i], db[i - 1] + 5.0) << i;
    EXPECT_GE(db.back(), 70.0);
  }
}

}  // namespace
}  // namespace lf::test
