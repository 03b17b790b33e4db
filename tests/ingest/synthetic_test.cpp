// Synthetic scenes: radiance of hand-computed rays, soft edges, degenerate rays, textures, and
// captures whose pixels are exactly the radiance of their rays.
#include "lf/synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

void expect_rgba_near(const Rgba& got, const Rgba& want, float tol = 1e-6f) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], tol) << "channel " << c;
}

SynthPlane solid_plane(double z, double half, const Rgba& colour, float opacity = 1.0f) {
  SynthPlane p;
  p.rect = Rect::from_center(Vec3(0, 0, z), Vec3(half, 0, 0), Vec3(0, half, 0));
  p.texture.color0 = colour;
  p.opacity = opacity;
  return p;
}

TEST(SynthRadiance, SolidPlanesCompositeFrontToBack) {
  SynthScene scene;
  scene.planes.push_back(solid_plane(-2.0, 1.0, Rgba(0.0f, 0.6f, 0.0f, 1.0f)));
  scene.planes.push_back(solid_plane(-1.0, 1.0, Rgba(0.8f, 0.4f, 0.2f, 1.0f), 0.5f));
  const Ray ray{Vec3(0.1, 0.2, 0), Vec3(0, 0, -1)};
  // The half-opaque orange plane over the green one: 0.5 * orange + 0.5 * green.
  expect_rgba_near(scene.radiance(ray), Rgba(0.4f, 0.2f + 0.3f, 0.1f, 1.0f));
  EXPECT_DOUBLE_EQ(scene.depth(ray), 1.0);
  // Only the front plane (the back one is smaller than the offset).
  scene.planes[0] = solid_plane(-2.0, 0.05, Rgba(0.0f, 0.6f, 0.0f, 1.0f));
  expect_rgba_near(scene.radiance(ray), Rgba(0.4f, 0.2f, 0.1f, 0.5f));
  // With a background: what the plane lets through.
  scene.background = Rgba(0.0f, 0.0f, 1.0f, 1.0f);
  expect_rgba_near(scene.radiance(ray), Rgba(0.4f, 0.2f, 0.6f, 1.0f));
  // Looking away: only the background; from behind both planes, looking back: both, reversed.
  expect_rgba_near(scene.radiance(Ray{Vec3(0.1, 0.2, 0), Vec3(0, 0, 1)}), Rgba(0, 0, 1, 1));
  expect_rgba_near(scene.radiance(Ray{Vec3(0.1, 0.2, -3), Vec3(0, 0, 1)}),
                   Rgba(0.4f, 0.2f, 0.6f, 1.0f));
  EXPECT_TRUE(std::isinf(SynthScene().depth(ray)));
}

TEST(SynthRadiance, RaysThatMissEverythingAreClearOrBackground) {
  SynthScene scene = synth_spheres();
  EXPECT_EQ(scene.radiance(Ray{Vec3(0), Vec3(0, 0, 1)}), Rgba(0.0f));
  EXPECT_EQ(scene.radiance(Ray{Vec3(5, 5, 0), Vec3(0, 0, -1)}), Rgba(0.0f));
  scene.background = Rgba(0.5f, 0.5f, 0.5f, 0.5f);  // straight: premultiplied on the way out
  expect_rgba_near(scene.radiance(Ray{Vec3(5, 5, 0), Vec3(0, 0, -1)}),
                   Rgba(0.25f, 0.25f, 0.25f, 0.5f));
}

