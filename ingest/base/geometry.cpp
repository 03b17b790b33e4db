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

}  // namespace

DualBasis dual_basis(const Rect& rect) {
  // Solving the 2x2 Gram system [rr ru; ru uu] (a, b) = (d.right, d.up) is a dot product with
  // each row of its inverse. The determinant rr*uu - ru^2 is |right x up|^2 (Lagrange's
  // identity), taken from the normal to avoid the cancellation of the difference when right and
  // up are nearly parallel.
  const double rr = glm::dot(rect.right, rect.right);
  const double uu = glm::dot(rect.up, rect.up);
  const double ru = glm::dot(rect.right, rect.up);
  const double det = glm::dot(rect.normal(), rect.normal());
  if (!(det > 0.0)) return {};
  return {(uu * rect.right - ru * rect.up) / det, (rr * rect.up - ru * rect.right) / det};
}

PlaneIntersector::PlaneIntersector(const Rect& rect) {
  if (!finite(rect.origin) || !finite(rect.right) || !finite(rect.up)) return;
  const Vec3 n = rect.normal();
  const double n_len = glm::length(n);
  // |n| = |right| |up| sin(angle between them): a relative test on the sine.
  if (!(n_len > kRelativeTolerance * glm::length(rect.right) * glm::length(rect.up))) return;
  // Each ray's (a, b) is then a dot product with each vector of the dual basis.
  const DualBasis dual = dual_basis(rect);
  origin_ = rect.origin;
  normal_ = n;
  dual_right_ = dual.right;
  dual_up_ = dual.up;
  tolerance_sq_ = kRelativeTolerance * kRelativeTolerance * n_len * n_len;
}

std::optional<PlaneHit> intersect_plane(const Ray& ray, const Rect& rect) {
  return PlaneIntersector(rect)(ray);
}

}  // namespace lf
