// Pruning: what a scene reads, worked out from its geometry before any texel is decoded.
//
// "Leave out what a given scene does not need": a light field the render expression does not
// refer to is never opened; one referred to only by cameras() has its manifest read but no view
// decoded; of the rest, only the views some ray of the render can reach are decoded, and an
// opaque light field never reads alpha. Views are found by following the projections: for each
// eye (every lens sample of every enclosing sum) and each light field the projected expression
// reaches through rigid transforms, the screen rectangle is projected from the eye onto the
// light field's UV plane; the cameras whose interpolation cells meet that footprint are the
// views needed. An eye on the UV plane reads one view at a camera position and four between
// cameras. A non-rigid warp (twist, blend, lut, to_light) bends rays unpredictably, so its light
// field needs every view. A to_light() receiver gives only its ST plane: its manifest is read, no
// view. A ray table is opened only when a lut() of the render expression names it.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "diagnostics.hpp"
#include "field_program.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"

namespace lf {

namespace {

using detail::Env;
using detail::EvalContext;
using ir::Node;
using ir::Op;

// Lens sample combinations (eyes) beyond which the footprint walk gives up and reads every view
// of the light fields concerned: a bound on analysis time for deeply nested sums.
constexpr long long kMaxEyes = 1 << 18;

void collect_loads(const Node& n, bool under_cameras, std::set<int>& views, std::set<int>& any) {
  if (n.op == Op::Load) {
    any.insert(n.lightfield_index());
    if (!under_cameras) views.insert(n.lightfield_index());
  }
  // cameras(L) reads L's camera positions, to_light(receiver: L) its ST plane: no view.
  bool cams = under_cameras || n.op == Op::LensCameras || n.op == Op::WarpToLight;
  for (const auto& k : n.kids) collect_loads(*k, cams, views, any);
}

// Light fields whose alpha some operator reads: an operand of a Porter-Duff operator that weighs
// by alpha, of composite() with an alpha factor on the other side, of a GLSL function (which may
// read anything), or under a multiplication (its alpha scales the other's). A light field that is
// only projected, summed, added or copied has its alpha passed through to the output and nothing
// else: for a BC3 light field, --explain says so.
//
// The facts of each operator say which of its operands' alpha it reads (ir::op_facts); a
// combiner that reads either operand's alpha marks both subtrees, as it always has.
void collect_alpha_readers(const Node& n, bool reading, std::set<int>& out) {
  if (n.op == Op::Load) {
    if (reading) out.insert(n.lightfield_index());
    return;
  }
  if (n.op == Op::WarpToLight) return;  // the receiver gives only its ST plane
  bool here = reading;
  if (n.is_combiner()) here = reading || ir::reads_alpha(n, 0) || ir::reads_alpha(n, 1);
  for (const auto& k : n.kids) collect_alpha_readers(*k, here, out);
}

// The tables the lut() warps of the tree read, each path once, in order of first use.
void collect_tables(const Node& n, std::vector<std::pair<std::string, SourceLoc>>& out) {
  if (n.op == Op::WarpLut) {
    bool seen = false;
    for (const auto& t : out) seen = seen || t.first == n.lut_path();
    if (!seen) out.emplace_back(n.lut_path(), n.loc);
  }
  for (const auto& k : n.kids) collect_tables(*k, out);
}

// The operators --explain lists (ir::OpFacts::listed), by name.
void collect_ops(const Node& n, std::set<std::string>& ops) {
  if (ir::op_facts(n.op).listed) ops.insert(ir::operator_name(n));
  for (const auto& k : n.kids) collect_ops(*k, ops);
}

// Sorted column positions (a, increasing) and row positions (b, decreasing) of a grid.
struct GridAxes {
  std::vector<double> col_a, row_b;
  explicit GridAxes(const LightFieldInfo& info) {
    for (int c = 0; c < info.cols; ++c) col_a.push_back(info.views[size_t(c)].a);
    for (int r = 0; r < info.rows; ++r) row_b.push_back(info.views[size_t(r) * info.cols].b);
  }
};

// The index range [lo, hi] of cameras along one axis whose interpolation reaches [x0, x1], for
// increasing positions p.
void axis_range(const std::vector<double>& p, double x0, double x1, int* lo, int* hi) {
  const double eps = 1e-9;
  int n = int(p.size());
  *lo = 0;
  for (int i = 0; i < n; ++i)
    if (p[size_t(i)] <= x0 + eps) *lo = i;
  *hi = n - 1;
  for (int i = n - 1; i >= 0; --i)
    if (p[size_t(i)] >= x1 - eps) *hi = i;
  if (*hi < *lo) std::swap(*lo, *hi);
}

class ViewFinder {
 public:
  ViewFinder(const EvalContext& cx, SceneNeeds& needs)
      : cx_(cx),
        needs_(needs),
        sets_(needs.lightfields.size()),
        all_(needs.lightfields.size(), false) {}

