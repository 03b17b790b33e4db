// 4D ray tables (include/lf/raytable.hpp): the exact sphere trace against Snell's law and the
// mirror law, the table against the trace, the .lut file's round trip and every refusal of a
// bad file, and `lfedit lut sphere`'s refusals of bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "lf/raytable.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

double angle_between(const Vec3& a, const Vec3& b) {
  // atan2 of the cross and dot products: accurate for tiny angles too.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// The distance between the point p and the line of r.
double distance_to_line(const Vec3& p, const Ray& r) {
  const Vec3 u = glm::normalize(r.dir);
  const Vec3 d = p - r.origin;
  return glm::length(d - glm::dot(d, u) * u);
}

// The first intersection of the whole line with the sphere, solved independently of the library
// (the quadratic's smaller root).
std::optional<Vec3> first_hit(const Sphere& s, const Ray& r) {
  const Vec3 u = glm::normalize(r.dir);
  const Vec3 m = r.origin - s.center;
  const double b = glm::dot(m, u), c = glm::dot(m, m) - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc <= 0.0) return std::nullopt;
  return r.origin + (-b - std::sqrt(disc)) * u;
}

// Random rays that meet the sphere with impact parameter (distance from the centre to the line)
// below `max_impact` times the radius, from origins 2 to 4 radii away on the +z side.
std::vector<Ray> random_rays(const Sphere& s, int n, double max_impact, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Ray> rays;
  while (int(rays.size()) < n) {
    const Vec3 origin = s.center + s.radius * Vec3(u(rng), u(rng), 3.0 + u(rng));
    const Vec3 target = s.center + s.radius * Vec3(u(rng), u(rng), u(rng));
    const Ray r{origin, target - origin};
    if (distance_to_line(s.center, r) < max_impact * s.radius) rays.push_back(r);
  }
  return rays;
}

// Snell's law at both surfaces and the sphere's symmetry, for one ray: returns the largest
// violation found (0 for an exact trace).
struct SnellCheck {
  double entry_ratio = 0, exit_ratio = 0, coplanar = 0, on_surface = 0, rotation = 0;
};

SnellCheck check_snell(const Sphere& s, double ior, const Ray& in, const Ray& out) {
  SnellCheck c;
  const Vec3 u = glm::normalize(in.dir);
  const Vec3 p = *first_hit(s, in);
  const Vec3 q = out.origin;
  const Vec3 n1 = (p - s.center) / s.radius, n2 = (q - s.center) / s.radius;
  const Vec3 t = glm::normalize(q - p);  // the ray inside
  c.on_surface = std::abs(glm::length(q - s.center) - s.radius) / s.radius;
  const double sin_i = glm::length(glm::cross(u, n1)), sin_r = glm::length(glm::cross(t, n1));
  const double sin_r2 = glm::length(glm::cross(t, n2)),
               sin_o = glm::length(glm::cross(out.dir, n2));
  // sin i = ior sin r at the entry, ior sin r' = sin o at the exit.
  c.entry_ratio = std::abs(sin_i - ior * sin_r);
  c.exit_ratio = std::abs(ior * sin_r2 - sin_o);
  // The plane of incidence holds u, the normals, the inside ray and the outgoing ray.
  const Vec3 plane = glm::cross(u, n1);
  if (glm::length(plane) > 1e-6) {
    const Vec3 pn = glm::normalize(plane);
    c.coplanar = std::max(
        {std::abs(glm::dot(pn, t)), std::abs(glm::dot(pn, n2)), std::abs(glm::dot(pn, out.dir))});
  }
  // The outgoing direction is u turned by 2 (i - r) toward the centre in that plane.
  const double i = std::asin(std::min(1.0, sin_i)), r = std::asin(std::min(1.0, sin_i / ior));
  const double dev = 2.0 * (i - r);
  Vec3 w = -n1 - glm::dot(-n1, u) * u;  // from the entry point toward the axis, across u
  if (glm::length(w) > 1e-9) {
    w = glm::normalize(w);
    const Vec3 expect = std::cos(dev) * u + std::sin(dev) * w;
    c.rotation = glm::length(out.dir - expect);
  }
  return c;
}

TEST(LutTrace, SnellsLawHoldsAtBothSurfacesOnRandomRays) {
  const Sphere s{Vec3(0.3, -0.2, -1.0), 0.5};
  for (double ior : {1.5, 1.33, 2.4}) {
    SnellCheck worst;
    for (const Ray& r : random_rays(s, 2000, 0.999, 7)) {
      const std::optional<Ray> out = trace_sphere(s, ior, false, r);
      ASSERT_TRUE(out) << "a ray through the sphere must come out";
      EXPECT_NEAR(glm::length(out->dir), 1.0, 1e-12);
      const SnellCheck c = check_snell(s, ior, r, *out);
      worst.entry_ratio = std::max(worst.entry_ratio, c.entry_ratio);
      worst.exit_ratio = std::max(worst.exit_ratio, c.exit_ratio);
      worst.coplanar = std::max(worst.coplanar, c.coplanar);
      worst.on_surface = std::max(worst.on_surface, c.on_surface);
      worst.rotation = std::max(worst.rotation, c.rotation);
    }
    EXPECT_LT(worst.entry_ratio, 1e-9) << "ior " << ior;
    EXPECT_LT(worst.exit_ratio, 1e-9) << "ior " << ior;
    EXPECT_LT(worst.coplanar, 1e-9) << "ior " << ior;
    EXPECT_LT(worst.on_surface, 1e-12) << "ior " << ior;
    EXPECT_LT(worst.rotation, 1e-7) << "ior " << ior;
  }
}

TEST(LutTrace, TheCentralRayPassesUndeviatedAndLeavesAtTheFarSide) {
  const Sphere s{Vec3(1.0, 2.0, -5.0), 0.7};
  const Ray r{Vec3(1.0, 2.0, 3.0), Vec3(0.0, 0.0, -2.0)};
  const std::optional<Ray> out = trace_sphere(s, 1.5, false, r);
  ASSERT_TRUE(out);
  EXPECT_LT(glm::length(out->dir - Vec3(0, 0, -1)), 1e-15);
  EXPECT_LT(glm::length(out->origin - Vec3(1.0, 2.0, -5.7)), 1e-12);
}

