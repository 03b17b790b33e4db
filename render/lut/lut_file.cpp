// The .lut file (include/lf/raytable.hpp): a 200-byte little-endian header and the nodes' floats,
// written atomically and read back with every field checked.
#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "files.hpp"
#include "lf/error.hpp"
#include "lf/raytable.hpp"

namespace lf {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[8] = {'l', 'f', 'e', 'd', 'l', 'u', 't', '\n'};
constexpr int kMaxResolution = 4096;

// Byte offsets of the header's fields.
constexpr size_t kOffVersion = 8, kOffKind = 12, kOffRes = 16, kOffFloats = 32, kOffReserved = 36,
                 kOffCenter = 40, kOffAxisX = 64, kOffAxisY = 88, kOffAxisZ = 112,
                 kOffHalfWidth = 136, kOffMaxSlope = 144, kOffSphere = 152, kOffRadius = 176,
                 kOffIor = 184, kOffPayload = 192;

void put_u32(uint8_t* p, uint32_t v) {
  for (int b = 0; b < 4; ++b) p[b] = uint8_t(v >> (8 * b));
}
void put_u64(uint8_t* p, uint64_t v) {
  for (int b = 0; b < 8; ++b) p[b] = uint8_t(v >> (8 * b));
}
void put_f64(uint8_t* p, double v) { put_u64(p, std::bit_cast<uint64_t>(v)); }
void put_vec(uint8_t* p, const Vec3& v) {
  put_f64(p, v.x);
  put_f64(p + 8, v.y);
  put_f64(p + 16, v.z);
}
uint32_t get_u32(const uint8_t* p) {
  uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= uint32_t(p[b]) << (8 * b);
  return v;
}
uint64_t get_u64(const uint8_t* p) {
  uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= uint64_t(p[b]) << (8 * b);
  return v;
}
double get_f64(const uint8_t* p) { return std::bit_cast<double>(get_u64(p)); }
Vec3 get_vec(const uint8_t* p) { return Vec3(get_f64(p), get_f64(p + 8), get_f64(p + 16)); }

std::string exact_number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The checks of the header's numbers that the writer and the reader share: `fail` gets the
// field's name and byte offset and what is wrong.
template <typename Fail>
void check_fields(const RayTable& t, Fail fail) {
  const int res[4] = {t.nx, t.ny, t.nsx, t.nsy};
  const char* res_names[4] = {"nx", "ny", "nsx", "nsy"};
  for (int a = 0; a < 4; ++a)
    if (res[a] < 2 || res[a] > kMaxResolution)
      fail(res_names[a], kOffRes + 4 * size_t(a),
           "is " + std::to_string(res[a]) + ", expected 2 .. 4096");
  struct NamedVec {
    const char* name;
    size_t offset;
    Vec3 v;
  };
  const NamedVec vecs[5] = {{"centre", kOffCenter, t.center},
                            {"x axis", kOffAxisX, t.axis_x},
                            {"y axis", kOffAxisY, t.axis_y},
                            {"z axis", kOffAxisZ, t.axis_z},
                            {"sphere centre", kOffSphere, t.sphere.center}};
  for (const NamedVec& nv : vecs)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(nv.v[c]))
        fail(nv.name, nv.offset + 8 * size_t(c), "is " + exact_number(nv.v[c]) + ", not finite");
  const struct {
    const char* name;
    size_t offset;
    double v;
  } scalars[4] = {{"half_width", kOffHalfWidth, t.half_width},
                  {"max_slope", kOffMaxSlope, t.max_slope},
                  {"sphere radius", kOffRadius, t.sphere.radius},
                  {"index of refraction", kOffIor, t.ior}};
  for (const auto& s : scalars) {
    if (!std::isfinite(s.v)) fail(s.name, s.offset, "is " + exact_number(s.v) + ", not finite");
    if (!(s.v > 0.0)) fail(s.name, s.offset, "is " + exact_number(s.v) + ", expected > 0");
  }
  // Orthonormal and right-handed, to 1e-9.
  const Vec3* axes[3] = {&t.axis_x, &t.axis_y, &t.axis_z};
  const char* axis_names[3] = {"x axis", "y axis", "z axis"};
  const size_t axis_offsets[3] = {kOffAxisX, kOffAxisY, kOffAxisZ};
  for (int a = 0; a < 3; ++a) {
    const double len = glm::length(*axes[a]);
    if (!(std::abs(len - 1.0) <= 1e-9))
      fail(axis_names[a], axis_offsets[a],
           "has length " + exact_number(len) + ", expected a unit vector (to 1e-9)");
    for (int b = a + 1; b < 3; ++b) {
      const double d = glm::dot(*axes[a], *axes[b]);
      if (!(std::abs(d) <= 1e-9))
        fail(axis_names[b], axis_offsets[b],
             std::string("is not orthogonal to the ") + axis_names[a] + " (dot product " +
                 exact_number(d) + ")");
    }
  }
  const double handed = glm::dot(glm::cross(t.axis_x, t.axis_y), t.axis_z);
  if (!(std::abs(handed - 1.0) <= 1e-9))
    fail("z axis", kOffAxisZ,
         "is not x cross y (the axes must be right-handed; (x cross y) . z = " +
             exact_number(handed) + ")");
}