  void image(const Node& n, Env& env, long long eyes) {
    switch (n.op) {
      case Op::Project:
        return project(n, env);
      case Op::Sum: {
        auto lens = detail::eval_lens(cx_, n.lens(), env);
        long long total = eyes * (long long)lens.size();
        if (total > kMaxEyes) {
          all_views(n.body());
          return;
        }
        env.lens.push_back(Vec3(0.0));
        for (const auto& s : lens) {
          env.lens.back() = s.point;
          image(n.body(), env, total);
        }
        env.lens.pop_back();
        return;
      }
      default:
        for (const auto& k : n.kids)
          if (k->type == ir::Type::Image || k->type == ir::Type::Clear) image(*k, env, eyes);
    }
  }

  void finish() {
    for (size_t i = 0; i < sets_.size(); ++i) {
      auto& need = needs_.lightfields[i];
      if (!need.views_read) continue;
      if (all_[i]) {
        need.views.clear();
        for (int v = 0; v < need.lf->info().view_count(); ++v) need.views.push_back(v);
      } else {
        need.views.assign(sets_[i].begin(), sets_[i].end());
      }
    }
  }

 private:
  void all_views(const Node& n) {
    if (n.op == Op::Load) all_[size_t(n.lightfield_index())] = true;
    for (const auto& k : n.kids) all_views(*k);
  }

  void project(const Node& n, Env& env) {
    Vec3 eye = detail::eval_vec(cx_, n.eye(), env);
    Rect screen = detail::eval_plane(cx_, n.screen(), env);
    detail::FieldProgram prog = detail::compile_field(cx_, n.field(), env);
    for (const auto& f : prog.nodes) {
      if (f.kind != detail::FieldNode::Kind::Leaf) continue;
      size_t i = size_t(f.lightfield_index);
      if (all_[i]) continue;
      if (!f.rigid) {
        all_[i] = true;
        needs_.all_views_reason_warp = true;
        continue;
      }
      footprint(i, *f.lf, transform_point(f.to_leaf, eye), transform_rect(f.to_leaf, screen));
    }
  }