TEST(LutTrace, IndexOneReturnsTheSameLine) {
  const Sphere s{Vec3(0.0, 0.0, -2.0), 0.4};
  double worst_angle = 0.0, worst_dist = 0.0;
  for (const Ray& r : random_rays(s, 1000, 0.999, 11)) {
    const std::optional<Ray> out = trace_sphere(s, 1.0, false, r);
    ASSERT_TRUE(out);
    worst_angle = std::max(worst_angle, angle_between(out->dir, r.dir));
    worst_dist = std::max(worst_dist, distance_to_line(out->origin, r));
  }
  EXPECT_LT(worst_angle, 1e-12);
  EXPECT_LT(worst_dist, 1e-12);
}

TEST(LutTrace, ReflectionObeysTheMirrorLawAtTheFirstSurface) {
  const Sphere s{Vec3(-0.2, 0.1, -1.5), 0.3};
  for (const Ray& r : random_rays(s, 1000, 0.999, 13)) {
    const std::optional<Ray> out = trace_sphere(s, 1.5, true, r);
    ASSERT_TRUE(out);
    const Vec3 p = *first_hit(s, r);
    EXPECT_LT(glm::length(out->origin - p), 1e-12);
    const Vec3 n = (p - s.center) / s.radius, u = glm::normalize(r.dir);
    EXPECT_NEAR(glm::dot(out->dir, n), -glm::dot(u, n), 1e-12) << "angle in = angle out";
    EXPECT_GT(glm::dot(out->dir, n), 0.0) << "the reflected ray leaves the surface";
    EXPECT_NEAR(glm::dot(glm::cross(u, n), out->dir), 0.0, 1e-12) << "in the plane of incidence";
    EXPECT_NEAR(glm::length(out->dir), 1.0, 1e-12);
  }
}

TEST(LutTrace, TotalInternalReflectionBelowTheOutsideIndex) {
  // Index 0.7 (a bubble): rays arriving at more than asin(0.7) from the normal are reflected at
  // the entry; the others go through, obeying Snell's law.
  const Sphere s{Vec3(0.0, 0.0, -1.0), 0.5};
  const double ior = 0.7;
  int reflected = 0, through = 0;
  for (const Ray& r : random_rays(s, 2000, 0.999, 17)) {
    const std::optional<Ray> out = trace_sphere(s, ior, false, r);
    ASSERT_TRUE(out);
    const Vec3 p = *first_hit(s, r);
    const Vec3 n = (p - s.center) / s.radius, u = glm::normalize(r.dir);
    const double sin_i = glm::length(glm::cross(u, n));
    if (std::abs(sin_i - ior) < 1e-9) continue;  // at the critical angle: either is right
    if (sin_i > ior) {
      ++reflected;
      const std::optional<Ray> mirror = trace_sphere(s, ior, true, r);
      EXPECT_LT(glm::length(out->origin - mirror->origin), 1e-12);
      EXPECT_LT(glm::length(out->dir - mirror->dir), 1e-12);
    } else {
      ++through;
      const SnellCheck c = check_snell(s, ior, r, *out);
      EXPECT_LT(c.entry_ratio, 1e-9);
      EXPECT_LT(c.exit_ratio, 1e-9);
      EXPECT_LT(c.rotation, 1e-7);
      // Bent away from the centre: the deviation 2 (i - r) is negative.
      EXPECT_LT(c.on_surface, 1e-12);
    }
  }
  EXPECT_GT(reflected, 200);
  EXPECT_GT(through, 200);
}

TEST(LutTrace, MissesGrazesAndDegenerateRaysGiveNothing) {
  const Sphere s{Vec3(0.0, 0.0, -3.0), 1.0};
  const Vec3 down(0.0, 0.0, -1.0);
  for (bool reflect : {false, true}) {
    EXPECT_FALSE(trace_sphere(s, 1.5, reflect, Ray{Vec3(1.0001, 0, 0), down}));
    EXPECT_FALSE(trace_sphere(s, 1.5, reflect, Ray{Vec3(1.0, 0, 0), down})) << "tangent";
    EXPECT_FALSE(trace_sphere(s, 1.5, reflect, Ray{Vec3(0.6, 0.8, 0), down})) << "tangent";
    EXPECT_FALSE(trace_sphere(s, 1.5, reflect, Ray{Vec3(0, 0, 0), Vec3(0.0)})) << "no direction";
    EXPECT_FALSE(trace_sphere(s, 1.5, reflect, Ray{Vec3(NAN, 0, 0), down}));
    EXPECT_FALSE(trace_sphere(s, 1.5, reflect, Ray{Vec3(0, 0, 0), Vec3(1, 0, 0)}));
    EXPECT_TRUE(trace_sphere(s, 1.5, reflect, Ray{Vec3(0.999, 0, 0), down}));
  }
  EXPECT_FALSE(trace_sphere(Sphere{Vec3(0, 0, -3), 0.0}, 1.5, false, Ray{Vec3(0.0), down}));
  EXPECT_FALSE(trace_sphere(s, 0.0, false, Ray{Vec3(0.0), down}));
  EXPECT_FALSE(trace_sphere(s, NAN, false, Ray{Vec3(0.0), down}));
}

TEST(LutTrace, TheWholeLineCountsWhateverTheOrigin) {
  // An origin past the sphere, or inside it, traces the same line as one before it.
  const Sphere s{Vec3(0.1, 0.0, -2.0), 0.5};
  const Ray before{Vec3(0.3, 0.1, 0.0), Vec3(-0.05, 0.02, -1.0)};
  const std::optional<Ray> a = trace_sphere(s, 1.5, false, before);
  ASSERT_TRUE(a);
  for (double t : {2.0, 5.0, -3.0}) {
    const std::optional<Ray> b =
        trace_sphere(s, 1.5, false, Ray{before.origin + t * before.dir, 3.0 * before.dir});
    ASSERT_TRUE(b);
    EXPECT_LT(glm::length(a->origin - b->origin), 1e-12);
    EXPECT_LT(glm::length(a->dir - b->dir), 1e-12);
  }
}

