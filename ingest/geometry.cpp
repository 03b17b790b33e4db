// Ray/plane intersection in double precision, robust to scale: every tolerance is relative, so
// the same code works for a focal plane a micrometre away and one a thousand kilometres away,
// and for rigs placed 100 km from the world origin.
#include "lf/geometry.hpp"

#include <cmath>

namespace lf {

namespace {

// A rectangle is degenerate, and a ray parallel to it, when the sine of the relevant angle is
// below this. Well above double rounding (1e-16) and far below any angle a camera would use.
constexpr double kRelativeTolerance = 1e-12;

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

std::optional<PlaneHit> intersect_plane(const Ray& ray, const Rect& rect) {
  if (!finite(ray.origin) || !finite(ray.dir) || !finite(rect.origin) || !finite(rect.right) ||
      !finite(rect.up)) {
    return std::nullopt;
  }
  const Vec3 n = rect.normal();
  const double n_len = glm::length(n);
  const double right_len = glm::length(rect.right);
  const double up_len = glm::length(rect.up);
  // |n| = |right| |up| sin(angle between them): a relative test on the sine.
  if (!(n_len > kRelativeTolerance * right_len * up_len) || n_len == 0.0) return std::nullopt;

  const double denom = glm::dot(n, ray.dir);
  const double dir_len = glm::length(ray.dir);
  // |n.dir| = |n| |dir| sin(angle between ray and plane).
  if (!(std::abs(denom) > kRelativeTolerance * n_len * dir_len)) return std::nullopt;

  // Work relative to the ray origin rather than with absolute points: far from the world origin
  // the difference keeps its precision where the absolute hit point would not.
  const Vec3 to_origin = rect.origin - ray.origin;
  const double t = glm::dot(n, to_origin) / denom;
  const Vec3 d = t * ray.dir - to_origin;  // hit point minus rect.origin

  // Least squares in the plane: the 2x2 Gram system of right and up, whose determinant is
  // |right x up|^2 (Lagrange's identity), computed from n to avoid the cancellation of
  // rr*uu - ru^2 when right and up are nearly parallel.
  const double rr = glm::dot(rect.right, rect.right);
  const double uu = glm::dot(rect.up, rect.up);
  const double ru = glm::dot(rect.right, rect.up);
  const double dr = glm::dot(d, rect.right);
  const double du = glm::dot(d, rect.up);
  const double det = n_len * n_len;
  PlaneHit hit;
  hit.a = (dr * uu - du * ru) / det;
  hit.b = (du * rr - dr * ru) / det;
  hit.t = t;
  if (!std::isfinite(hit.a) || !std::isfinite(hit.b) || !std::isfinite(hit.t)) return std::nullopt;
  return hit;
}

}  // namespace lf
