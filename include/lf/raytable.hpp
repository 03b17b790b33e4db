// 4D ray-to-ray tables: what the language's lut("file") warp reads (refraction and reflection
// through an analytic sphere, after the paper's section 5.3).
//
// A table maps an incoming ray to the ray that leaves an optical object, sampled on a 4D grid
// and read with quadrilinear interpolation. Its frame is a centre c and an orthonormal,
// right-handed basis (x, y, z) with z pointing toward the viewer: the rays a table covers travel
// along -z. An incoming ray is indexed by two planes:
//   plane A, the position plane through c with normal z: the ray's line crosses it at
//            c + px x + py y, with |px|, |py| <= half_width;
//   plane B, the parallel plane one metre further along -z, its coordinates measured from the
//            point below the ray's point on A: the ray's direction is sx x + sy y - z, with
//            |sx|, |sy| <= max_slope.
// A ray whose direction does not point along -z, or that falls outside either square, is outside
// the table and reads as a miss.
//
// Grid node (i, j, k, l) — i < nx, j < ny along px, py; k < nsx, l < nsy along sx, sy — sits at
//   px = half_width * (2 i / (nx - 1) - 1), py likewise with j and ny,
//   sx = max_slope * (2 k / (nsx - 1) - 1), sy likewise with l and nsy,
// and holds eight floats: the point of the outgoing ray nearest c, minus c, in the table frame
// (3); a hit flag, 1 where the object sends the ray on and 0 where the ray misses it (a miss
// node is all zeros); the outgoing ray's unit direction in the table frame (3); and 0. Nodes
// are stored with k fastest, then l, j, i: node (i, j, k, l) starts at float
// 8 * (((i * ny + j) * nsy + l) * nsx + k). On the GPU that is an RGBA32F 2D array texture of
// nx layers, each 2 nsx texels wide (point+flag, direction+0) and ny * nsy rows.
//
// Lookup blends only the nodes that hit: the weights of the 16 surrounding nodes that hit are
// renormalized, and a ray whose hit weight is below one half is a miss. So near the silhouette
// a ray is never mixed with a miss node's zeros into a ray that points nowhere.
//
// The file (`.lut`) is little-endian: a 200-byte header, then the nodes' floats.
//   0   8  magic "lfedlut\n"
//   8   4  u32 version, 1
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
inline constexpr size_t kRayTableHeaderBytes = 200;
// The largest payload SphereTableOptions::check() accepts (--resolution), 4 GiB: 4096 x 4096
// positions at 2 x 2 slopes is 2 GiB, 128^4 nodes is 8.6 GB and refused.
inline constexpr size_t kMaxRayTableBytes = size_t(1) << 32;

struct RayTable {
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
  // The world-space ray of grid node (i, j, k, l): through its point on plane A, direction
  // sx x + sy y - z (not normalized).
  Ray node_ray(int i, int j, int k, int l) const;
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
inline constexpr int kDefaultLutSlopeResolution = 10;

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