TEST(LutTrace, StiffSpheresAndIndicesStayExact) {
  struct Case {
    Sphere s;
    double ior;
  };
  const Case cases[] = {
      {Sphere{Vec3(0.0, 0.0, -1e4), 1e3}, 1.5},   // huge and far
      {Sphere{Vec3(0.0, 0.0, -1.0), 1e-4}, 1.5},  // tiny
      {Sphere{Vec3(0.0, 0.0, -1.0), 0.5}, 1e3},   // extreme index: rays go straight to the centre
      {Sphere{Vec3(0.0, 0.0, -1.0), 0.5}, 1e-3},  // nearly everything reflected
  };
  for (const Case& c : cases) {
    int n = 0;
    // Rays anywhere on the sphere, and near its centre (where an index of 1e-3 lets rays in).
    std::vector<Ray> rays = random_rays(c.s, 500, 0.999, 19);
    std::mt19937 rng(53);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 50; ++k) {
      const Vec3 origin = c.s.center + c.s.radius * Vec3(u(rng), u(rng), 3.0);
      const Vec3 target = c.s.center + 3e-4 * c.s.radius * Vec3(u(rng), u(rng), u(rng));
      rays.push_back(Ray{origin, target - origin});
    }
    for (const Ray& r : rays) {
      const std::optional<Ray> out = trace_sphere(c.s, c.ior, false, r);
      ASSERT_TRUE(out) << "radius " << c.s.radius << " ior " << c.ior;
      ASSERT_TRUE(finite(out->origin) && finite(out->dir));
      EXPECT_NEAR(glm::length(out->dir), 1.0, 1e-12);
      EXPECT_NEAR(glm::length(out->origin - c.s.center) / c.s.radius, 1.0, 1e-9);
      const Vec3 p = *first_hit(c.s, r);
      const Vec3 n1 = (p - c.s.center) / c.s.radius;
      const double sin_i = glm::length(glm::cross(glm::normalize(r.dir), n1));
      if (sin_i < c.ior) {
        ++n;
        const SnellCheck k = check_snell(c.s, c.ior, r, *out);
        // Relative to the scale: the chord of a 1e3 m sphere seen from 1e4 m is fine to 1e-9.
        EXPECT_LT(k.entry_ratio, 1e-7) << "radius " << c.s.radius << " ior " << c.ior;
        EXPECT_LT(k.exit_ratio, 1e-7) << "radius " << c.s.radius << " ior " << c.ior;
      }
    }
    EXPECT_GT(n, 0) << "radius " << c.s.radius << " ior " << c.ior;
  }
}

// ------------------------------------------------------------------------------------------
// Tables

SphereTableOptions options(const Sphere& s, double ior, int positions, int slopes) {
  SphereTableOptions o;
  o.sphere = s;
  o.ior = ior;
  o.position_resolution = positions;
  o.slope_resolution = slopes;
  return o;
}

// Random lines meeting the sphere with impact parameter below `max_impact` radii and slopes in
// the table's frame within `slope_fraction` of max_slope on each axis.
std::vector<Ray> table_rays(const RayTable& t, int n, double max_impact, double slope_fraction,
                            unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Ray> rays;
  while (int(rays.size()) < n) {
    const double sx = slope_fraction * t.max_slope * u(rng),
                 sy = slope_fraction * t.max_slope * u(rng);
    const Vec3 dir = sx * t.axis_x + sy * t.axis_y - t.axis_z;
    const Vec3 through = t.sphere.center + t.sphere.radius * Vec3(u(rng), u(rng), u(rng));
    const Ray r{through + 5.0 * t.sphere.radius * t.axis_z + 0.3 * u(rng) * dir, dir};
    if (distance_to_line(t.sphere.center, r) < max_impact * t.sphere.radius) rays.push_back(r);
  }
  return rays;
}

TEST(LutTable, TheFrameIsRightHandedAndFacesTheViewer) {
  const Sphere s{Vec3(0.15, 0.05, -1.5), 0.3};
  SphereTableOptions o = options(s, 1.5, 4, 4);
  o.toward = Vec3(0.0, 0.0, 0.0);
  size_t last = 0, calls = 0;
  const RayTable t = build_sphere_table(o, [&](size_t done, size_t total) {
    EXPECT_GE(done, last);
    EXPECT_EQ(total, 256u);
    last = done;
    ++calls;
  });
  EXPECT_EQ(last, 256u);
  EXPECT_GT(calls, 0u);
  EXPECT_LT(glm::length(t.axis_z - glm::normalize(-s.center)), 1e-15);
  EXPECT_NEAR(glm::dot(t.axis_x, t.axis_z), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(glm::cross(t.axis_x, t.axis_y), t.axis_z), 1.0, 1e-15);
  EXPECT_GT(t.axis_x.x, 0.9) << "world x made orthogonal to z";
  EXPECT_NEAR(t.max_slope, std::tan(30.0 * kPi / 180.0), 1e-15);
  // The warped impact point's range: the radius and two cells more (at least 4% of it).
  EXPECT_NEAR(t.half_width, 0.3 * (1.0 + 4.0 / 3.0), 1e-15);
  EXPECT_EQ(t.version, 2u);
  EXPECT_EQ(t.kind, RayTableKind::Refraction);
  EXPECT_EQ(t.ior, 1.5);
  EXPECT_EQ(t.sphere.radius, 0.3);
  // z along world x: x falls back to world y.
  o.toward = s.center + Vec3(2.0, 0.0, 0.0);
  o.reflect = true;
  const RayTable side = build_sphere_table(o);
  EXPECT_LT(glm::length(side.axis_x - Vec3(0, 1, 0)), 1e-15);
  EXPECT_NEAR(glm::dot(glm::cross(side.axis_x, side.axis_y), side.axis_z), 1.0, 1e-15);
  EXPECT_EQ(side.kind, RayTableKind::Reflection);
}

TEST(LutTable, TheSilhouetteIsTheSpheresWhateverTheSlope) {
  // Every line that meets the sphere at slopes up to the table's is inside it and hits, up to
  // the rim; every line that passes it misses: the signed distance cuts where the sphere's
  // outline is, not where the grid's cells are.
  const Sphere s{Vec3(0.15, 0.05, -1.5), 0.3};
  const RayTable t = build_sphere_table(options(s, 1.5, 16, 8));
  int wrong_inside = 0, wrong_outside = 0, inside = 0, outside = 0;
  double worst_inside = 0.0;
  for (const Ray& r : table_rays(t, 40000, 1.3, 1.0, 23)) {
    const double impact = distance_to_line(s.center, r) / s.radius;
    Ray q = r;
    const bool hit = sample_ray_table(t, q);
    if (impact < 0.995) {
      ++inside;
      if (!hit) {
        ++wrong_inside;
        worst_inside = std::max(worst_inside, impact);
      }
    } else if (impact > 1.005) {
      ++outside;
      wrong_outside += hit;
    }
  }
  std::printf("  res 16,8: %d lines inside 0.995 radii (%d miss), %d outside 1.005 (%d hit)\n",
              inside, wrong_inside, outside, wrong_outside);
  EXPECT_GT(inside, 10000);
  EXPECT_GT(outside, 5000);
  EXPECT_EQ(wrong_inside, 0) << "the deepest missed at " << worst_inside << " radii";
  EXPECT_EQ(wrong_outside, 0);
  // The extreme lines: at the largest slopes, touching the sphere just inside the rim.
  for (double sx : {-t.max_slope, t.max_slope})
    for (double sy : {-t.max_slope, 0.0, t.max_slope}) {
      const Vec3 dir = sx * t.axis_x + sy * t.axis_y - t.axis_z;  // slopes exactly the largest
      const Vec3 side = glm::normalize(glm::cross(dir, t.axis_y + t.axis_x));
      Ray in{s.center + 0.995 * s.radius * side + 2.0 * dir, dir};
      EXPECT_TRUE(sample_ray_table(t, in)) << sx << " " << sy;
      Ray out{s.center + 1.005 * s.radius * side + 2.0 * dir, dir};
      EXPECT_FALSE(sample_ray_table(t, out)) << sx << " " << sy;
    }
}