  // Adds the views that rays from `eye` through `screen` (both in the light field's frame) reach.
  void footprint(size_t i, const LightField& lf, const Vec3& eye, const Rect& screen) {
    const LightFieldInfo& info = lf.info();
    const Rect& uv = info.uv;
    Vec3 normal = glm::normalize(uv.normal());
    double extent =
        std::max({glm::length(uv.right), glm::length(uv.up), glm::length(eye - uv.origin)});
    double height = glm::dot(eye - uv.origin, normal);
    std::set<int>& out = sets_[i];
    if (std::abs(height) <= 1e-9 * std::max(1.0, extent)) {
      // Every ray from an eye on the UV plane meets it at the eye.
      auto hit = intersect_plane(Ray{eye, normal}, uv);
      if (!hit) return;
      for (int v : lf.views_at_uv(hit->a, hit->b)) out.insert(v);
      return;
    }
    // The screen seen from the eye maps onto the UV plane by a projective map; the image of the
    // rectangle is the hull of its corners' images unless some ray of the rectangle runs
    // parallel to the UV plane (the corners then lie on both sides of the plane through the eye
    // parallel to UV, or on it), in which case the footprint is unbounded.
    const Vec3 corners[4] = {screen.at(0, 0), screen.at(1, 0), screen.at(0, 1), screen.at(1, 1)};
    double side[4];
    for (int k = 0; k < 4; ++k) side[k] = glm::dot(corners[k] - eye, normal);
    bool same = true;
    for (int k = 0; k < 4; ++k)
      if (!(side[k] * side[0] > 0.0)) same = false;
    if (!same) {
      all_[i] = true;
      return;
    }
    double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
    for (const auto& c : corners) {
      auto hit = intersect_plane(Ray{eye, c - eye}, uv);
      if (!hit) {
        all_[i] = true;
        return;
      }
      a0 = std::min(a0, hit->a);
      a1 = std::max(a1, hit->a);
      b0 = std::min(b0, hit->b);
      b1 = std::max(b1, hit->b);
    }
    // Rays meeting the UV plane outside the rectangle read nothing.
    a0 = std::max(a0, 0.0);
    b0 = std::max(b0, 0.0);
    a1 = std::min(a1, 1.0);
    b1 = std::min(b1, 1.0);
    if (a0 > a1 + 1e-9 || b0 > b1 + 1e-9) return;
    GridAxes axes(info);
    int c_lo, c_hi, r_lo, r_hi;
    axis_range(axes.col_a, a0, a1, &c_lo, &c_hi);
    // Rows have decreasing b: search on -b.
    std::vector<double> neg_b;
    for (double b : axes.row_b) neg_b.push_back(-b);
    axis_range(neg_b, -b1, -b0, &r_lo, &r_hi);
    for (int r = r_lo; r <= r_hi; ++r)
      for (int c = c_lo; c <= c_hi; ++c) out.insert(info.view_index(r, c));
  }

  const EvalContext& cx_;
  SceneNeeds& needs_;
  std::vector<std::set<int>> sets_;
  std::vector<bool> all_;
};

std::string human_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 4) {
    bytes /= 1024.0;
    ++u;
  }
  std::ostringstream s;
  s << std::fixed << std::setprecision(u == 0 ? 0 : 1) << bytes << " " << units[u];
  return s.str();
}

}  // namespace

