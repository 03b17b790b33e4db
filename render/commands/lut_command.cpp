// `lfedit lut sphere`: parse options, build the table with lf_lut, write it, report. No algorithm
// lives here.
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "args.hpp"
#include "lf/error.hpp"
#include "lf/raytable.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"
#include "render_commands.hpp"

namespace lf {

namespace {

// "X,Y,Z": three finite numbers.
Vec3 parse_vec3(const std::string& text, const std::string& option) {
  Vec3 v(0.0);
  size_t start = 0;
  for (int c = 0; c < 3; ++c) {
    const size_t comma = text.find(',', start);
    if ((c < 2) != (comma != std::string::npos))
      throw Error(option + ": expected X,Y,Z (three numbers separated by commas), got '" + text +
                  "'");
    const std::string part = text.substr(start, c < 2 ? comma - start : std::string::npos);
    v[c] = parse_number(part, option);
    start = comma + 1;
  }
  return v;
}

void check_lut_output(const std::filesystem::path& out, bool force) {
  if (out.extension() != ".lut")
    throw Error("-o " + out.string() + ": a ray table is written as FILE.lut");
  const auto parent = out.parent_path();
  std::error_code ec;
  if (!parent.empty() && std::filesystem::exists(parent, ec) &&
      !std::filesystem::is_directory(parent, ec))
    throw Error("-o " + out.string() + ": " + parent.string() + " is a file, not a folder");
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw Error("-o " + out.string() + ": the folder " + parent.string() + " does not exist");
  if (std::filesystem::is_directory(out, ec))
    throw Error("-o " + out.string() + ": is a folder; -o names the table file to write");
  // A table can take minutes to trace (4096^2 positions): an existing one is replaced only
  // with --force, refused before any work.
  if (!force && std::filesystem::exists(std::filesystem::symlink_status(out, ec)))
    throw Error(out.string() + " exists; --force replaces it");
}

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s << std::setprecision(6) << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

}  // namespace

const char* const kLutUsageText =
    "usage: lfedit lut sphere --center X,Y,Z --radius R --ior N [--reflect]\n"
    "                         [--resolution N | --resolution NPOS,NSLOPE] [--max-angle DEG]\n"
    "                         [--toward X,Y,Z] -o FILE.lut [--force] [--quiet]\n"
    "  traces a 4D ray-to-ray table through an analytic sphere for the language's lut(\"FILE\")\n"
    "  warp: each incoming ray (indexed by where it crosses two planes facing --toward) maps to\n"
    "  the ray that leaves the sphere. The format: include/lf/raytable.hpp.\n"
    "  --center X,Y,Z     the sphere's centre (metres)\n"
    "  --radius R         its radius (> 0)\n"
    "  --ior N            its index of refraction (> 0; not needed with --reflect)\n"
    "  --reflect          a mirror sphere: the ray reflected at the first surface\n"
    "  --resolution N     nodes per axis, positions and slopes alike (2 .. 4096; default 96,10);\n"
    "                     NPOS,NSLOPE sets them apart\n"
    "  --max-angle DEG    rays up to this angle from the table's axis on each axis are covered\n"
    "                     (0 < DEG <= 80; default 30)\n"
    "  --toward X,Y,Z     the viewer: the table's z axis points from the centre toward it\n"
    "                     (default the origin, the canonical pinhole's eye)\n"
    "  -o FILE.lut        the table, written atomically\n"
    "  --force            replace an existing FILE.lut (refused without it)\n";

int run_lut(const std::vector<std::string>& argv) {
  const Args args(
      argv, {"--center", "--radius", "--ior", "--resolution", "--max-angle", "--toward", "-o"},
      {"--reflect", "--force"});
  const std::string& what = args.need(0, "what to build the table of (sphere)");
  if (what != "sphere") throw Error("lut: unknown table '" + what + "'; available: sphere");
  if (args.positional().size() > 1)
    throw Error("lut sphere: unexpected argument '" + args.positional()[1] + "'");
  SphereTableOptions o;
  o.reflect = args.flag("--reflect");
  o.sphere.center = parse_vec3(args.need_value("--center"), "--center");
  o.sphere.radius = parse_number(args.need_value("--radius"), "--radius");
  // A mirror does not need an index; the table records 1 then.
  if (const auto ior = args.value("--ior"))
    o.ior = parse_number(*ior, "--ior");
  else if (o.reflect)
    o.ior = 1.0;
  else
    throw Error("missing --ior N (the sphere's index of refraction; --reflect for a mirror)");
  if (const auto r = args.value("--resolution")) {
    const size_t comma = r->find(',');
    if (comma == std::string::npos) {
      o.position_resolution = o.slope_resolution = parse_int(*r, "--resolution");
    } else {
      o.position_resolution = parse_int(r->substr(0, comma), "--resolution");
      o.slope_resolution = parse_int(r->substr(comma + 1), "--resolution");
    }
  } else {
    o.position_resolution = kDefaultLutPositionResolution;
    o.slope_resolution = kDefaultLutSlopeResolution;
  }
  if (const auto a = args.value("--max-angle")) o.max_angle_deg = parse_number(*a, "--max-angle");
  if (const auto t = args.value("--toward")) o.toward = parse_vec3(*t, "--toward");
  const std::string out = args.need_value("-o");
  check_lut_output(out, args.flag("--force"));
  o.check();  // before any work: a bad option writes nothing
  // Within the format's limit but maybe not within this machine: the table is built in memory.
  const uint64_t table_bytes = uint64_t(o.position_resolution) * o.position_resolution *
                               o.slope_resolution * o.slope_resolution * kRayTableFloatsPerNode *
                               sizeof(float);
  check_memory("--resolution " + std::to_string(o.position_resolution) + "," +
                   std::to_string(o.slope_resolution),
               table_bytes, "the ray table, built in memory", "use a lower --resolution");

  const bool quiet = args.flag("--quiet");
  const auto t0 = std::chrono::steady_clock::now();
  const size_t total = size_t(o.position_resolution) * o.position_resolution * o.slope_resolution *
                       o.slope_resolution;
  Progress progress("nodes", total, quiet);
  size_t shown = 0;
  // build_sphere_table calls back under its own lock, with the count growing.
  const RayTable table = build_sphere_table(o, [&](size_t done, size_t) {
    progress.advance(done - shown);
    shown = done;
  });
  progress.finish();
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_ray_table(out, table);
  if (quiet) return 0;

  size_t hits = 0;
  for (size_t n = 0; n < table.node_count(); ++n)
    hits += table.nodes[n * kRayTableFloatsPerNode + 3] != 0.0f;
  const double bytes = double(kRayTableHeaderBytes + table.payload_bytes());
  std::ostringstream s;
  s << std::setprecision(6);
  s << "wrote " << out << ": ";
  if (o.reflect)
    s << "reflection";
  else
    s << "refraction (index " << o.ior << ")";
  s << " through the sphere at " << vec_text(o.sphere.center) << ", radius " << o.sphere.radius
    << "\n";
  s << "  frame: z = " << vec_text(table.axis_z) << " (x = " << vec_text(table.axis_x)
    << ", y = " << vec_text(table.axis_y) << "); slopes within +-" << table.max_slope << " ("
    << o.max_angle_deg << " degrees)\n";
  s << "  positions: the line's impact point in its own frame, radius warped uniform in the "
       "angle of incidence, within +-"
    << table.half_width << " m\n";
  s << "  resolution: " << table.nx << " x " << table.ny << " positions, " << table.nsx << " x "
    << table.nsy << " slopes = " << table.node_count() << " nodes (on the GPU: " << table.nx
    << " layers of " << 2 * table.nsx << "x" << table.ny * table.nsy << " RGBA32F texels)\n";
  s << "  file: " << std::fixed << std::setprecision(2) << bytes / 1e6 << " MB; hits "
    << std::setprecision(1) << 100.0 * double(hits) / double(table.node_count())
    << "% of the nodes; built in " << std::setprecision(2) << build_s << " s on " << worker_count()
    << " threads\n";
  std::cout << s.str() << std::flush;
  return 0;
}

}  // namespace lf