TEST(LutTable, LookupAgreesWithTheTraceOnInteriorRays) {
  // Resolution 32 (33.6 MB), interior rays (impact below 0.7 radii) over the whole slope range.
  const Sphere s{Vec3(0.15, 0.05, -1.5), 0.3};
  const RayTable t = build_sphere_table(options(s, 1.5, 32, 32));
  std::vector<double> angles, offsets;
  for (const Ray& r : table_rays(t, 4000, 0.7, 1.0, 31)) {
    const std::optional<Ray> exact = trace_sphere(s, 1.5, false, r);
    ASSERT_TRUE(exact);
    Ray q = r;
    ASSERT_TRUE(sample_ray_table(t, q));
    EXPECT_NEAR(glm::length(q.dir), 1.0, 1e-12);
    angles.push_back(angle_between(q.dir, exact->dir) * 180.0 / kPi);
    offsets.push_back(distance_to_line(q.origin, *exact) / s.radius);
  }
  std::sort(angles.begin(), angles.end());
  std::sort(offsets.begin(), offsets.end());
  const double median = angles[angles.size() / 2], p95 = angles[angles.size() * 95 / 100];
  const double off_median = offsets[offsets.size() / 2];
  std::printf(
      "  res 32, 4000 interior rays: angle median %.4f deg, p95 %.4f deg, max %.4f deg; "
      "line offset median %.2e radii\n",
      median, p95, angles.back(), off_median);
  EXPECT_LT(median, 0.1);
  EXPECT_LT(p95, 0.5);
  EXPECT_LT(off_median, 2e-3);
  // A coarser table is worse: the error shrinks with the resolution (so the figure measures it).
  const RayTable coarse = build_sphere_table(options(s, 1.5, 8, 8));
  std::vector<double> coarse_angles;
  for (const Ray& r : table_rays(t, 1000, 0.7, 1.0, 31)) {
    Ray q = r;
    ASSERT_TRUE(sample_ray_table(coarse, q));
    coarse_angles.push_back(angle_between(q.dir, trace_sphere(s, 1.5, false, r)->dir));
  }
  std::sort(coarse_angles.begin(), coarse_angles.end());
  EXPECT_GT(coarse_angles[coarse_angles.size() / 2] * 180.0 / kPi, 4.0 * median);
}

TEST(LutTable, AnIndexOneTableReturnsTheSameLine) {
  const Sphere s{Vec3(0.0, 0.0, -2.0), 0.5};
  const RayTable t = build_sphere_table(options(s, 1.0, 16, 16));
  double worst_angle = 0.0, worst_offset = 0.0;
  for (const Ray& r : table_rays(t, 3000, 0.8, 1.0, 37)) {
    Ray q = r;
    ASSERT_TRUE(sample_ray_table(t, q));
    worst_angle = std::max(worst_angle, angle_between(q.dir, r.dir));
    worst_offset = std::max(worst_offset, distance_to_line(q.origin, r) / s.radius);
  }
  std::printf("  index-1 table, 16^4: worst angle %.2e rad, worst offset %.2e radii\n", worst_angle,
              worst_offset);
  // Interpolating unit directions and nearest points of straight lines: second-order small.
  EXPECT_LT(worst_angle, 2e-3);
  EXPECT_LT(worst_offset, 2e-3);
}

TEST(LutTable, NearTheSilhouetteTheRaysAreRefractedNotPassed) {
  // Lines entering near the rim, where the outgoing ray turns fastest: every hit is finite and
  // unit, and close to the exact trace (the nodes outside the silhouette hold the grazing ray,
  // so the blend approaches it toward the rim instead of stopping short).
  const Sphere s{Vec3(0.15, 0.05, -1.5), 0.3};
  const RayTable t = build_sphere_table(options(s, 1.5, 96, 4));
  std::vector<double> angles;
  for (const Ray& r : table_rays(t, 40000, 1.0, 1.0, 43)) {
    const double impact = distance_to_line(s.center, r) / s.radius;
    if (impact < 0.95 || impact > 0.995) continue;
    Ray q = r;
    ASSERT_TRUE(sample_ray_table(t, q)) << "impact " << impact;
    ASSERT_TRUE(finite(q.origin) && finite(q.dir));
    ASSERT_NEAR(glm::length(q.dir), 1.0, 1e-9);
    const std::optional<Ray> exact = trace_sphere(s, 1.5, false, r);
    ASSERT_TRUE(exact);
    angles.push_back(angle_between(q.dir, exact->dir) * 180.0 / kPi);
  }
  std::sort(angles.begin(), angles.end());
  const double median = angles[angles.size() / 2], p95 = angles[angles.size() * 95 / 100];
  std::printf(
      "  res 96,4, %zu lines entering 0.95-0.995 radii out: angle median %.3f deg, "
      "p95 %.3f deg\n",
      angles.size(), median, p95);
  EXPECT_GT(angles.size(), 1000u);
  EXPECT_LT(median, 0.5);
  EXPECT_LT(p95, 2.0);
}

