// Ray/plane intersection: oblique and sheared rectangles, parallel and degenerate cases, and
// the scales lfedit must survive (rigs 100 km from the origin, focal planes from a micrometre
// to a thousand kilometres away).
#include "lf/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace lf::test {
namespace {

TEST(IntersectPlane, ObliqueRayHitsTheExpectedPoint) {
  const Rect r{Vec3(-1, -1, -2), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  // From (0.3, -0.2, 1) along (0.1, 0.2, -1): z = -2 at t = 3, the point (0.6, 0.4, -2).
  auto h = intersect_plane(Ray{Vec3(0.3, -0.2, 1), Vec3(0.1, 0.2, -1)}, r);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 3.0, 1e-15);
  EXPECT_NEAR(h->a, 0.8, 1e-15);
  EXPECT_NEAR(h->b, 0.7, 1e-15);
}

TEST(IntersectPlane, RightAndUpNeedNotBeOrthogonal) {
  // A sheared rectangle: up leans towards right.
  const Rect r{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 2, 0)};
  // origin + 0.25 right + 0.5 up = (1, 1, 0).
  auto h = intersect_plane(Ray{Vec3(1, 1, 5), Vec3(0, 0, -1)}, r);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->a, 0.25, 1e-15);
  EXPECT_NEAR(h->b, 0.5, 1e-15);
  EXPECT_NEAR(h->t, 5.0, 1e-15);
}

TEST(IntersectPlane, RoundTripsRandomTiltedShearedRectangles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Rect r{Vec3(u(rng), u(rng), u(rng)) * 3.0, Vec3(u(rng), u(rng), u(rng)),
                 Vec3(u(rng), u(rng), u(rng))};
    if (glm::length(r.normal()) < 0.05) continue;  // keep the conditioning reasonable
    const double a = 1.5 * u(rng), b = 1.5 * u(rng);
    const Vec3 eye(u(rng) * 5, u(rng) * 5, u(rng) * 5);
    const Vec3 target = r.at(a, b);
    if (std::abs(glm::dot(glm::normalize(r.normal()), glm::normalize(target - eye))) < 0.05)
      continue;
    auto h = intersect_plane(Ray{eye, target - eye}, r);
    ASSERT_TRUE(h) << i;
    EXPECT_NEAR(h->a, a, 1e-9) << i;
    EXPECT_NEAR(h->b, b, 1e-9) << i;
    EXPECT_NEAR(h->t, 1.0, 1e-9) << i;
  }
}