[[noreturn]] void field_error(const fs::path& file, const std::string& field, size_t offset,
                              const std::string& what) {
  throw Error(file.string() + ": header field " + field + " (byte " + std::to_string(offset) +
              ") " + what);
}

}  // namespace

void write_ray_table(const fs::path& file, const RayTable& table) {
  check_fields(table, [&](const std::string& field, size_t offset, const std::string& what) {
    throw Error(file.string() + ": cannot write the table: " + field + " (header byte " +
                std::to_string(offset) + ") " + what);
  });
  if (table.nodes.size() != table.node_count() * kRayTableFloatsPerNode)
    throw Error(file.string() + ": cannot write the table: it holds " +
                std::to_string(table.nodes.size()) + " floats, expected " +
                std::to_string(table.node_count() * kRayTableFloatsPerNode) + " (8 per node)");

  uint8_t header[kRayTableHeaderBytes] = {};
  std::memcpy(header, kMagic, sizeof kMagic);
  put_u32(header + kOffVersion, table.version);
  put_u32(header + kOffKind, uint32_t(table.kind));
  put_u32(header + kOffRes, uint32_t(table.nx));
  put_u32(header + kOffRes + 4, uint32_t(table.ny));
  put_u32(header + kOffRes + 8, uint32_t(table.nsx));
  put_u32(header + kOffRes + 12, uint32_t(table.nsy));
  put_u32(header + kOffFloats, uint32_t(kRayTableFloatsPerNode));
  put_u32(header + kOffReserved, 0);
  put_vec(header + kOffCenter, table.center);
  put_vec(header + kOffAxisX, table.axis_x);
  put_vec(header + kOffAxisY, table.axis_y);
  put_vec(header + kOffAxisZ, table.axis_z);
  put_f64(header + kOffHalfWidth, table.half_width);
  put_f64(header + kOffMaxSlope, table.max_slope);
  put_vec(header + kOffSphere, table.sphere.center);
  put_f64(header + kOffRadius, table.sphere.radius);
  put_f64(header + kOffIor, table.ior);
  put_u64(header + kOffPayload, uint64_t(table.payload_bytes()));

  detail::remove_stale_temporaries(file);
  const fs::path tmp = detail::temp_sibling(file, /*keep_extension=*/false);
  auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    std::error_code ignored;
    fs::remove(tmp, ignored);
    return Error(file.string() + ": cannot " + what + ": " + why);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw fail("create");
  auto write_all = [&](const void* data, size_t size) {
    const auto* p = static_cast<const uint8_t*>(data);
    while (size > 0) {
      const ssize_t n = ::write(fd, p, size);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        ::close(fd);
        throw fail("write");
      }
      p += n;
      size -= size_t(n);
    }
  };
  write_all(header, sizeof header);
  if constexpr (std::endian::native == std::endian::little) {
    write_all(table.nodes.data(), table.payload_bytes());
  } else {
    std::vector<uint8_t> chunk;
    for (size_t at = 0; at < table.nodes.size();) {
      const size_t n = std::min<size_t>(table.nodes.size() - at, 1 << 16);
      chunk.resize(4 * n);
      for (size_t f = 0; f < n; ++f)
        put_u32(&chunk[4 * f], std::bit_cast<uint32_t>(table.nodes[at + f]));
      write_all(chunk.data(), chunk.size());
      at += n;
    }
  }
  // fsync before the rename: after a crash the name holds the old table or the whole new one.
  if (::fsync(fd) != 0) {
    ::close(fd);
    throw fail("write");
  }
  if (::close(fd) != 0) throw fail("write");
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw Error(file.string() + ": cannot write: " + ec.message());
  }
}