TEST(LutTable, NodesOnCellEdgesAndRaysAtTheMaximumAngle) {
  const Sphere s{Vec3(0.0, 0.0, -1.0), 0.25};
  const RayTable t = build_sphere_table(options(s, 1.5, 9, 5));
  // A node's own ray reads back the node's ray (exactly on a cell edge, and at the last node).
  int checked = 0;
  for (int i = 0; i < t.nx; ++i)
    for (int j = 0; j < t.ny; ++j)
      for (int k : {0, 2, 4})
        for (int l : {0, 4}) {
          const float* n = &t.nodes[t.node_offset(i, j, k, l)];
          Ray q = t.node_ray(i, j, k, l);
          const std::optional<Ray> exact = trace_sphere(s, 1.5, false, q);
          const bool hit = sample_ray_table(t, q);
          if (n[3] == 0.0f) continue;  // a miss node: its neighbours decide
          ASSERT_TRUE(hit) << i << " " << j << " " << k << " " << l;
          ASSERT_TRUE(exact);
          EXPECT_LT(angle_between(q.dir, exact->dir), 1e-6);  // float storage
          EXPECT_LT(distance_to_line(q.origin, *exact), 1e-6);
          ++checked;
        }
  EXPECT_GT(checked, 20);
  // Through the centre at the largest slopes on both axes: inside, and exact on the corner.
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const Vec3 dir = sx * t.max_slope * t.axis_x + sy * t.max_slope * t.axis_y - t.axis_z;
      Ray q{s.center + dir, dir};
      ASSERT_TRUE(sample_ray_table(t, q));
      EXPECT_LT(angle_between(q.dir, dir), 1e-6) << "the central ray is undeviated";
      // Just beyond the angle: outside the table.
      const Vec3 beyond =
          1.001 * sx * t.max_slope * t.axis_x + sy * t.max_slope * t.axis_y - t.axis_z;
      Ray b{s.center, beyond};
      EXPECT_FALSE(sample_ray_table(t, b));
    }
}

TEST(LutTable, HugeAndTinySpheresGiveTheSameRelativeAccuracy) {
  // The table is scale-free: a 1e3 m sphere 1e4 m away and a 1e-4 m one give the same angles.
  std::vector<double> medians;
  for (const Sphere& s : {Sphere{Vec3(0.0, 0.0, -1e4), 1e3}, Sphere{Vec3(0.0, 0.0, -1.0), 1e-4},
                          Sphere{Vec3(0.0, 0.0, -1.0), 0.3}}) {
    SphereTableOptions o = options(s, 1.5, 12, 12);
    const RayTable t = build_sphere_table(o);
    std::vector<double> angles;
    for (const Ray& r : table_rays(t, 1000, 0.7, 1.0, 47)) {
      Ray q = r;
      ASSERT_TRUE(sample_ray_table(t, q)) << "radius " << s.radius;
      ASSERT_TRUE(finite(q.dir) && finite(q.origin));
      const std::optional<Ray> exact = trace_sphere(s, 1.5, false, r);
      angles.push_back(angle_between(q.dir, exact->dir));
      EXPECT_LT(distance_to_line(q.origin, *exact) / s.radius, 0.05) << "radius " << s.radius;
    }
    std::sort(angles.begin(), angles.end());
    medians.push_back(angles[angles.size() / 2]);
  }
  EXPECT_NEAR(medians[0], medians[2], 0.05 * medians[2]);
  EXPECT_NEAR(medians[1], medians[2], 0.05 * medians[2]);
  // Extreme indices build finite tables that read as valid files.
  for (double ior : {1e-3, 1e3}) {
    const RayTable t = build_sphere_table(options(Sphere{Vec3(0, 0, -1), 0.3}, ior, 6, 6));
    const auto file = scratch_dir() / "extreme.lut";
    write_ray_table(file, t);
    EXPECT_NO_THROW(read_ray_table(file)) << "ior " << ior;
  }
}

// ------------------------------------------------------------------------------------------
// Against an independent tracer: the sphere over a picture, rendered from the canonical pinhole

// Snell's law written here, not the library's trace: the entry by the quadratic's smaller root,
// the exit by its larger root from the entry point, the vector form of refraction at both.
// Nothing where the line misses, or on a total internal reflection (the indices tested here
// are above the outside's, where a sphere has none).
std::optional<Ray> snell_sphere(const Sphere& s, double ior, const Ray& r) {
  const std::optional<Vec3> entry = first_hit(s, r);
  if (!entry) return std::nullopt;
  const Vec3 d = glm::normalize(r.dir);
  auto refract = [](const Vec3& i, const Vec3& n, double eta) -> std::optional<Vec3> {
    const double c = -glm::dot(i, n), k = 1.0 - eta * eta * (1.0 - c * c);
    if (k < 0.0) return std::nullopt;
    return glm::normalize(eta * i + (eta * c - std::sqrt(k)) * n);
  };
  const std::optional<Vec3> in = refract(d, (*entry - s.center) / s.radius, 1.0 / ior);
  if (!in) return std::nullopt;
  const Vec3 m = *entry - s.center;
  const double b = glm::dot(m, *in), c = glm::dot(m, m) - s.radius * s.radius;
  const Vec3 exit = *entry + (-b + std::sqrt(std::max(b * b - c, 0.0))) * *in;
  const std::optional<Vec3> out = refract(*in, -(exit - s.center) / s.radius, ior);
  if (!out) return std::nullopt;
  return Ray{exit, *out};
}

std::optional<Ray> mirror_sphere(const Sphere& s, const Ray& r) {
  const std::optional<Vec3> hit = first_hit(s, r);
  if (!hit) return std::nullopt;
  const Vec3 d = glm::normalize(r.dir), n = (*hit - s.center) / s.radius;
  return Ray{*hit, d - 2.0 * glm::dot(d, n) * n};
}

// A picture 5 m square on the plane z = -3 (detail of a few centimetres), clear where a ray
// does not reach it; and, for mirrors, a sky: a colour for every direction.
Vec3 picture(const Ray& r) {
  const Vec3 d = glm::normalize(r.dir);
  if (!(d.z < -1e-9)) return Vec3(0.0);
  const Vec3 p = r.origin + ((-3.0 - r.origin.z) / d.z) * d;
  if (!(std::abs(p.x) <= 2.5 && std::abs(p.y) <= 2.5)) return Vec3(0.0);
  const double u = p.x * 6.0, v = p.y * 6.0;
  const double c = 0.5 + 0.25 * std::sin(3.1 * u) * std::cos(2.3 * v) +
                   0.2 * double((int(std::floor(u)) + int(std::floor(v))) & 1);
  return Vec3(c, 0.5 * c + 0.25 * std::sin(7.0 * p.x), 1.0 - c);
}
Vec3 sky(const Ray& r) {
  const Vec3 d = glm::normalize(r.dir);
  return Vec3(0.5 + 0.4 * std::sin(9.0 * d.x) * std::cos(7.0 * d.y), 0.5 + 0.4 * d.z,
              0.5 + 0.4 * std::cos(11.0 * d.x + 5.0 * d.y));
}