SceneNeeds analyze_scene(const Scene& scene, const RenderOptions& options,
                         const LightFieldMap* in_memory) {
  options.check();
  SceneNeeds needs;
  needs.backend = options.backend;
  needs.diagnostic = [file = scene.file, source = scene.source](const SourceLoc& loc,
                                                                const std::string& message) {
    return lang::SourceText(file, source).format(loc, "error", message);
  };
  needs.lightfields.resize(scene.lightfields.size());
  ir::NodePtr root = bind_params(scene, scene.render);
  std::set<int> with_views, any;
  collect_loads(*root, false, with_views, any);
  for (size_t i = 0; i < scene.lightfields.size(); ++i) {
    auto& need = needs.lightfields[i];
    need.index = int(i);
    need.loc = scene.lightfields[i].loc;
    if (!any.count(int(i))) continue;
    try {
      auto found =
          in_memory ? in_memory->find(scene.lightfields[i].path) : LightFieldMap::const_iterator{};
      if (in_memory && found != in_memory->end())
        need.lf = found->second;
      else
        need.lf = LightField::open(scene.lightfields[i].path);
    } catch (const Error& e) {
      throw Error(scene.diagnostic(scene.lightfields[i].loc, std::string(e.what())));
    }
    need.views_read = with_views.count(int(i)) > 0;
    need.channels = need.lf->info().alpha == AlphaMode::Opaque ? Channels::Rgb : Channels::Rgba;
  }
  // Ray tables: the header now (every field checked), the nodes with the views.
  std::vector<std::pair<std::string, SourceLoc>> tables;
  collect_tables(*root, tables);
  for (const auto& [path, loc] : tables) {
    RayTableNeeds t;
    t.path = path;
    t.loc = loc;
    try {
      t.table = std::make_shared<RayTable>(read_ray_table(path, true));
    } catch (const Error& e) {
      throw Error(scene.diagnostic(loc, std::string(e.what())));
    }
    needs.tables.push_back(std::move(t));
  }
  collect_ops(*root, needs.operators);
  std::set<int> alpha_readers;
  collect_alpha_readers(*root, false, alpha_readers);
  for (auto& need : needs.lightfields)
    need.alpha_read_by_operators = alpha_readers.count(need.index) > 0;

  EvalContext cx{&scene, &needs, options.backend == Backend::Gpu};
  cx.lens_limit = options.lens_limit;
  if (options.backend == Backend::Cpu) detail::reject_cpu_unsupported(cx, *root);
  ViewFinder finder(cx, needs);
  Env env;
  finder.image(*root, env, 1);
  finder.finish();

  // Lens samples per pixel: the product of the sum sizes along the deepest nesting.
  struct Counter {
    const EvalContext* cx;
    long long walk(const Node& n, Env& env) {
      long long best = n.op == Op::Project ? 1 : 0;
      if (n.op == Op::Sum) {
        auto lens = detail::eval_lens(*cx, n.lens(), env);
        if (lens.empty()) return 0;
        env.lens.push_back(lens[0].point);
        long long inner = walk(n.body(), env);
        env.lens.pop_back();
        return (long long)lens.size() * std::max(inner, 1LL);
      }
      for (const auto& k : n.kids) best += walk(*k, env);
      return best;
    }
  } counter{&cx};
  Env env2;
  needs.lens_samples_per_pixel = std::max(1LL, counter.walk(*root, env2));

  for (auto& need : needs.lightfields) {
    if (!need.lf || !need.views_read) continue;
    const auto& info = need.lf->info();
    if (need.lf->packed()) {
      // The header and index (everything before the level data, which ends the file) and the
      // layers holding the views; both backends read those and nothing else.
      const TextureLayout& layout = info.texture->layout;
      std::set<int> layers;
      for (int v : need.views) layers.insert(address_of_view(layout, v).layer);
      std::error_code ec;
      const auto size = std::filesystem::file_size(need.lf->dir() / info.texture->file, ec);
      const long long header = ec ? 0 : std::max(0LL, (long long)size - layout.bytes());
      need.texture_layers = int(layers.size());
      need.file_bytes = size_t(header + need.texture_layers * layout.layer_bytes());
      if (options.backend == Backend::Cpu)
        need.decoded_bytes = size_t(info.width) * info.height * 4 * need.views.size();
      continue;
    }
    size_t texel_bytes = info.color_space == ColorSpace::Srgb ? 4 : 16;
    for (int v : need.views) {
      std::error_code ec;
      auto size = std::filesystem::file_size(need.lf->dir() / info.views[size_t(v)].file, ec);
      if (!ec) need.file_bytes += size_t(size);
      need.decoded_bytes += size_t(info.width) * info.height * texel_bytes;
    }
  }
  return needs;
}

namespace {

// The CPU evaluator holds every needed view decoded at once (4 bytes a texel for 8-bit storage,
// 16 for float), plus, while views are decoded, the float image each worker reads one into (16
// bytes a texel). Refused before a view is decoded when that exceeds the memory available.
void check_render_memory(const SceneNeeds& needs) {
  if (needs.backend != Backend::Cpu) return;
  uint64_t need = 0, largest_view = 0;
  long long views = 0;
  std::string sizes;
  for (const auto& n : needs.lightfields) {
    if (!n.lf || !n.views_read || n.views.empty()) continue;
    // Views already in memory (a light field made in memory, or loaded before) cost nothing new.
    if (std::all_of(n.views.begin(), n.views.end(), [&](int v) { return n.lf->view_loaded(v); }))
      continue;
    const LightFieldInfo& info = n.lf->info();
    need += uint64_t(n.decoded_bytes);
    views += (long long)n.views.size();
    largest_view = std::max(largest_view, uint64_t(info.width) * uint64_t(info.height) * 16);
    const std::string size = std::to_string(info.width) + "x" + std::to_string(info.height);
    if (sizes.find(size) == std::string::npos) sizes += (sizes.empty() ? "" : ", ") + size;
  }
  if (views == 0) return;
  need += uint64_t(worker_count()) * largest_view;
  check_memory("render --backend cpu", need,
               std::to_string(views) + " decoded view" + (views == 1 ? "" : "s") + " of " + sizes +
                   ", all in memory at once for the reference evaluator",
               "use --backend gpu (it uploads a few views at a time; pack the light field first "
               "with lfedit pack to upload it compressed), or render fewer views (a smaller "
               "aperture or a smaller output)");
}

}  // namespace