TEST(SynthRadiance, SphereSilhouetteIsSoft) {
  SynthScene scene;
  SynthSphere s;
  s.center = Vec3(0, 0, -2);
  s.radius = 0.5;
  s.soft_edge = 0.2;  // alpha falls from 1 at 0.4 m from the centre to 0 at 0.5 m
  s.texture.color0 = Rgba(1.0f, 0.5f, 0.25f, 1.0f);
  scene.spheres.push_back(s);
  auto alpha_at = [&](double d) { return scene.radiance(Ray{Vec3(d, 0, 0), Vec3(0, 0, -1)}).a; };
  EXPECT_FLOAT_EQ(alpha_at(0.0), 1.0f);
  EXPECT_FLOAT_EQ(alpha_at(0.3), 1.0f);
  EXPECT_NEAR(alpha_at(0.45), 0.5f, 1e-6);
  EXPECT_NEAR(alpha_at(0.475), 0.25f, 1e-6);
  EXPECT_EQ(alpha_at(0.55), 0.0f);
  const Rgba mid = scene.radiance(Ray{Vec3(0.45, 0, 0), Vec3(0, 0, -1)});
  expect_rgba_near(mid, Rgba(0.5f, 0.25f, 0.125f, 0.5f));  // premultiplied
  // Grazing the silhouette exactly: no NaN.
  const Rgba graze = scene.radiance(Ray{Vec3(0.5, 0, 0), Vec3(0, 0, -1)});
  EXPECT_EQ(graze, Rgba(0.0f));
  // The eye inside the sphere sees its far side; behind the eye nothing.
  EXPECT_FLOAT_EQ(scene.radiance(Ray{Vec3(0, 0, -2), Vec3(0, 0, -1)}).a, 1.0f);
  EXPECT_EQ(scene.radiance(Ray{Vec3(0, 0, -3), Vec3(0, 0, -1)}), Rgba(0.0f));
  // Depth: the front of the sphere, in metres whatever the direction's length.
  EXPECT_DOUBLE_EQ(scene.depth(Ray{Vec3(0), Vec3(0, 0, -4)}), 1.5);
}

TEST(SynthRadiance, PlaneSoftEdgeRampsInsideTheBorder) {
  SynthScene scene;
  SynthPlane p = solid_plane(-1.0, 1.0, Rgba(1.0f));
  p.soft_edge = 0.2;
  scene.planes.push_back(p);
  auto alpha_at = [&](double x) { return scene.radiance(Ray{Vec3(x, 0, 0), Vec3(0, 0, -1)}).a; };
  EXPECT_FLOAT_EQ(alpha_at(0.0), 1.0f);
  EXPECT_FLOAT_EQ(alpha_at(0.8), 1.0f);
  EXPECT_NEAR(alpha_at(0.95), 0.25f, 1e-6);  // 0.05 m inside the border
  EXPECT_GT(alpha_at(0.99), 0.0f);
  EXPECT_LT(alpha_at(0.99), 0.1f);
  EXPECT_EQ(alpha_at(1.01), 0.0f);
}

TEST(SynthRadiance, DegenerateRaysGiveClearNeverNaN) {
  SynthScene scene = synth_backdrop();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(scene.radiance(Ray{Vec3(0), Vec3(0)}), Rgba(0.0f));  // zero direction: clear
  EXPECT_EQ(scene.radiance(Ray{Vec3(nan, 0, 0), Vec3(0, 0, -1)}), Rgba(0.0f));
  EXPECT_EQ(scene.radiance(Ray{Vec3(0), Vec3(0, INFINITY, -1)}), Rgba(0.0f));
  // Parallel to the planes, in the plane of the card, and grazing the wall.
  for (const Ray& r : {Ray{Vec3(0, 0, -1), Vec3(1, 0, 0)}, Ray{Vec3(0, 0, -2), Vec3(0, 1, 0)},
                       Ray{Vec3(0, 0, 0), Vec3(1, 0, -1e-13)}}) {
    const Rgba c = scene.radiance(r);
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isfinite(c[k]));
    EXPECT_LE(c.a, 1.0f);
  }
  EXPECT_TRUE(std::isinf(scene.depth(Ray{Vec3(0), Vec3(0)})));
}