// PSNR (peak 1) of `table`'s image of the sphere against the independent tracer's, from the
// canonical pinhole at the origin over a square field 1.4 sphere diameters wide around it; a
// ray the sphere does not send on shows the background along itself.
double reference_psnr(const RayTable& table, const Sphere& s, double ior, bool reflect,
                      int size = 160) {
  const Vec3 axis = glm::normalize(s.center);
  const Vec3 right = glm::normalize(glm::cross(axis, Vec3(0.0, 1.0, 0.0)));
  const Vec3 up = glm::cross(right, axis);
  const double half = 1.4 * s.radius / glm::length(s.center);
  double se = 0.0;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double a = half * (2.0 * (x + 0.5) / size - 1.0),
                   b = half * (1.0 - 2.0 * (y + 0.5) / size);
      const Ray r{Vec3(0.0), axis + a * right + b * up};
      const auto shade = reflect ? sky : picture;
      const std::optional<Ray> exact = reflect ? mirror_sphere(s, r) : snell_sphere(s, ior, r);
      const Vec3 want = exact ? shade(*exact) : shade(r);
      Ray q = r;
      const Vec3 got = sample_ray_table(table, q) ? shade(q) : shade(r);
      const Vec3 e = got - want;
      se += glm::dot(e, e) / 3.0;
    }
  }
  const double mse = se / double(size * size);
  return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : 200.0;
}

TEST(LutReference, RefractionMatchesAnIndependentTracerOnAndOffTheAxis) {
  // The sphere, one far off the axis, a small distant one, and water.
  struct Case {
    Sphere s;
    double ior;
  };
  const Case cases[] = {{{Vec3(0.05, 0.02, -1.5), 0.3}, 1.5},
                        {{Vec3(0.55, -0.3, -1.6), 0.25}, 1.5},
                        {{Vec3(-0.2, 0.1, -2.4), 0.12}, 1.5},
                        {{Vec3(0.05, 0.02, -1.5), 0.3}, 1.33}};
  for (const Case& c : cases) {
    SphereTableOptions o;
    o.sphere = c.s;
    o.ior = c.ior;
    const double db = reference_psnr(build_sphere_table(o), c.s, c.ior, false);
    std::printf("  sphere (%.2f, %.2f, %.2f) r %.2f, index %.2f, default table: %.2f dB\n",
                c.s.center.x, c.s.center.y, c.s.center.z, c.s.radius, c.ior, db);
    EXPECT_GE(db, 38.0);
  }
}

TEST(LutReference, TheErrorFallsAsThePositionsGrow) {
  const Sphere s{Vec3(0.05, 0.02, -1.5), 0.3};
  double last = 0.0;
  for (int n : {24, 48, 96, 192}) {
    const double db = reference_psnr(build_sphere_table(options(s, 1.5, n, 4)), s, 1.5, false);
    std::printf("  %d positions, 4 slopes: %.2f dB\n", n, db);
    if (last > 0.0) {
      EXPECT_GE(db, last + 3.0) << n << " positions";
    }
    last = db;
  }
}

TEST(LutReference, ReflectionAndIndexOne) {
  const Sphere s{Vec3(0.15, -0.05, -1.5), 0.3};
  SphereTableOptions o;
  o.sphere = s;
  o.reflect = true;
  const double mirror = reference_psnr(build_sphere_table(o), s, 1.0, true);
  o.reflect = false;
  o.ior = 1.0;
  const double one = reference_psnr(build_sphere_table(o), s, 1.0, false);
  std::printf("  mirror: %.2f dB; index 1: %.2f dB\n", mirror, one);
  EXPECT_GE(mirror, 38.0);
  EXPECT_GE(one, 40.0);
}

// ------------------------------------------------------------------------------------------
// Options

TEST(LutOptions, CheckNamesTheOption) {
  const Sphere s{Vec3(0.0, 0.0, -1.0), 0.3};
  auto message = [](SphereTableOptions o) { return error_of([&] { o.check(); }); };
  SphereTableOptions o = options(s, 1.5, 8, 8);
  EXPECT_NO_THROW(o.check());
  for (double r : {0.0, -1.0, double(NAN), double(INFINITY)}) {
    SphereTableOptions b = o;
    b.sphere.radius = r;
    EXPECT_NE(message(b).find("--radius must be > 0"), std::string::npos) << r;
  }
  for (double ior : {0.0, -1.5, double(NAN)}) {
    SphereTableOptions b = o;
    b.ior = ior;
    EXPECT_NE(message(b).find("--ior"), std::string::npos) << ior;
  }
  for (int n : {1, 0, 4097}) {
    SphereTableOptions b = o;
    b.position_resolution = n;
    EXPECT_NE(message(b).find("--resolution"), std::string::npos) << n;
    b = o;
    b.slope_resolution = n;
    EXPECT_NE(message(b).find("--resolution"), std::string::npos) << n;
  }
  {
    SphereTableOptions b = o;
    b.position_resolution = b.slope_resolution = 200;  // 51 GB
    EXPECT_NE(message(b).find("--resolution"), std::string::npos);
  }
  for (double a : {0.0, -10.0, 80.5, double(NAN)}) {
    SphereTableOptions b = o;
    b.max_angle_deg = a;
    EXPECT_NE(message(b).find("--max-angle"), std::string::npos) << a;
  }
  SphereTableOptions b = o;
  b.toward = s.center;
  EXPECT_NE(message(b).find("--toward"), std::string::npos);
  EXPECT_THROW(build_sphere_table(b), Error);
}

// ------------------------------------------------------------------------------------------
// The file

std::string read_bytes(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
std::filesystem::path write_bytes(const std::filesystem::path& f, const std::string& bytes) {
  std::ofstream(f, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  return f;
}
template <typename T>
void poke(std::string& bytes, size_t offset, T value) {
  std::memcpy(&bytes[offset], &value, sizeof value);  // the test host is little-endian
}

class LutFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir();
    SphereTableOptions o = options(Sphere{Vec3(0.1, -0.2, -1.5), 0.3}, 1.5, 5, 4);
    o.toward = Vec3(0.2, 0.1, 0.0);
    table_ = build_sphere_table(o);
    file_ = dir_ / "t.lut";
    write_ray_table(file_, table_);
    bytes_ = read_bytes(file_);
  }
  // The message of reading `bytes` as a file.
  std::string error_for(const std::string& bytes, bool header_only = false) {
    const auto f = write_bytes(dir_ / "bad.lut", bytes);
    const std::string m = error_of([&] { read_ray_table(f, header_only); });
    EXPECT_NE(m.find("bad.lut"), std::string::npos) << "the message names the file: " << m;
    return m;
  }
  // The first float of node n.
  size_t node_byte(size_t n) const { return kRayTableHeaderBytes + 32 * n; }
  size_t first_node(bool hit) const {
    for (size_t n = 0; n < table_.node_count(); ++n)
      if ((table_.nodes[8 * n + 3] != 0.0f) == hit) return n;
    ADD_FAILURE() << "no such node";
    return 0;
  }
  std::filesystem::path dir_, file_;
  RayTable table_;
  std::string bytes_;
};