TEST(IntersectPlane, ParallelRaysAndDegenerateRectanglesGiveNothing) {
  const Rect r{Vec3(-1, -1, -1), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  EXPECT_FALSE(intersect_plane(Ray{Vec3(0, 0, 0), Vec3(1, 0.5, 0)}, r));    // parallel
  EXPECT_FALSE(intersect_plane(Ray{Vec3(0, 0, -1), Vec3(1, 0, 0)}, r));     // in the plane
  EXPECT_FALSE(intersect_plane(Ray{Vec3(0, 0, 0), Vec3(1, 0, 1e-14)}, r));  // within tolerance
  EXPECT_TRUE(intersect_plane(Ray{Vec3(0, 0, 0), Vec3(1, 0, 1e-6)}, r));    // grazing but fine
  EXPECT_FALSE(intersect_plane(Ray{Vec3(0, 0, 0), Vec3(0, 0, 0)}, r));      // zero direction
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(intersect_plane(Ray{Vec3(0, 0, 0), Vec3(0, nan, -1)}, r));
  EXPECT_FALSE(intersect_plane(Ray{Vec3(INFINITY, 0, 0), Vec3(0, 0, -1)}, r));
  EXPECT_FALSE(
      intersect_plane(Ray{Vec3(0), Vec3(0, 0, -1)}, Rect{Vec3(0), Vec3(1, 0, 0), Vec3(2, 0, 0)}));
  EXPECT_FALSE(
      intersect_plane(Ray{Vec3(0), Vec3(0, 0, -1)}, Rect{Vec3(0), Vec3(0), Vec3(0, 1, 0)}));
}

TEST(IntersectPlane, TheRayIsAWholeLine) {
  // The plane lies behind the origin: still intersected, at negative t (an eye between the
  // planes reads the light field).
  const Rect r{Vec3(-1, -1, 1), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  auto h = intersect_plane(Ray{Vec3(0, 0, 0), Vec3(0, 0, -2)}, r);
  ASSERT_TRUE(h);
  EXPECT_DOUBLE_EQ(h->t, -0.5);
  EXPECT_DOUBLE_EQ(h->a, 0.5);
}

TEST(IntersectPlane, OriginOnThePlane) {
  const Rect r{Vec3(-1, -1, -1), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  auto h = intersect_plane(Ray{Vec3(0.5, -0.5, -1), Vec3(0.3, 0.1, -1)}, r);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->t, 0.0);
  EXPECT_DOUBLE_EQ(h->a, 0.75);
  EXPECT_DOUBLE_EQ(h->b, 0.25);
}

TEST(IntersectPlane, CoordinatesOf100KilometresKeepMicrometres) {
  // A rig 100 km from the world origin: 10 cm UV cell, focal plane 4 m away.
  const Vec3 base(1e5, -2e5, 1e5);
  const Rect uv{base + Vec3(-0.05, -0.05, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0)};
  const Rect st{base + Vec3(-1, -1, -4), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  const Vec3 eye = uv.at(0.3, 0.7);
  const Vec3 target = st.at(0.123456, 0.654321);
  const Ray ray{eye, target - eye};
  auto h_uv = intersect_plane(ray, uv);
  auto h_st = intersect_plane(ray, st);
  ASSERT_TRUE(h_uv && h_st);
  // 1e-9 of 10 cm and of 2 m: a few nanometres.
  EXPECT_NEAR(h_uv->a, 0.3, 1e-9);
  EXPECT_NEAR(h_uv->b, 0.7, 1e-9);
  EXPECT_NEAR(h_st->a, 0.123456, 1e-9);
  EXPECT_NEAR(h_st->b, 0.654321, 1e-9);
}

TEST(IntersectPlane, FocalPlanesFromAMicrometreToAThousandKilometres) {
  for (double d : {1e-6, 1.0, 1e6}) {
    // The plane z = -d, half extent d (a 90 degree field of view).
    const Rect r = Rect::from_center(Vec3(0, 0, -d), Vec3(d, 0, 0), Vec3(0, d, 0));
    auto h = intersect_plane(Ray{Vec3(0), Vec3(0.3, -0.2, -1)}, r);
    ASSERT_TRUE(h) << d;
    EXPECT_NEAR(h->a, 0.65, 1e-12) << d;
    EXPECT_NEAR(h->b, 0.40, 1e-12) << d;
    EXPECT_NEAR(h->t / d, 1.0, 1e-12) << d;
    // A small direction vector (scaled down) gives the same point: only ratios matter.
    auto h2 = intersect_plane(Ray{Vec3(0), Vec3(0.3, -0.2, -1) * 1e-9}, r);
    ASSERT_TRUE(h2) << d;
    EXPECT_NEAR(h2->a, 0.65, 1e-12) << d;
  }
}

TEST(Geometry, TransformsRoundTripAndInsideUnitHasATolerance) {
  Mat4 m(1.0);
  m[3] = glm::dvec4(1.0, -2.0, 3.0, 1.0);  // translation
  m[0][1] = 0.5;                           // shear
  const Mat4 inv = glm::inverse(m);
  const Ray r{Vec3(0.1, 0.2, 0.3), Vec3(-0.4, 0.5, -1)};
  const Ray back = transform_ray(inv, transform_ray(m, r));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(back.origin[k], r.origin[k], 1e-14);
    EXPECT_NEAR(back.dir[k], r.dir[k], 1e-14);
  }
  // A translation moves points, not directions.
  EXPECT_EQ(transform_dir(m, Vec3(0, 0, 1)), Vec3(0, 0, 1));
  const Rect rect = Rect::from_center(Vec3(0, 0, -1), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0));
  EXPECT_EQ(rect.at(0.5, 0.5), Vec3(0, 0, -1));
  EXPECT_TRUE(inside_unit(1.0 + 1e-10, -1e-10));
  EXPECT_FALSE(inside_unit(1.0 + 1e-6, 0.5));
}

}  // namespace
}  // namespace lf::test

namespace lf::test {
namespace {

TEST(PlaneIntersector, AgreesExactlyWithIntersectPlane) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Rect r{Vec3(0.1, -0.2, -1.3), Vec3(0.9, 0.1, 0.05), Vec3(-0.2, 1.1, 0.3)};
  const PlaneIntersector hit(r);
  for (int i = 0; i < 200; ++i) {
    const Ray ray{Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng))};
    const auto a = intersect_plane(ray, r);
    const auto b = hit(ray);
    ASSERT_EQ(bool(a), bool(b));
    if (!a) continue;
    EXPECT_EQ(a->a, b->a);
    EXPECT_EQ(a->b, b->b);
    EXPECT_EQ(a->t, b->t);
  }
  EXPECT_FALSE(PlaneIntersector()(Ray{Vec3(0), Vec3(0, 0, -1)}));
}

}  // namespace
}  // namespace lf::test
