// Rays, rectangles and transforms in double precision.
//
// Conventions: right-handed, metres, y up. A ray is an origin and a direction and
// stands for the whole oriented line: plane intersections are taken at any parameter t, so an
// eye between the two planes of a light field still reads it. A rectangle is
// `origin + a*right + b*up`, a, b in [0, 1].
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <optional>

namespace lf {

using Vec3 = glm::dvec3;
using Mat4 = glm::dmat4;

struct Ray {
  Vec3 origin{0.0};
  Vec3 dir{0.0, 0.0, -1.0};
};

struct Rect {
  Vec3 origin{0.0};
  Vec3 right{1.0, 0.0, 0.0};
  Vec3 up{0.0, 1.0, 0.0};

  Vec3 at(double a, double b) const { return origin + a * right + b * up; }
  Vec3 normal() const { return glm::cross(right, up); }
  // A rectangle from the language's `plane(center, right, up)`: center +- right +- up.
  static Rect from_center(const Vec3& center, const Vec3& half_right, const Vec3& half_up) {
    return Rect{center - half_right - half_up, 2.0 * half_right, 2.0 * half_up};
  }
};

// Where a line meets a rectangle's plane, in the rectangle's (a, b) coordinates.
struct PlaneHit {
  double a = 0.0;
  double b = 0.0;
  double t = 0.0;  // ray parameter: origin + t*dir
};

// Intersects the line of `ray` with the plane of `rect` (right and up need not be orthogonal).
// Returns nothing when the ray is parallel to the plane (within a relative tolerance), when the
// rectangle is degenerate, or when the result is not finite. The returned (a, b) may lie
// outside [0, 1]: callers decide what a miss of the rectangle means.
std::optional<PlaneHit> intersect_plane(const Ray& ray, const Rect& rect);

// The dual basis of a rectangle's right and up: for p on its plane,
// a = dot(p - origin, right) and b = dot(p - origin, up). right and up need not be orthogonal;
// zero vectors for a degenerate rectangle.
struct DualBasis {
  Vec3 right{0.0};
  Vec3 up{0.0};
};
DualBasis dual_basis(const Rect& rect);

// intersect_plane with the work that depends only on the rectangle (its normal, the tolerance,
// the inverse of the Gram matrix of right and up) done once, for loops that meet one rectangle
// with many rays (LightField::sample). intersect_plane(ray, rect) is exactly
// PlaneIntersector(rect)(ray), so the two never disagree about a ray.
class PlaneIntersector {
 public:
  PlaneIntersector() = default;  // meets nothing
  explicit PlaneIntersector(const Rect& rect);

  std::optional<PlaneHit> operator()(const Ray& ray) const {
    // Parallel when |n.dir| <= tol |n| |dir|, compared squared (no square roots per ray).
    const double denom = glm::dot(normal_, ray.dir);
    if (!(denom * denom > tolerance_sq_ * glm::dot(ray.dir, ray.dir))) return std::nullopt;
    // Relative to the ray origin, which keeps precision far from the world origin.
    const Vec3 to_origin = origin_ - ray.origin;
    const double t = glm::dot(normal_, to_origin) / denom;
    const Vec3 d = t * ray.dir - to_origin;  // the hit point minus the rectangle's origin
    const PlaneHit hit{glm::dot(d, dual_right_), glm::dot(d, dual_up_), t};
    if (!std::isfinite(hit.a) || !std::isfinite(hit.b) || !std::isfinite(hit.t)) {
      return std::nullopt;
    }
    return hit;
  }

 private:
  Vec3 origin_{0.0};
  Vec3 normal_{0.0};
  Vec3 dual_right_{0.0};  // a = dot(p - origin, dual_right) for p in the plane
  Vec3 dual_up_{0.0};
  double tolerance_sq_ = HUGE_VAL;  // (tol |n|)^2; infinite for a degenerate rectangle
};

// True when (a, b) lies in the closed unit square, with a tolerance of `eps` for rays that
// land exactly on an edge (a camera at the border of the UV rectangle).
// Whether every coordinate is finite (neither NaN nor infinite).
inline bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

inline bool inside_unit(double a, double b, double eps = 1e-9) {
  return a >= -eps && a <= 1.0 + eps && b >= -eps && b <= 1.0 + eps;
}

// Affine transforms of points, directions and rays.
inline Vec3 transform_point(const Mat4& m, const Vec3& p) { return Vec3(m * glm::dvec4(p, 1.0)); }
inline Vec3 transform_dir(const Mat4& m, const Vec3& d) { return Vec3(m * glm::dvec4(d, 0.0)); }
inline Ray transform_ray(const Mat4& m, const Ray& r) {
  return Ray{transform_point(m, r.origin), transform_dir(m, r.dir)};
}
inline Rect transform_rect(const Mat4& m, const Rect& r) {
  return Rect{transform_point(m, r.origin), transform_dir(m, r.right), transform_dir(m, r.up)};
}

}  // namespace lf