TEST_F(LutFile, RoundTripIsExact) {
  EXPECT_EQ(bytes_.size(), kRayTableHeaderBytes + table_.payload_bytes());
  EXPECT_EQ(bytes_.substr(0, 8), "lfedlut\n");
  const RayTable back = read_ray_table(file_);
  EXPECT_EQ(back.kind, table_.kind);
  EXPECT_EQ(back.center, table_.center);
  EXPECT_EQ(back.axis_x, table_.axis_x);
  EXPECT_EQ(back.axis_y, table_.axis_y);
  EXPECT_EQ(back.axis_z, table_.axis_z);
  EXPECT_EQ(back.half_width, table_.half_width);
  EXPECT_EQ(back.max_slope, table_.max_slope);
  EXPECT_EQ(back.nx, 5);
  EXPECT_EQ(back.ny, 5);
  EXPECT_EQ(back.nsx, 4);
  EXPECT_EQ(back.nsy, 4);
  EXPECT_EQ(back.sphere.center, table_.sphere.center);
  EXPECT_EQ(back.sphere.radius, table_.sphere.radius);
  EXPECT_EQ(back.ior, table_.ior);
  ASSERT_EQ(back.nodes.size(), table_.nodes.size());
  EXPECT_EQ(std::memcmp(back.nodes.data(), table_.nodes.data(), table_.payload_bytes()), 0);
  const RayTable header = read_ray_table(file_, true);
  EXPECT_TRUE(header.nodes.empty());
  EXPECT_EQ(header.nx, 5);
  // The documented offsets.
  uint32_t u = 0;
  std::memcpy(&u, &bytes_[12], 4);
  EXPECT_EQ(u, 0u);
  std::memcpy(&u, &bytes_[24], 4);
  EXPECT_EQ(u, 4u);
  double d = 0;
  std::memcpy(&d, &bytes_[176], 8);
  EXPECT_EQ(d, 0.3);
  std::memcpy(&d, &bytes_[184], 8);
  EXPECT_EQ(d, 1.5);
  uint64_t payload = 0;
  std::memcpy(&payload, &bytes_[192], 8);
  EXPECT_EQ(payload, table_.payload_bytes());
  // No temporary left beside it.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(LutFile, TruncatedFilesAreRefused) {
  EXPECT_NE(error_for(bytes_.substr(0, 100)).find("shorter than the 200-byte header"),
            std::string::npos);
  EXPECT_NE(error_for("").find("shorter than the 200-byte header"), std::string::npos);
  const std::string cut = bytes_.substr(0, bytes_.size() - 5);
  const std::string m = error_for(cut);
  EXPECT_NE(m.find("the payload is " + std::to_string(table_.payload_bytes() - 5) +
                   " bytes but the header says " + std::to_string(table_.payload_bytes())),
            std::string::npos)
      << m;
  EXPECT_NE(error_for(cut, true).find("the payload is"), std::string::npos) << "header only too";
  EXPECT_NE(error_for(bytes_ + "x").find("extra bytes"), std::string::npos);
}

