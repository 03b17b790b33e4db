// Table lookup: quadrilinear over the nodes that hit (include/lf/raytable.hpp).
#include <algorithm>
#include <cmath>

#include "lf/raytable.hpp"

namespace lf {

Ray RayTable::node_ray(int i, int j, int k, int l) const {
  auto coord = [](int n, int count, double half) { return half * (2.0 * n / (count - 1) - 1.0); };
  const double px = coord(i, nx, half_width), py = coord(j, ny, half_width);
  const double sx = coord(k, nsx, max_slope), sy = coord(l, nsy, max_slope);
  return Ray{center + px * axis_x + py * axis_y, sx * axis_x + sy * axis_y - axis_z};
}

namespace {

// Grid coordinate of v in [-half, half] over `count` nodes: the lower node and the fraction.
// False outside the range.
bool grid_cell(double v, double half, int count, int* lo, double* frac) {
  double g = (v / half + 1.0) * 0.5 * (count - 1);
  if (!(g >= 0.0 && g <= count - 1)) return false;  // also false for NaN
  int i = std::min(int(g), count - 2);
  *lo = i;
  *frac = g - i;
  return true;
}

}  // namespace

bool sample_ray_table(const RayTable& t, Ray& ray) {
  if (t.nodes.size() != t.node_count() * kRayTableFloatsPerNode) return false;
  // The ray in the table frame.
  const Vec3 o = ray.origin - t.center;
  const double ox = glm::dot(o, t.axis_x), oy = glm::dot(o, t.axis_y), oz = glm::dot(o, t.axis_z);
  const double dx = glm::dot(ray.dir, t.axis_x), dy = glm::dot(ray.dir, t.axis_y),
               dz = glm::dot(ray.dir, t.axis_z);
  if (!(dz < 0.0)) return false;
  const double sx = dx / -dz, sy = dy / -dz;
  const double px = ox + sx * oz, py = oy + sy * oz;  // where the line crosses plane A (z = 0)
  int i, j, k, l;
  double fi, fj, fk, fl;
  if (!grid_cell(px, t.half_width, t.nx, &i, &fi) || !grid_cell(py, t.half_width, t.ny, &j, &fj) ||
      !grid_cell(sx, t.max_slope, t.nsx, &k, &fk) || !grid_cell(sy, t.max_slope, t.nsy, &l, &fl))
    return false;
  double hit = 0.0;
  Vec3 point(0.0), dir(0.0);
  for (int c = 0; c < 16; ++c) {
    const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1, cl = (c >> 3) & 1;
    const double w =
        (ci ? fi : 1.0 - fi) * (cj ? fj : 1.0 - fj) * (ck ? fk : 1.0 - fk) * (cl ? fl : 1.0 - fl);
    const float* n = &t.nodes[t.node_offset(i + ci, j + cj, k + ck, l + cl)];
    if (n[3] == 0.0f || w == 0.0) continue;
    hit += w;
    point += w * Vec3(n[0], n[1], n[2]);
    dir += w * Vec3(n[4], n[5], n[6]);
  }
  if (!(hit >= 0.5)) return false;
  point /= hit;
  const double len = glm::length(dir);
  if (!(len > 1e-6 * hit) || !std::isfinite(len)) return false;  // directions that cancel
  dir /= len;
  ray.origin = t.center + point.x * t.axis_x + point.y * t.axis_y + point.z * t.axis_z;
  ray.dir = dir.x * t.axis_x + dir.y * t.axis_y + dir.z * t.axis_z;
  return true;
}

}  // namespace lf
