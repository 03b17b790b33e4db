// The camera model of lf/camera.hpp: distortion, its Newton inverse, projection.
#include "lf/camera.hpp"

#include <cmath>

namespace lf {

Vec2 distort(const Distortion& d, const Vec2& n) {
  const double k1 = d.k[0], k2 = d.k[1], p1 = d.k[2], p2 = d.k[3], k3 = d.k[4];
  const double x = n.x, y = n.y;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return Vec2(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
              y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
}

namespace {

// d distort / d (x, y) at n: {{dxd/dx, dxd/dy}, {dyd/dx, dyd/dy}}.
void distortion_jacobian(const Distortion& d, const Vec2& n, double j[2][2]) {
  const double k1 = d.k[0], k2 = d.k[1], p1 = d.k[2], p2 = d.k[3], k3 = d.k[4];
  const double x = n.x, y = n.y;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r^2
  j[0][0] = radial + x * dradial_dr2 * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x;
  j[0][1] = x * dradial_dr2 * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y;
  j[1][0] = y * dradial_dr2 * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y;
  j[1][1] = radial + y * dradial_dr2 * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x;
}

}  // namespace

std::optional<Vec2> undistort(const Distortion& d, const Vec2& distorted) {
  if (!std::isfinite(distorted.x) || !std::isfinite(distorted.y)) return std::nullopt;
  if (d.is_zero()) return distorted;
  Vec2 n = distorted;
  for (int it = 0; it < 50; ++it) {
    const Vec2 r = distort(d, n) - distorted;
    const double scale = 1.0 + std::abs(distorted.x) + std::abs(distorted.y);
    if (std::abs(r.x) <= 1e-12 * scale && std::abs(r.y) <= 1e-12 * scale) return n;
    double j[2][2];
    distortion_jacobian(d, n, j);
    const double det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    // A Jacobian that vanishes or flips sign is where the model folds over: no inverse there.
    if (!(det > 1e-12)) return std::nullopt;
    const Vec2 step((j[1][1] * r.x - j[0][1] * r.y) / det, (-j[1][0] * r.x + j[0][0] * r.y) / det);
    n -= step;
    if (!std::isfinite(n.x) || !std::isfinite(n.y)) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Vec3> to_camera(const CameraModel& camera, const Vec3& rig_point) {
  const Vec3 p = camera.rotation * (rig_point - camera.center);
  if (!(p.z > 0.0) || !std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  return p;
}

std::optional<Vec2> project(const CameraModel& camera, const Vec3& rig_point) {
  const std::optional<Vec3> p = to_camera(camera, rig_point);
  if (!p) return std::nullopt;
  return to_pixel(camera.intrinsics, distort(camera.distortion, Vec2(p->x / p->z, p->y / p->z)));
}

std::array<std::array<double, 3>, 3> camera_matrix(const Intrinsics& k) {
  return {{{k.fx, 0.0, k.cx}, {0.0, k.fy, k.cy}, {0.0, 0.0, 1.0}}};
}

}  // namespace lf