TEST_F(LutFile, EveryHeaderFieldIsChecked) {
  struct Case {
    size_t offset;
    std::string value;  // raw bytes
    std::string expect;
  };
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  auto f64 = [](double v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
  auto u64 = [](uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
  const Case cases[] = {
      {0, "lfedLUT\n", "bad magic"},
      {8, u32(3), "version (byte 8) is 3"},
      {12, u32(2), "kind (byte 12) is 2"},
      {16, u32(1), "nx (byte 16) is 1"},
      {20, u32(5000), "ny (byte 20) is 5000"},
      {24, u32(0), "nsx (byte 24)"},
      {28, u32(4097), "nsy (byte 28)"},
      {32, u32(7), "floats per node (byte 32) is 7"},
      {36, u32(1), "reserved (byte 36) is 1"},
      {48, f64(NAN), "centre (byte 48)"},
      {64, f64(INFINITY), "x axis (byte 64)"},
      {64, f64(0.5), "x axis (byte 64) has length"},
      {112, f64(-table_.axis_z.x), "z axis"},  // no longer a unit vector or not orthogonal
      {136, f64(0.0), "half_width (byte 136)"},
      {144, f64(-1.0), "max_slope (byte 144)"},
      {160, f64(NAN), "sphere centre (byte 160)"},
      {176, f64(0.0), "sphere radius (byte 176)"},
      {176, f64(-0.3), "sphere radius (byte 176)"},
      {184, f64(0.0), "index of refraction (byte 184)"},
      {192, u64(12345), "payload bytes (byte 192) is 12345"},
  };
  for (const Case& c : cases) {
    std::string b = bytes_;
    b.replace(c.offset, c.value.size(), c.value);
    const std::string m = error_for(b, true);
    EXPECT_NE(m.find(c.expect), std::string::npos) << "offset " << c.offset << ": " << m;
  }
  // Left-handed axes: z negated.
  std::string b = bytes_;
  for (int a = 0; a < 3; ++a) poke(b, 112 + 8 * size_t(a), -table_.axis_z[a]);
  EXPECT_NE(error_for(b).find("right-handed"), std::string::npos);
}

TEST_F(LutFile, EveryNodeIsChecked) {
  const size_t hit = first_node(true), miss = first_node(false);
  const RayTable& t = table_;
  auto name = [&](size_t n) {
    const size_t k = n % size_t(t.nsx), l = (n / size_t(t.nsx)) % size_t(t.nsy);
    const size_t j = (n / size_t(t.nsx * t.nsy)) % size_t(t.ny),
                 i = n / size_t(t.nsx * t.nsy * t.ny);
    return "node (" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
           ", " + std::to_string(l) + ")";
  };
  {
    std::string b = bytes_;
    poke(b, node_byte(hit) + 4, float(NAN));
    const std::string m = error_for(b);
    EXPECT_NE(m.find(name(hit) + " at byte " + std::to_string(node_byte(hit) + 4)),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("not finite"), std::string::npos) << m;
    EXPECT_NO_THROW(read_ray_table(write_bytes(dir_ / "h.lut", b), true)) << "header only";
  }
  {
    std::string b = bytes_;
    poke(b, node_byte(hit) + 12, 0.5f);
    const std::string m = error_for(b);
    EXPECT_NE(m.find("hit flag is 0.5"), std::string::npos) << m;
    EXPECT_NE(m.find(name(hit)), std::string::npos) << m;
  }
  {
    std::string b = bytes_;
    poke(b, node_byte(hit) + 16, 2.0f);
    EXPECT_NE(error_for(b).find("the direction has length"), std::string::npos);
  }
  {
    std::string b = bytes_;
    poke(b, node_byte(hit) + 28, -0.5f);
    const std::string m = error_for(b);
    EXPECT_NE(m.find("the signed distance of a hit node is -0.5"), std::string::npos) << m;
  }
  {
    std::string b = bytes_;
    poke(b, node_byte(miss) + 28, 1.5f);
    EXPECT_NE(error_for(b).find("the signed distance is 1.5, more than 1"), std::string::npos);
  }
  {
    std::string b = bytes_;
    poke(b, node_byte(miss) + 16, 0.0f);
    poke(b, node_byte(miss) + 20, 0.0f);
    poke(b, node_byte(miss) + 24, 0.0f);
    EXPECT_NE(error_for(b).find("the direction has length 0"), std::string::npos)
        << "a version 2 miss node holds a ray too";
  }
  // A version 1 file (miss nodes all zeros, no signed distance) is still read and checked.
  std::string v1 = bytes_;
  poke(v1, 8, uint32_t(1));
  for (size_t n = 0; n < t.node_count(); ++n) {
    const bool is_hit = t.nodes[8 * n + 3] != 0.0f;
    for (int f = 0; f < 8; ++f)
      if (!is_hit || f == 7) poke(v1, node_byte(n) + 4 * size_t(f), 0.0f);
  }
  EXPECT_EQ(read_ray_table(write_bytes(dir_ / "v1.lut", v1)).version, 1u);
  {
    std::string b = v1;
    poke(b, node_byte(miss) + 20, 0.25f);
    const std::string m = error_for(b);
    EXPECT_NE(m.find("a miss node (flag 0) must be all zeros"), std::string::npos) << m;
    EXPECT_NE(m.find(name(miss)), std::string::npos) << m;
  }
  {
    std::string b = v1;
    poke(b, node_byte(hit) + 28, 1.0f);
    EXPECT_NE(error_for(b).find("float 7 is 1"), std::string::npos);
  }
}

TEST_F(LutFile, AMissingFileIsNamed) {
  const std::string m = error_of([&] { read_ray_table(dir_ / "none.lut"); });
  EXPECT_NE(m.find("none.lut"), std::string::npos);
}

TEST_F(LutFile, TheWriterRefusesABrokenTable) {
  RayTable t = table_;
  t.nodes.pop_back();
  EXPECT_NE(error_of([&] { write_ray_table(dir_ / "w.lut", t); }).find("floats"),
            std::string::npos);
  t = table_;
  t.ior = NAN;
  EXPECT_NE(error_of([&] { write_ray_table(dir_ / "w.lut", t); }).find("index of refraction"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "w.lut"));
}

// ------------------------------------------------------------------------------------------
// `lfedit lut sphere`

TEST(LutCommand, WritesATableThatReadsBack) {
  const auto dir = scratch_dir();
  const auto out = dir / "glass.lut";
  const CommandResult r = run_lfedit(
      "lut sphere --center 0.1,0,-2 --radius 0.4 --ior 1.33 "
      "--resolution 6,4 --max-angle 20 -o '" +
      out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hits"), std::string::npos) << r.output;
  const RayTable t = read_ray_table(out);
  EXPECT_EQ(t.nx, 6);
  EXPECT_EQ(t.nsx, 4);
  EXPECT_EQ(t.ior, 1.33);
  EXPECT_EQ(t.sphere.radius, 0.4);
  EXPECT_NEAR(t.max_slope, std::tan(20.0 * kPi / 180.0), 1e-15);
  EXPECT_EQ(t.kind, RayTableKind::Refraction);
  const auto mirror = dir / "mirror.lut";
  const CommandResult m = run_lfedit(
      "lut sphere --center 0,0,-2 --radius 0.4 --reflect "
      "--resolution 4 --toward 0,1,0 --quiet -o '" +
      mirror.string() + "'");
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_TRUE(m.output.empty()) << m.output;
  const RayTable mt = read_ray_table(mirror);
  EXPECT_EQ(mt.kind, RayTableKind::Reflection);
  EXPECT_EQ(mt.nsy, 4);
  EXPECT_LT(glm::length(mt.axis_z - glm::normalize(Vec3(0, 1, 2))), 1e-15);
}

TEST(LutCommand, BadOptionsAreNamedAndNothingIsWritten) {
  const auto dir = scratch_dir();
  const auto out = dir / "t.lut";
  const std::string base = "lut sphere -o '" + out.string() + "' ";
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"--center 0,0,-2 --radius 0 --ior 1.5", "--radius must be > 0, got 0"},
      {"--center 0,0,-2 --radius -1 --ior 1.5", "--radius must be > 0, got -1"},
      {"--center 0,0,-2 --radius 0.5 --ior 0", "--ior must be > 0, got 0"},
      {"--center 0,0,-2 --radius 0.5 --ior -2", "--ior must be > 0"},
      {"--center 0,0,-2 --radius 0.5", "--ior"},
      {"--center 0,0,-2 --radius 0.5 --ior 1.5 --resolution 1", "--resolution"},
      {"--center 0,0,-2 --radius 0.5 --ior 1.5 --resolution 8,5000", "--resolution"},
      {"--center 0,0,-2 --radius 0.5 --ior 1.5 --max-angle 90", "--max-angle"},
      {"--center 0,0,-2 --radius 0.5 --ior 1.5 --toward 0,0,-2", "--toward"},
      {"--center 0,0 --radius 0.5 --ior 1.5", "--center"},
      {"--radius 0.5 --ior 1.5", "--center"},
      {"--center 0,0,-2 --radius abc --ior 1.5", "--radius"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run_lfedit(base + c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }
  const CommandResult wrong = run_lfedit("lut sphere --center 0,0,-2 --radius 0.5 --ior 1.5 -o '" +
                                         (dir / "t.png").string() + "'");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.output.find(".lut"), std::string::npos) << wrong.output;
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 0) << "no output and no temporary";
}

TEST(LutCommand, BenchRunsAndReportsEveryResolution) {
  const CommandResult r = run_lfedit("bench lut --sizes 6,20x6 --size 48x48 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\n       6,6 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\n      20,6 "), std::string::npos) << r.output;
  const CommandResult bad = run_lfedit("bench lut --sizes 1 --quiet");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--sizes: --resolution must be within [2, 4096]"), std::string::npos)
      << bad.output;
}

}  // namespace
}  // namespace lf::test
