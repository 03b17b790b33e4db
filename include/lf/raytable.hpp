// 4D ray-to-ray tables: what the language's lut("file") warp reads (refraction and reflection
// through an analytic sphere, after the paper's section 5.3).
//
// A table maps an incoming ray to the ray that leaves an optical object, sampled on a 4D grid
// and read with quadrilinear interpolation. Its frame is a centre c and an orthonormal,
// right-handed basis (x, y, z) with z pointing toward the viewer: the rays a table covers travel
// along -z. Two layouts:
//
// Version 2 (what build_sphere_table writes). An incoming line of unit direction u (u . z < 0)
// is indexed by its slopes and by where it passes the centre, in its own frame:
//   slopes  (sx, sy) = (u . x, u . y) / -(u . z), |sx|, |sy| <= max_slope;
//   frame   e1 = x − (x . u) u normalized, e2 = u × e1 (with u, right-handed);
//   impact  h, the line's point nearest c, minus c, and b = |h| (the impact parameter);
//   radius  q = w(b), with w(b) = R (2 / pi) asin(b / R) up to R = the sphere's radius (in the
//           header) and w(b) = b beyond: uniform in the angle of incidence inside the
//           silhouette, where the outgoing ray changes fastest near the rim;
//   position (q1, q2) = (q / b) (h . e1, h . e2), |q1|, |q2| <= half_width (0, 0 when b = 0).
// Node (i, j, k, l) sits at q1 = half_width (2 i / (nx − 1) − 1), q2 likewise with j and ny,
// sx = max_slope (2 k / (nsx − 1) − 1), sy likewise with l and nsy, and holds eight floats in
// the incoming line's frame (e1, e2, u): the outgoing line's point nearest c, minus c, minus h
// (3; 0 for a line the object leaves as it is); a
// hit flag, 1 where the object sends the node's line on, 0 where it misses; the outgoing unit
// direction (3); and the signed distance (R − q) / R, positive inside the silhouette. A miss
// node holds what the object sends on along the same line moved in to just inside the rim (h
// scaled to R (1 − 1e-6)), so the rays vary smoothly across the silhouette. The lookup blends
// all 16 surrounding nodes quadrilinearly and cuts at the silhouette: the ray misses where the
// blended signed distance is 0 or less (a round, sharp outline whatever the grid). Outgoing
// rays in the incoming line's own frame make a sphere's table the same at every slope.
//
// Version 1 (still read): the line is indexed where it crosses plane A, the plane through c
// with normal z (c + px x + py y, |px|, |py| <= half_width), and by its slopes (direction
// sx x + sy y − z); node (i, j, k, l) at px = half_width (2 i / (nx − 1) − 1), ... holds the
// outgoing point and direction in the table frame, the flag, and 0; a miss node is all zeros.
// Only the nodes that hit are blended, their weights renormalized, and a ray whose hit weight
// is below one half is a miss.
//
// Both: nodes are stored with k fastest, then l, j, i: node (i, j, k, l) starts at float
// 8 * (((i * ny + j) * nsy + l) * nsx + k). On the GPU that is an RGBA32F 2D array texture of
// nx layers, each 2 nsx texels wide (point+flag, direction+distance) and ny * nsy rows. A ray
// outside the table's ranges reads as a miss.
//
// The file (`.lut`) is little-endian: a 200-byte header, then the nodes' floats.
//   0   8  magic "lfedlut\n"
//   8   4  u32 version, 2 (1 is read too)
//   12  4  u32 kind: 0 refraction, 1 reflection
//   16  16 u32 nx, ny, nsx, nsy (each 2 .. 4096)
//   32  4  u32 floats per node, 8
//   36  4  u32 reserved, 0
//   40  96 f64 centre, x, y, z axes (3 each)
//   136 16 f64 half_width, max_slope (> 0)
//   152 40 f64 the sphere the table was traced through: centre (3), radius, index of refraction
//   192 8  u64 payload bytes: 32 * nx * ny * nsx * nsy, and exactly what follows the header
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "lf/geometry.hpp"