void SceneNeeds::fail_at(const SourceLoc& loc, const Error& what) const {
  if (!diagnostic) throw what;
  throw Error(diagnostic(loc, what.what()));
}

void load_needed_views(SceneNeeds& needs, bool quiet) {
  for (auto& t : needs.tables) {
    if (t.loaded) continue;
    try {
      *t.table = read_ray_table(t.path);
    } catch (const Error& e) {
      needs.fail_at(t.loc, e);
    }
    t.loaded = true;
  }
  // The CPU evaluator needs every view decoded at once: refused before decoding when the
  // memory available cannot hold them.
  check_render_memory(needs);
  size_t total = 0;
  for (auto& need : needs.lightfields)
    if (need.lf && need.views_read && needs.backend == Backend::Cpu) total += need.views.size();
  ProgressStyle style;
  style.quiet = quiet;
  Progress progress("decode: views", total, style);
  for (auto& need : needs.lightfields) {
    if (!need.lf || !need.views_read) continue;
    // The GPU backend decodes nothing here: it uploads a packed light field's compressed layers
    // as they are, and an unpacked one's views a batch at a time as it uploads them
    // (ArrayTexture::upload_streamed), so that the light field never sits in memory whole.
    if (needs.backend == Backend::Gpu) continue;
    // In batches of a few views so that the progress moves; the views stay loaded.
    const size_t batch = size_t(std::max(8, 4 * worker_count()));
    for (size_t k = 0; k < need.views.size(); k += batch) {
      const std::vector<int> some(
          need.views.begin() + ptrdiff_t(k),
          need.views.begin() + ptrdiff_t(std::min(need.views.size(), k + batch)));
      try {
        need.lf->load_views(some, need.channels);
      } catch (const Error& e) {
        needs.fail_at(need.loc, e);
      }
      progress.advance(some.size());
    }
  }
  progress.finish();
}

namespace {

// "909.5 KiB (931328 B)"
std::string exact_bytes(long long bytes) {
  return human_bytes(double(bytes)) + (bytes >= 1024 ? " (" + std::to_string(bytes) + " B)" : "");
}

// Where a light field's bytes come from: "from texture.ktx2 (...)" or "from 3 view files".
std::string bytes_source(const LightFieldNeeds& need, const DiskReads* reads) {
  const LightFieldInfo& info = need.lf->info();
  std::ostringstream s;
  if (need.lf->packed()) {
    const TextureLayout& layout = info.texture->layout;
    const int layers = reads ? reads->texture_layers : need.texture_layers;
    s << "from " << info.texture->file << " (";
    if (reads) {
      s << "header and index " << exact_bytes(reads->texture_header_bytes);
      if (reads->texture_opens != 1) s << " in " << reads->texture_opens << " openings";
    } else {
      s << "header and index "
        << exact_bytes((long long)need.file_bytes - layers * layout.layer_bytes());
    }
    s << ", " << layers << " of " << layout.layers << " layers of "
      << human_bytes(double(layout.layer_bytes())) << ")";
  } else {
    const int files = reads ? reads->view_files : int(need.views.size());
    s << "from " << files << " view file" << (files == 1 ? "" : "s");
  }
  return s.str();
}

}  // namespace

