// Table lookup (include/lf/raytable.hpp): version 2 indexes a line by its slopes and its warped
// impact point in its own frame and blends all 16 nodes, cut at the silhouette by the signed
// distance; version 1 indexes it where it crosses plane A and blends only the nodes that hit.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "lf/raytable.hpp"

namespace lf {

namespace {

// The warp of the impact parameter b for a silhouette of radius r, and its inverse.
double warp_impact(double b, double r) {
  return b < r ? r * (2.0 / std::numbers::pi) * std::asin(std::max(b, 0.0) / r) : b;
}
double unwarp_impact(double q, double r) {
  return q < r ? r * std::sin(std::max(q, 0.0) / r * (std::numbers::pi / 2.0)) : q;
}

// Grid coordinate of v in [-half, half] over `count` nodes: the lower node and the fraction.
// False outside the range (a rounding's worth beyond its ends still counts: a ray at exactly
// the largest slope, in a frame turned from the world's, lands a last bit over).
bool grid_cell(double v, double half, int count, int* lo, double* frac) {
  constexpr double kEdge = 1e-9;
  double g = (v / half + 1.0) * 0.5 * (count - 1);
  if (!(g >= -kEdge * (count - 1) && g <= (1.0 + kEdge) * (count - 1)))
    return false;  // also false for NaN
  g = std::clamp(g, 0.0, double(count - 1));
  int i = std::min(int(g), count - 2);
  *lo = i;
  *frac = g - i;
  return true;
}

double node_coord(int n, int count, double half) { return half * (2.0 * n / (count - 1) - 1.0); }

}  // namespace

void RayTable::line_frame(const Vec3& u, Vec3* e1, Vec3* e2) {
  const Vec3 x(1.0, 0.0, 0.0);
  *e1 = glm::normalize(x - glm::dot(x, u) * u);
  *e2 = glm::cross(u, *e1);
}

Ray RayTable::node_ray(int i, int j, int k, int l) const {
  const double sx = node_coord(k, nsx, max_slope), sy = node_coord(l, nsy, max_slope);
  if (version < 2) {
    const double px = node_coord(i, nx, half_width), py = node_coord(j, ny, half_width);
    return Ray{center + px * axis_x + py * axis_y, sx * axis_x + sy * axis_y - axis_z};
  }
  const double q1 = node_coord(i, nx, half_width), q2 = node_coord(j, ny, half_width);
  const Vec3 u = glm::normalize(Vec3(sx, sy, -1.0));
  Vec3 e1, e2;
  line_frame(u, &e1, &e2);
  const double q = std::hypot(q1, q2);
  const Vec3 h = q > 0.0 ? (q1 * e1 + q2 * e2) * (unwarp_impact(q, sphere.radius) / q) : Vec3(0.0);
  const auto world = [&](const Vec3& v) { return v.x * axis_x + v.y * axis_y + v.z * axis_z; };
  return Ray{center + world(h), world(u)};
}

bool sample_ray_table(const RayTable& t, Ray& ray) {
  if (t.nodes.size() != t.node_count() * kRayTableFloatsPerNode) return false;
  // The ray in the table frame.
  const Vec3 o = ray.origin - t.center;
  const double ox = glm::dot(o, t.axis_x), oy = glm::dot(o, t.axis_y), oz = glm::dot(o, t.axis_z);
  const double dx = glm::dot(ray.dir, t.axis_x), dy = glm::dot(ray.dir, t.axis_y),
               dz = glm::dot(ray.dir, t.axis_z);
  if (!(dz < 0.0)) return false;
  const double sx = dx / -dz, sy = dy / -dz;
  const bool v1 = t.version < 2;
  double a, b;  // the position coordinates: plane A's (v1), the warped impact point's (v2)
  Vec3 u(0.0), e1(0.0), e2(0.0), impact_point(0.0);
  if (v1) {
    a = ox + sx * oz;  // where the line crosses plane A (z = 0)
    b = oy + sy * oz;
  } else {
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(len > 0.0) || !std::isfinite(len)) return false;
    u = Vec3(dx, dy, dz) / len;
    const Vec3 m(ox, oy, oz);
    const Vec3 h = m - glm::dot(m, u) * u;
    impact_point = h;
    const double impact = glm::length(h);
    RayTable::line_frame(u, &e1, &e2);
    const double scale = impact > 0.0 ? warp_impact(impact, t.sphere.radius) / impact : 0.0;
    a = glm::dot(h, e1) * scale;
    b = glm::dot(h, e2) * scale;
  }
  int i, j, k, l;
  double fi, fj, fk, fl;
  if (!grid_cell(a, t.half_width, t.nx, &i, &fi) || !grid_cell(b, t.half_width, t.ny, &j, &fj) ||
      !grid_cell(sx, t.max_slope, t.nsx, &k, &fk) || !grid_cell(sy, t.max_slope, t.nsy, &l, &fl))
    return false;
  double hit = 0.0, inside = 0.0;
  Vec3 point(0.0), dir(0.0);
  for (int c = 0; c < 16; ++c) {
    const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1, cl = (c >> 3) & 1;
    const double w =
        (ci ? fi : 1.0 - fi) * (cj ? fj : 1.0 - fj) * (ck ? fk : 1.0 - fk) * (cl ? fl : 1.0 - fl);
    const float* n = &t.nodes[t.node_offset(i + ci, j + cj, k + ck, l + cl)];
    if (w == 0.0 || (v1 && n[3] == 0.0f)) continue;
    hit += w;
    inside += w * n[7];
    point += w * Vec3(n[0], n[1], n[2]);
    dir += w * Vec3(n[4], n[5], n[6]);
  }
  // Version 2: every node holds a ray, the signed distance cuts at the silhouette; version 1:
  // only the hits, and at least half of the weight must hit.
  if (v1 ? !(hit >= 0.5) : !(inside > 0.0 && hit > 0.0)) return false;
  point /= hit;
  const double len = glm::length(dir);
  if (!(len > 1e-6 * hit) || !std::isfinite(len)) return false;  // directions that cancel
  dir /= len;
  if (!v1) {  // from the incoming line's frame to the table's
    point = impact_point + point.x * e1 + point.y * e2 + point.z * u;
    dir = glm::normalize(dir.x * e1 + dir.y * e2 + dir.z * u);
  }
  ray.origin = t.center + point.x * t.axis_x + point.y * t.axis_y + point.z * t.axis_z;
  ray.dir = dir.x * t.axis_x + dir.y * t.axis_y + dir.z * t.axis_z;
  return true;
}

}  // namespace lf