TEST(SynthTexture, PatternsAlternateAndStayInRange) {
  SynthTexture t;
  t.color0 = Rgba(1, 0, 0, 1);
  t.color1 = Rgba(0, 0, 1, 1);
  t.period = 0.1;
  t.kind = SynthTexture::Kind::Checker;
  EXPECT_EQ(t.at(0.05, 0.05), t.color0);
  EXPECT_EQ(t.at(0.15, 0.05), t.color1);
  EXPECT_EQ(t.at(0.15, 0.15), t.color0);
  EXPECT_EQ(t.at(-0.05, 0.05), t.color1);
  t.kind = SynthTexture::Kind::Rings;
  EXPECT_EQ(t.at(0.05, 0.0), t.color0);
  EXPECT_EQ(t.at(0.0, 0.15), t.color1);
  EXPECT_EQ(t.at(0.17, 0.17), t.color0);  // radius 0.24
  t.kind = SynthTexture::Kind::Smooth;
  double lo = 1, hi = 0, max_step = 0;
  Rgba prev = t.at(0, 0.3);
  for (int i = 1; i <= 4000; ++i) {
    const Rgba c = t.at(i * 0.0005, 0.3);
    lo = std::min<double>(lo, c.r);
    hi = std::max<double>(hi, c.r);
    max_step = std::max<double>(max_step, std::abs(c.r - prev.r));
    EXPECT_NEAR(c.r + c.b, 1.0, 1e-6);  // a mix of the two colours
    prev = c;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_GT(hi - lo, 0.5);    // real contrast
  EXPECT_LT(max_step, 0.05);  // and smooth: steps of 0.5 mm change little
  t.kind = SynthTexture::Kind::Solid;
  EXPECT_EQ(t.at(123.0, -4.0), t.color0);
}

TEST(SynthCapture, GeometryFollowsTheHeader) {
  CaptureOptions o;
  o.rows = 3;
  o.cols = 4;
  o.spacing = 0.05;
  o.st_depth = 2.0;
  o.st_half_width = 0.8;
  o.st_half_height = 0.6;
  o.width = 8;
  o.height = 6;
  const Capture cap = render_capture(synth_backdrop(), o);
  const LightFieldInfo& info = cap.info;
  ASSERT_NO_THROW(info.validate("capture"));
  ASSERT_EQ(cap.views.size(), 12u);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      const int i = info.view_index(row, col);
      const Vec3 c = info.camera_position(i);
      EXPECT_NEAR(c.x, (col - 1.5) * 0.05, 1e-15);
      EXPECT_NEAR(c.y, (1.0 - row) * 0.05, 1e-15);
      EXPECT_EQ(c.z, 0.0);
      EXPECT_DOUBLE_EQ(info.views[i].a, (col + 0.5) / 4);
      EXPECT_DOUBLE_EQ(info.views[i].b, 1.0 - (row + 0.5) / 3);
    }
  }
  EXPECT_NEAR(info.uv.origin.x, -0.1, 1e-15);
  EXPECT_NEAR(info.uv.origin.y, -0.075, 1e-15);
  EXPECT_EQ(info.st.at(0.5, 0.5), Vec3(0, 0, -2));
  EXPECT_EQ(info.st.right, Vec3(1.6, 0, 0));
  EXPECT_EQ(info.st.up, Vec3(0, 1.2, 0));
  EXPECT_EQ(info.alpha, AlphaMode::Opaque);  // the backdrop covers every ray
  o.color_space = ColorSpace::Linear;
  EXPECT_EQ(render_capture(synth_spheres(), o).info.alpha, AlphaMode::Premultiplied);
  o.color_space = ColorSpace::Srgb;
  EXPECT_EQ(render_capture(synth_spheres(), o).info.alpha, AlphaMode::Straight);
  o.rows = 0;
  EXPECT_THROW(render_capture(synth_spheres(), o), Error);
  o.rows = 3;
  o.st_depth = 0.0;
  EXPECT_THROW(render_capture(synth_spheres(), o), Error);
}