namespace lf {

enum class RayTableKind { Refraction = 0, Reflection = 1 };

struct Sphere {
  Vec3 center{0.0};
  double radius = 1.0;
};

inline constexpr int kRayTableFloatsPerNode = 8;
inline constexpr uint32_t kRayTableVersion = 2;  // what build_sphere_table makes
inline constexpr size_t kRayTableHeaderBytes = 200;
// The largest payload SphereTableOptions::check() accepts (--resolution), 4 GiB: 4096 x 4096
// positions at 2 x 2 slopes is 2 GiB, 128^4 nodes is 8.6 GB and refused.
inline constexpr size_t kMaxRayTableBytes = size_t(1) << 32;

struct RayTable {
  uint32_t version = kRayTableVersion;  // 1: miss nodes all zeros, no signed distance
  RayTableKind kind = RayTableKind::Refraction;
  Vec3 center{0.0};
  Vec3 axis_x{1.0, 0.0, 0.0}, axis_y{0.0, 1.0, 0.0}, axis_z{0.0, 0.0, 1.0};
  double half_width = 1.0;
  double max_slope = 1.0;
  int nx = 2, ny = 2, nsx = 2, nsy = 2;
  Sphere sphere;             // provenance: what the table was traced through
  double ior = 1.0;          // provenance
  std::vector<float> nodes;  // kRayTableFloatsPerNode per node, in the order above; empty when
                             // only the header was read

  size_t node_count() const { return size_t(nx) * size_t(ny) * size_t(nsx) * size_t(nsy); }
  size_t payload_bytes() const { return node_count() * kRayTableFloatsPerNode * sizeof(float); }
  // The first float of node (i, j, k, l).
  size_t node_offset(int i, int j, int k, int l) const {
    return kRayTableFloatsPerNode *
           (((size_t(i) * size_t(ny) + size_t(j)) * size_t(nsy) + size_t(l)) * size_t(nsx) +
            size_t(k));
  }
  // The world-space line of grid node (i, j, k, l): version 2 through c + h with unit
  // direction u (the node's impact point and slopes), version 1 through its point on plane A
  // with direction sx x + sy y - z (not normalized).
  Ray node_ray(int i, int j, int k, int l) const;
  // Version 2: the incoming line's frame (e1, e2, u) in the table's frame for unit u.
  static void line_frame(const Vec3& u, Vec3* e1, Vec3* e2);
};

// Looks `ray` (world space) up in the table: on a hit, replaces it by the outgoing ray (world
// space, unit direction) and returns true; returns false (ray unchanged) when the ray is outside
// the table or the table says it misses. No NaN or Inf comes out.
bool sample_ray_table(const RayTable& table, Ray& ray);

// The exact outgoing line for one incoming line, traced through the sphere (no table): the ray
// refracted at the first surface it meets and again where it leaves (Snell's law, no Fresnel
// weights; a total internal reflection reflects and the trace goes on, up to 16 bounces), or
// with `reflect` the ray reflected at the first surface. The first surface is the first
// intersection of the whole oriented line (any parameter, as elsewhere in lfedit). Nothing when
// the line misses the sphere or only grazes it. The result's direction is a unit vector.
std::optional<Ray> trace_sphere(const Sphere& sphere, double ior, bool reflect, const Ray& ray);

// The default resolution (positions, slopes), chosen from `lfedit bench lut` (README, "Ray
// tables"): the position axes decide the silhouette, which dominates the error.
inline constexpr int kDefaultLutPositionResolution = 96;
inline constexpr int kDefaultLutSlopeResolution = 4;

struct SphereTableOptions {
  Sphere sphere;
  double ior = 1.5;
  bool reflect = false;
  Vec3 toward{0.0};             // the table's z axis points from the sphere's centre toward here
  double max_angle_deg = 30.0;  // rays up to this angle from -z (on each axis) are covered
  int position_resolution = kDefaultLutPositionResolution;  // nx = ny
  int slope_resolution = kDefaultLutSlopeResolution;        // nsx = nsy
  // Throws lf::Error naming the option (`--radius`, `--ior`, `--resolution`, ...) when bad.
  void check() const;
};

// Builds the table: its planes chosen so that every ray that meets the sphere within the angle
// is inside it, every node traced with trace_sphere. `progress`, when given, is called with the
// nodes done so far and the total.
RayTable build_sphere_table(const SphereTableOptions& options,
                            const std::function<void(size_t, size_t)>& progress = {});

// Writes atomically (a temporary file renamed over the target).
void write_ray_table(const std::filesystem::path& file, const RayTable& table);
// Reads and checks every field; with `header_only` the payload's size is checked against the
// file but not read. Throws lf::Error naming the file and the field or byte offset.
RayTable read_ray_table(const std::filesystem::path& file, bool header_only = false);

}  // namespace lf