std::string explain(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
                    bool rendered) {
  const char* read = rendered ? "bytes read" : "bytes it would read";
  std::ostringstream s;
  s << "scene: " << scene.file.string() << "\n";
  s << "output: " << options.width << "x" << options.height << " pixels";
  if (scene.implicit_project) s << " (a light field, seen through the canonical pinhole)";
  s << "\n";
  if (!scene.params.empty()) {
    s << "params:";
    for (const auto& p : scene.params) s << " " << p.name << "=" << p.value;
    s << "\n";
  }
  s << "light fields:\n";
  long long total_file = 0;
  size_t total_decoded = 0;
  for (size_t i = 0; i < scene.lightfields.size(); ++i) {
    const auto& decl = scene.lightfields[i];
    const auto& need = needs.lightfields[i];
    s << "  " << (decl.name.empty() ? "(inline)" : decl.name) << "  " << decl.path.string() << "\n";
    if (!need.lf) {
      s << "    not used by the render expression: never opened\n";
      continue;
    }
    const auto& info = need.lf->info();
    s << "    " << info.rows << "x" << info.cols << " views of " << info.width << "x" << info.height
      << ", " << (info.color_space == ColorSpace::Srgb ? "sRGB" : "linear") << ", "
      << (info.alpha == AlphaMode::Opaque ? "opaque" : "with alpha") << "\n";
    if (!need.views_read) {
      s << "    only its camera positions are used (cameras()): no view read\n";
      continue;
    }
    s << "    views read: " << need.views.size() << " of " << info.view_count();
    if (need.views.size() <= 8) {
      s << " (";
      for (size_t k = 0; k < need.views.size(); ++k) {
        const auto& v = info.views[size_t(need.views[k])];
        s << (k ? ", " : "") << "row " << v.row << " col " << v.col;
      }
      s << ")";
    }
    s << "\n    channels: "
      << (need.channels == Channels::Rgb ? "RGB (opaque: alpha is never read)" : "RGBA") << "\n";
    if (need.channels == Channels::Rgba && !need.alpha_read_by_operators) {
      const bool bc3 = info.texture && info.texture->layout.format == TextureFormat::Bc3Srgb;
      s << "    alpha: read by no operator, only passed on to the output's alpha"
        << (bc3 ? " (its BC3 texture's alpha blocks serve nothing else)" : "") << "\n";
    }
    const DiskReads reads = need.lf->disk_reads();
    const long long bytes = rendered ? reads.total() : (long long)need.file_bytes;
    s << "    " << read << ": " << exact_bytes(bytes) << " "
      << bytes_source(need, rendered ? &reads : nullptr) << ", "
      << human_bytes(double(need.decoded_bytes)) << " decoded\n";
    total_file += bytes;
    total_decoded += need.decoded_bytes;
  }
  for (const auto& t : needs.tables) {
    const RayTable& r = *t.table;
    s << "ray table  " << t.path.string() << "\n    "
      << (r.kind == RayTableKind::Reflection ? "reflection" : "refraction")
      << " by a sphere of radius " << r.sphere.radius << " (index " << r.ior << "), " << r.nx << "x"
      << r.ny << " positions x " << r.nsx << "x" << r.nsy << " slopes\n    " << read << ": "
      << exact_bytes((long long)(kRayTableHeaderBytes + r.payload_bytes())) << "\n";
    total_file += (long long)(kRayTableHeaderBytes + r.payload_bytes());
  }
  if (needs.all_views_reason_warp)
    s << "  (a non-rigid warp bends rays, so the light fields under it read every view)\n";
  s << "total " << read << ": " << exact_bytes(total_file) << " from disk, "
    << human_bytes(double(total_decoded)) << " decoded\n";
  if (!rendered)
    s << "  (nothing is read or rendered: --explain without -o on the CPU backend only plans)\n";
  s << "operators:";
  for (const auto& op : needs.operators) s << " " << op;
  s << "\n";
  s << "rays per pixel: " << needs.lens_samples_per_pixel
    << " (lens samples times the projections each one looks through)\n";
  s << "backend: " << (options.backend == Backend::Cpu ? "cpu (reference evaluator)" : "gpu")
    << "\n";
  return s.str();
}

}  // namespace lf