RayTable read_ray_table(const fs::path& file, bool header_only) {
  std::error_code ec;
  const uintmax_t file_size = fs::file_size(file, ec);
  if (ec) throw Error(file.string() + ": cannot read the ray table: " + ec.message());
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open the ray table");
  if (file_size < kRayTableHeaderBytes)
    throw Error(file.string() + ": truncated: the file is " + std::to_string(file_size) +
                " bytes, shorter than the " + std::to_string(kRayTableHeaderBytes) +
                "-byte header of a .lut file");
  uint8_t h[kRayTableHeaderBytes];
  if (!in.read(reinterpret_cast<char*>(h), sizeof h))
    throw Error(file.string() + ": cannot read the 200-byte header");
  if (std::memcmp(h, kMagic, sizeof kMagic) != 0)
    throw Error(file.string() + ": not a ray table: bad magic at byte 0 (expected \"lfedlut\\n\")");
  auto fail = [&](const std::string& field, size_t offset, const std::string& what) {
    field_error(file, field, offset, what);
  };
  RayTable t;
  t.version = get_u32(h + kOffVersion);
  if (t.version != 1 && t.version != 2)
    fail("version", kOffVersion, "is " + std::to_string(t.version) + ", expected 1 or 2");
  const uint32_t kind = get_u32(h + kOffKind);
  if (kind > 1)
    fail("kind", kOffKind,
         "is " + std::to_string(kind) + ", expected 0 (refraction) or 1 (reflection)");
  t.kind = RayTableKind(kind);
  int* res[4] = {&t.nx, &t.ny, &t.nsx, &t.nsy};
  const char* res_names[4] = {"nx", "ny", "nsx", "nsy"};
  for (int a = 0; a < 4; ++a) {
    const uint32_t v = get_u32(h + kOffRes + 4 * size_t(a));
    if (v < 2 || v > uint32_t(kMaxResolution))
      fail(res_names[a], kOffRes + 4 * size_t(a),
           "is " + std::to_string(v) + ", expected 2 .. 4096");
    *res[a] = int(v);
  }
  if (const uint32_t v = get_u32(h + kOffFloats); v != uint32_t(kRayTableFloatsPerNode))
    fail("floats per node", kOffFloats, "is " + std::to_string(v) + ", expected 8");
  if (const uint32_t v = get_u32(h + kOffReserved); v != 0)
    fail("reserved", kOffReserved, "is " + std::to_string(v) + ", expected 0");
  t.center = get_vec(h + kOffCenter);
  t.axis_x = get_vec(h + kOffAxisX);
  t.axis_y = get_vec(h + kOffAxisY);
  t.axis_z = get_vec(h + kOffAxisZ);
  t.half_width = get_f64(h + kOffHalfWidth);
  t.max_slope = get_f64(h + kOffMaxSlope);
  t.sphere.center = get_vec(h + kOffSphere);
  t.sphere.radius = get_f64(h + kOffRadius);
  t.ior = get_f64(h + kOffIor);
  check_fields(t, fail);
  const uint64_t payload = get_u64(h + kOffPayload);
  if (payload != uint64_t(t.payload_bytes()))
    fail("payload bytes", kOffPayload,
         "is " + std::to_string(payload) + ", expected 32 x " + std::to_string(t.nx) + " x " +
             std::to_string(t.ny) + " x " + std::to_string(t.nsx) + " x " + std::to_string(t.nsy) +
             " = " + std::to_string(t.payload_bytes()));
  if (file_size - kRayTableHeaderBytes != payload)
    throw Error(file.string() + ": the payload is " +
                std::to_string(file_size - kRayTableHeaderBytes) + " bytes but the header says " +
                std::to_string(payload) +
                (file_size - kRayTableHeaderBytes < payload ? " (the file is truncated)"
                                                            : " (extra bytes after the nodes)"));
  if (header_only) return t;

  t.nodes.resize(t.node_count() * kRayTableFloatsPerNode);
  if (!in.read(reinterpret_cast<char*>(t.nodes.data()), std::streamsize(payload)))
    throw Error(file.string() + ": cannot read the " + std::to_string(payload) +
                " bytes of nodes after the header");
  if constexpr (std::endian::native != std::endian::little) {
    for (float& f : t.nodes) {
      uint8_t b[4];
      std::memcpy(b, &f, 4);
      f = std::bit_cast<float>(get_u32(b));
    }
  }
  // Every node: finite floats, a flag of 0 or 1, a unit direction; version 1: a miss all zeros,
  // the eighth float 0; version 2: the signed distance at most 1, above 0 where the node hits.
  const size_t nodes = t.node_count();
  for (size_t n = 0; n < nodes; ++n) {
    const float* v = &t.nodes[n * kRayTableFloatsPerNode];
    const size_t k = n % size_t(t.nsx), l = (n / size_t(t.nsx)) % size_t(t.nsy);
    const size_t j = (n / (size_t(t.nsx) * size_t(t.nsy))) % size_t(t.ny);
    const size_t i = n / (size_t(t.nsx) * size_t(t.nsy) * size_t(t.ny));
    auto node_fail = [&](int f, const std::string& what) {
      throw Error(file.string() + ": node (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                  std::to_string(k) + ", " + std::to_string(l) + ") at byte " +
                  std::to_string(kRayTableHeaderBytes + 4 * (n * kRayTableFloatsPerNode + f)) +
                  ": " + what);
    };
    for (int f = 0; f < kRayTableFloatsPerNode; ++f)
      if (!std::isfinite(v[f]))
        node_fail(f, "float " + std::to_string(f) + " is " + exact_number(v[f]) + ", not finite");
    if (v[3] != 0.0f && v[3] != 1.0f)
      node_fail(3, "the hit flag is " + exact_number(v[3]) + ", expected 0 or 1");
    const bool miss_v1 = t.version == 1 && v[3] == 0.0f;
    if (t.version == 1 && v[7] != 0.0f)
      node_fail(7, "float 7 is " + exact_number(v[7]) + ", expected 0 in a version 1 table");
    if (t.version == 2 && !(v[7] <= 1.0f))
      node_fail(7, "the signed distance is " + exact_number(v[7]) + ", more than 1");
    if (t.version == 2 && v[3] == 1.0f && !(v[7] > 0.0f))
      node_fail(
          7, "the signed distance of a hit node is " + exact_number(v[7]) + ", expected above 0");
    if (miss_v1) {
      for (int f = 0; f < kRayTableFloatsPerNode; ++f)
        if (v[f] != 0.0f)
          node_fail(f, "a miss node (flag 0) must be all zeros, but float " + std::to_string(f) +
                           " is " + exact_number(v[f]));
    } else {
      const double len = std::sqrt(double(v[4]) * v[4] + double(v[5]) * v[5] + double(v[6]) * v[6]);
      if (!(std::abs(len - 1.0) <= 1e-3))
        node_fail(4, "the direction has length " + exact_number(len) + ", expected a unit vector");
    }
  }
  return t;
}

}  // namespace lf
