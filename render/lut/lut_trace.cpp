// The exact trace through a sphere (Snell's law at both surfaces, total internal reflection, or a
// mirror), the options of a sphere table and the table's build (include/lf/raytable.hpp).
#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "lf/error.hpp"
#include "lf/raytable.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"

namespace lf {

namespace {

constexpr int kMaxBounces = 16;
constexpr double kRimInset = 1e-6;  // a miss node's line moved to (1 − this) of the radius
constexpr double kPi = 3.14159265358979323846;

// The refracted direction of unit `d` at a surface of unit normal `n` facing the incoming ray
// (dot(d, n) < 0), with eta = n_from / n_to; nothing on total internal reflection.
std::optional<Vec3> refract(const Vec3& d, const Vec3& n, double eta) {
  const double cos_i = -glm::dot(d, n);
  const double k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
  if (k < 0.0) return std::nullopt;
  return eta * d + (eta * cos_i - std::sqrt(k)) * n;
}

Vec3 mirror(const Vec3& d, const Vec3& n) { return d - 2.0 * glm::dot(d, n) * n; }

// Back onto the sphere: keeps a long chain of bounces from drifting off the surface.
Vec3 on_surface(const Sphere& s, const Vec3& p) {
  const Vec3 r = p - s.center;
  const double len = glm::length(r);
  return len > 0.0 ? s.center + (s.radius / len) * r : p;
}

std::optional<Ray> finite_ray(const Vec3& origin, const Vec3& dir) {
  const double len = glm::length(dir);
  if (!(len > 0.0) || !std::isfinite(len) || !finite(origin)) return std::nullopt;
  const Ray r{origin, dir / len};
  if (!finite(r.dir)) return std::nullopt;
  return r;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

std::optional<Ray> trace_sphere(const Sphere& sphere, double ior, bool reflect, const Ray& ray) {
  const double radius = sphere.radius;
  if (!(radius > 0.0) || !std::isfinite(radius) || !finite(sphere.center)) return std::nullopt;
  if (!reflect && (!(ior > 0.0) || !std::isfinite(ior))) return std::nullopt;
  const double dir_len = glm::length(ray.dir);
  if (!(dir_len > 0.0) || !std::isfinite(dir_len) || !finite(ray.origin)) return std::nullopt;
  const Vec3 u = ray.dir / dir_len;
  // The line's point nearest the centre, relative to the centre: the first intersection is
  // `sqrt(radius^2 - |h|^2)` before it along u, whatever the ray's parameter there. Measured
  // from the closest point (not from the origin) this keeps precision for origins far away.
  const Vec3 m = ray.origin - sphere.center;
  const Vec3 h = m - glm::dot(m, u) * u;
  const double half_chord_sq = radius * radius - glm::dot(h, h);
  // A miss, or a graze (the line touches the sphere at an angle of incidence within 1e-7 rad of
  // 90 degrees): nothing goes through.
  if (!(half_chord_sq > 1e-14 * radius * radius)) return std::nullopt;
  const double half_chord = std::sqrt(half_chord_sq);
  const Vec3 entry = on_surface(sphere, sphere.center + h - half_chord * u);
  const Vec3 n_entry = (entry - sphere.center) / radius;
  if (reflect) return finite_ray(entry, mirror(u, n_entry));

  const std::optional<Vec3> inside = refract(u, n_entry, 1.0 / ior);
  // Total internal reflection at the entry (an index below the outside's): the ray is reflected
  // back out at once.
  if (!inside) return finite_ray(entry, mirror(u, n_entry));
  Vec3 p = entry;
  Vec3 d = glm::normalize(*inside);
  for (int bounce = 0; bounce <= kMaxBounces; ++bounce) {
    // From a point on the sphere, going inward, the chord ends 2 (-(p - c) . d) further on.
    const double chord = -2.0 * glm::dot(p - sphere.center, d);
    if (!(chord > 0.0)) return std::nullopt;  // a graze inside: no way through
    p = on_surface(sphere, p + chord * d);
    const Vec3 n = (p - sphere.center) / radius;  // outward; the ray meets it from inside
    if (const std::optional<Vec3> out = refract(d, -n, ior)) return finite_ray(p, *out);
    d = glm::normalize(mirror(d, n));
  }
  return std::nullopt;  // still inside after the last bounce
}

void SphereTableOptions::check() const {
  if (!(sphere.radius > 0.0) || !std::isfinite(sphere.radius))
    throw Error("--radius must be > 0, got " + number(sphere.radius));
  if (!finite(sphere.center)) throw Error("--center must be finite");
  if (!(ior > 0.0) || !std::isfinite(ior)) throw Error("--ior must be > 0, got " + number(ior));
  auto res_ok = [](int n) { return n >= 2 && n <= 4096; };
  if (!res_ok(position_resolution) || !res_ok(slope_resolution))
    throw Error("--resolution must be within [2, 4096] on each axis, got " +
                std::to_string(position_resolution) + "," + std::to_string(slope_resolution));
  const double nodes =
      double(position_resolution) * position_resolution * slope_resolution * slope_resolution;
  const double bytes = nodes * kRayTableFloatsPerNode * sizeof(float);  // < 2^50: exact
  if (bytes > kMaxRayTableBytes)
    throw Error("--resolution " + std::to_string(position_resolution) + "," +
                std::to_string(slope_resolution) + " makes a table of " +
                gib_text(uint64_t(bytes)) + ", more than the " + gib_text(kMaxRayTableBytes) +
                " allowed");
  if (!(max_angle_deg > 0.0 && max_angle_deg <= 80.0))
    throw Error("--max-angle must be within (0, 80] degrees, got " + number(max_angle_deg));
  if (!finite(toward)) throw Error("--toward must be finite");
  const Vec3 z = toward - sphere.center;
  if (!(glm::length(z) > 1e-12 * std::max(1.0, glm::length(sphere.center))))
    throw Error(
        "--toward must differ from the centre (the table's z axis points from the "
        "centre toward it)");
}

RayTable build_sphere_table(const SphereTableOptions& options,
                            const std::function<void(size_t, size_t)>& progress) {
  options.check();
  RayTable t;
  t.version = kRayTableVersion;
  t.kind = options.reflect ? RayTableKind::Reflection : RayTableKind::Refraction;
  t.center = options.sphere.center;
  t.axis_z = glm::normalize(options.toward - options.sphere.center);
  // World x made orthogonal to z; world y where z is too close to x for that to be stable.
  Vec3 ref(1.0, 0.0, 0.0);
  if (std::abs(t.axis_z.x) > 0.9) ref = Vec3(0.0, 1.0, 0.0);
  t.axis_x = glm::normalize(ref - glm::dot(ref, t.axis_z) * t.axis_z);
  t.axis_y = glm::cross(t.axis_z, t.axis_x);
  t.max_slope = std::tan(options.max_angle_deg * kPi / 180.0);
  // The warped impact point: the silhouette at radius R in (q1, q2), covered with two cells to
  // spare (at least 4% of R) so that the signed distance has nodes outside it to cut at.
  t.half_width =
      options.sphere.radius * (1.0 + std::max(0.04, 4.0 / double(options.position_resolution - 1)));
  t.nx = t.ny = options.position_resolution;
  t.nsx = t.nsy = options.slope_resolution;
  t.sphere = options.sphere;
  t.ior = options.ior;
  t.nodes.assign(t.node_count() * kRayTableFloatsPerNode, 0.0f);

  const size_t total = t.node_count();
  const size_t per_row = size_t(t.nsx) * size_t(t.nsy);
  size_t done = 0;
  std::mutex progress_mutex;
  // One item per (i, j): the nsx * nsy nodes of one impact point.
  parallel_for(0, size_t(t.nx) * size_t(t.ny), [&](size_t ij) {
    const int i = int(ij / size_t(t.ny)), j = int(ij % size_t(t.ny));
    for (int l = 0; l < t.nsy; ++l)
      for (int k = 0; k < t.nsx; ++k) {
        float* node = &t.nodes[t.node_offset(i, j, k, l)];
        // The node's line in the table frame: its impact point h (b from the centre) and unit
        // direction u, and u's own frame.
        const double q1 = t.half_width * (2.0 * i / (t.nx - 1) - 1.0);
        const double q2 = t.half_width * (2.0 * j / (t.ny - 1) - 1.0);
        const double sx = t.max_slope * (2.0 * k / (t.nsx - 1) - 1.0);
        const double sy = t.max_slope * (2.0 * l / (t.nsy - 1) - 1.0);
        const Vec3 u = glm::normalize(Vec3(sx, sy, -1.0));
        Vec3 e1, e2;
        RayTable::line_frame(u, &e1, &e2);
        const double q = std::hypot(q1, q2), radius = t.sphere.radius;
        const double b = q < radius ? radius * std::sin(q / radius * (kPi / 2.0)) : q;
        const Vec3 h = q > 0.0 ? (q1 * e1 + q2 * e2) * (b / q) : Vec3(0.0);
        const auto world = [&](const Vec3& v) {
          return t.center + v.x * t.axis_x + v.y * t.axis_y + v.z * t.axis_z;
        };
        const Vec3 world_u = u.x * t.axis_x + u.y * t.axis_y + u.z * t.axis_z;
        node[7] = float((radius - q) / radius);
        std::optional<Ray> out =
            trace_sphere(t.sphere, t.ior, options.reflect, Ray{world(h), world_u});
        node[3] = out ? 1.0f : 0.0f;
        if (!out && b > 0.0) {
          // A miss: the same line moved in to just inside the rim, where it meets the sphere at
          // a grazing angle: what the rays approaching the silhouette from inside tend to.
          out = trace_sphere(t.sphere, t.ior, options.reflect,
                             Ray{world(h * (radius * (1.0 - kRimInset) / b)), world_u});
        }
        if (!out) out = Ray{world(h), world_u};  // nothing at all: the line unbent
        // In the incoming line's frame (e1, e2, u).
        const Vec3 p = out->origin - t.center;
        const Vec3 nearest_w = p - glm::dot(p, out->dir) * out->dir;
        const Vec3 nearest(glm::dot(nearest_w, t.axis_x), glm::dot(nearest_w, t.axis_y),
                           glm::dot(nearest_w, t.axis_z));
        const Vec3 d =
            glm::normalize(Vec3(glm::dot(out->dir, t.axis_x), glm::dot(out->dir, t.axis_y),
                                glm::dot(out->dir, t.axis_z)));
        // The point relative to the incoming line's own impact point (the lookup adds the
        // query's exactly back): an unbent line stores 0.
        node[0] = float(glm::dot(nearest, e1) - glm::dot(h, e1));
        node[1] = float(glm::dot(nearest, e2) - glm::dot(h, e2));
        node[2] = float(glm::dot(nearest, u));
        node[4] = float(glm::dot(d, e1));
        node[5] = float(glm::dot(d, e2));
        node[6] = float(glm::dot(d, u));
      }
    if (progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      done += per_row;
      progress(done, total);
    }
  });
  return t;
}

}  // namespace lf