TEST(SynthCapture, PixelsAreTheRadianceOfTheirRaysAndSampleBackExactly) {
  CaptureOptions o;
  o.rows = o.cols = 3;
  o.width = o.height = 12;
  o.color_space = ColorSpace::Linear;
  const SynthScene scene = synth_spheres();
  const Capture cap = render_capture(scene, o);
  auto lf = LightField::from_views(cap.info, cap.views);
  for (int v = 0; v < 9; ++v) {
    for (int y = 0; y < 12; ++y) {
      for (int x = 0; x < 12; ++x) {
        const Ray ray = pixel_ray(cap.info, v, x, y);
        ASSERT_EQ(cap.views[v].at(x, y), scene.radiance(ray)) << v << " " << x << " " << y;
        ASSERT_EQ(lf->sample(ray), cap.views[v].at(x, y)) << v << " " << x << " " << y;
      }
    }
  }
}

TEST(SynthScenes, LookRightAndStayFinite) {
  CaptureOptions o;
  o.rows = o.cols = 3;
  o.width = o.height = 32;
  const Capture spheres = render_capture(synth_spheres(), o);
  const Capture backdrop = render_capture(synth_backdrop(), o);
  const Capture checker = render_capture(synth_checker_plane(1.5, 0.4, 0.1), o);
  int clear = 0, partial = 0, solid = 0;
  for (const Image& v : spheres.views) {
    ASSERT_TRUE(all_finite(v));
    for (const Rgba& p : v.pixels) {
      if (p.a == 0.0f)
        ++clear;
      else if (p.a < 1.0f)
        ++partial;
      else
        ++solid;
      ASSERT_LE(std::max({p.r, p.g, p.b}), p.a + 1e-6f);  // premultiplied
    }
  }
  // Two spheres with soft silhouettes over nothing: all three kinds of pixels.
  EXPECT_GT(clear, 100);
  EXPECT_GT(partial, 20);
  EXPECT_GT(solid, 100);
  // The front sphere (z = -0.8) hides part of the back one (z = -1.3) in the centre view.
  const SynthScene s = synth_spheres();
  ASSERT_EQ(s.spheres.size(), 2u);
  EXPECT_NE(s.spheres[0].center.z, s.spheres[1].center.z);
  for (const Image& v : backdrop.views) {
    ASSERT_TRUE(all_finite(v));
    for (const Rgba& p : v.pixels) ASSERT_EQ(p.a, 1.0f);
  }
  // The checker plane covers the centre of the view and not its corners.
  const Image& c = checker.views[4];
  EXPECT_EQ(c.at(16, 16).a, 1.0f);
  EXPECT_EQ(c.at(0, 0).a, 0.0f);
  EXPECT_NE(c.at(14, 16), c.at(16, 16));  // squares of 0.1 m: about 2 pixels here
}

}  // namespace
}  // namespace lf::test

namespace lf::test {
namespace {

TEST(SynthRadiance, SphereShadingIsDiffuseUnderAFixedLight) {
  SynthScene scene;
  SynthSphere s;
  s.center = Vec3(0, 0, -2);
  s.radius = 0.5;
  s.texture.color0 = Rgba(0.8f, 0.8f, 0.8f, 1.0f);
  s.shading = 0.5f;
  scene.spheres.push_back(s);
  const Vec3 light = glm::normalize(Vec3(-0.4, 0.5, 1.0));
  // The point of the sphere facing the light is fully lit, whichever camera sees it.
  const Vec3 lit = s.center + s.radius * light;
  for (const Vec3& eye : {Vec3(0, 0, 0), Vec3(-0.1, 0.2, 0)}) {
    EXPECT_NEAR(scene.radiance(Ray{eye, lit - eye}).r, 0.8f, 1e-5);
  }
  // Facing straight at the camera: n . light = light.z.
  EXPECT_NEAR(scene.radiance(Ray{Vec3(0), Vec3(0, 0, -1)}).r, 0.8 * (0.5 + 0.5 * light.z), 1e-5);
}

}  // namespace
}  // namespace lf::test
