// The CPU reference evaluator: the literal definitions of the language, on all cores.
#include "cpu_eval.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>

#include "field_program.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "parallel.hpp"
#include "render_deadline.hpp"

namespace lf {
namespace detail {

using ir::Node;
using ir::Op;

// ---------------------------------------------------------------------------------------------
// Operators on premultiplied RGBA

Rgba porter_duff(ir::PorterDuff op, const Rgba& a, const Rgba& b) {
  using ir::PorterDuff;
  const float aa = a.a, ab = b.a;
  switch (op) {
    case PorterDuff::Clear:
      return Rgba(0.0f);
    case PorterDuff::Copy:
      return a;
    case PorterDuff::Dest:
      return b;
    case PorterDuff::Over:
      return a + b * (1.0f - aa);
    case PorterDuff::DestOver:
      return a * (1.0f - ab) + b;
    case PorterDuff::In:
      return a * ab;
    case PorterDuff::DestIn:
      return b * aa;
    case PorterDuff::Out:
      return a * (1.0f - ab);
    case PorterDuff::DestOut:
      return b * (1.0f - aa);
    case PorterDuff::Atop:
      return a * ab + b * (1.0f - aa);
    case PorterDuff::DestAtop:
      return a * (1.0f - ab) + b * aa;
    case PorterDuff::Xor:
      return a * (1.0f - ab) + b * (1.0f - aa);
    case PorterDuff::Plus:
      return a + b;
  }
  return Rgba(0.0f);
}

namespace {
float factor(ir::Op f, float other_alpha) {
  switch (f) {
    case Op::BlendZero:
      return 0.0f;
    case Op::BlendOne:
      return 1.0f;
    case Op::BlendAlpha:
      return other_alpha;
    case Op::BlendOneMinusAlpha:
      return 1.0f - other_alpha;
    default:
      internal_error(__FILE__, __LINE__, "composite factor");
  }
}
}  // namespace

Rgba composite(ir::Op fa, ir::Op fb, const Rgba& a, const Rgba& b) {
  return a * factor(fa, b.a) + b * factor(fb, a.a);
}

Rgba apply_builtin(ir::ApplyFn fn, const Rgba& a, const Rgba& b) {
  switch (fn) {
    case ir::ApplyFn::Multiply:
      return a * b;
    case ir::ApplyFn::Screen:
      return a + b - a * b;
    case ir::ApplyFn::Add:
      return a + b;
    case ir::ApplyFn::Min:
      return glm::min(a, b);
    case ir::ApplyFn::Max:
      return glm::max(a, b);
    case ir::ApplyFn::Glsl:
      break;
  }
  internal_error(__FILE__, __LINE__, "glsl apply reached the CPU evaluator");
}

Rgba combine(const FieldNode& node, const Rgba& a, const Rgba& b) {
  switch (node.op) {
    case Op::PorterDuffOp:
      return porter_duff(node.pd, a, b);
    case Op::Composite:
      return composite(node.fa, node.fb, a, b);
    case Op::Multiply:
      return a * b;
    case Op::Apply:
      return apply_builtin(node.apply_fn, a, b);
    default:
      internal_error(__FILE__, __LINE__, "combine op");
  }
}

Rgba eval_field_node(const FieldProgram& program, int i, const Ray& ray) {
  const FieldNode& n = program.nodes[size_t(i)];
  switch (n.kind) {
    case FieldNode::Kind::Clear:
      return Rgba(0.0f);
    case FieldNode::Kind::Leaf: {
      Ray r = ray;
      if (n.rigid) {
        r = transform_ray(n.to_leaf, r);
      } else if (!apply_ray_ops(n.chain, r)) {
        return Rgba(0.0f);
      }
      return n.lf->sample(r);
    }
    case FieldNode::Kind::Combine:
      return combine(n, eval_field_node(program, n.a, ray), eval_field_node(program, n.b, ray));
  }
  return Rgba(0.0f);
}

// ---------------------------------------------------------------------------------------------
// Images, tile by tile

namespace {

struct Tile {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  size_t size() const { return size_t(w) * size_t(h); }
};

class ImageEvaluator {
 public:
  ImageEvaluator(const EvalContext& cx, const RenderOptions& options,
                 const std::map<const Node*, FieldProgram>& fixed_programs)
      : cx_(cx), opt_(options), fixed_(fixed_programs) {}

  // Evaluates image node n over the tile into out (size tile.size()).
  void eval(const Node& n, const Tile& tile, Env& env, std::vector<Rgba>& out) {
    out.assign(tile.size(), Rgba(0.0f));
    switch (n.op) {
      case Op::ClearField:
        return;
      case Op::Project:
        return project(n, tile, env, out);
      case Op::Sum: {
        std::vector<LensSample> lens = eval_lens(cx_, n.lens(), env);
        std::vector<Rgba> body;
        env.lens.push_back(Vec3(0.0));
        for (const auto& s : lens) {
          env.lens.back() = s.point;
          eval(n.body(), tile, env, body);
          const float w = float(s.weight);
          for (size_t i = 0; i < out.size(); ++i) out[i] += w * body[i];
        }
        env.lens.pop_back();
        return;
      }
      case Op::PorterDuffOp:
      case Op::Multiply:
      case Op::Apply:
      case Op::Composite:
        return combine_images(n, tile, env, out);
      default:
        internal_error(__FILE__, __LINE__, std::string("not an image op: ") + ir::op_name(n.op));
    }
  }

  long long rays() const { return rays_; }

 private:
  void project(const Node& n, const Tile& tile, Env& env, std::vector<Rgba>& out) {
    Vec3 eye = eval_vec(cx_, n.eye(), env);
    Rect screen = eval_plane(cx_, n.screen(), env);
    const FieldProgram* prog = nullptr;
    FieldProgram local;
    auto it = fixed_.find(&n.field());
    if (it != fixed_.end()) {
      prog = &it->second;
    } else {
      local = compile_field(cx_, n.field(), env);
      prog = &local;
    }
    for (int y = 0; y < tile.h; ++y)
      for (int x = 0; x < tile.w; ++x) {
        Ray r = pixel_ray(eye, screen, tile.x0 + x, tile.y0 + y, opt_.width, opt_.height);
        out[size_t(y) * tile.w + x] = eval_field(*prog, r);
      }
    rays_ += (long long)tile.size();
  }

  void combine_images(const Node& n, const Tile& tile, Env& env, std::vector<Rgba>& out) {
    FieldNode how;
    how.op = n.op;
    how.pd = n.pd;
    how.apply_fn = n.apply_fn;
    if (n.op == Op::Composite) {
      how.fa = n.factor_a().op;
      how.fb = n.factor_b().op;
    }
    std::vector<Rgba> va, vb;
    eval(n.a(), tile, env, va);
    eval(n.b(), tile, env, vb);
    for (size_t i = 0; i < out.size(); ++i) out[i] = combine(how, va[i], vb[i]);
  }

  const EvalContext& cx_;
  const RenderOptions& opt_;
  const std::map<const Node*, FieldProgram>& fixed_;
  long long rays_ = 0;
};

// Field programs that do not depend on a lens variable are compiled once for the whole frame.
void precompile(const EvalContext& cx, const Node& n, std::map<const Node*, FieldProgram>& out) {
  if (n.op == Op::Project) {
    const Node& field = n.field();
    if (!depends_on_lens(field) && !out.count(&field))
      out.emplace(&field, compile_field(cx, field, Env{}));
    return;
  }
  for (const auto& k : n.kids) precompile(cx, *k, out);
}

}  // namespace
}  // namespace detail

Image render_cpu(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
                 RenderStats* stats) {
  options.check();
  auto start = std::chrono::steady_clock::now();
  // The deadline is checked before each tile (tiles are bounded: 32 x 32 pixels); the first
  // tile that finds it passed stops the loop, and the error names the tiles done.
  detail::RenderDeadline deadline(options, scene.file.string(), "tile",
                                  "a longer timeout (0: none) lets it finish");
  detail::EvalContext cx{&scene, &needs};
  cx.lens_limit = options.lens_limit;
  ir::NodePtr root = bind_params(scene, scene.render);
  detail::reject_cpu_unsupported(cx, *root);
  std::map<const ir::Node*, detail::FieldProgram> fixed;
  detail::precompile(cx, *root, fixed);

  const int tile_size = 32;
  const int tiles_x = (options.width + tile_size - 1) / tile_size;
  const int tiles_y = (options.height + tile_size - 1) / tile_size;
  Image out(options.width, options.height);
  std::atomic<long long> rays{0};
  const int tiles = tiles_x * tiles_y;
  std::atomic<int> tiles_done{0};
  Progress progress("tiles", size_t(tiles), options.quiet);
  parallel_for(0, size_t(tiles), [&](size_t t) {
    detail::PassScope pass(deadline, std::min(tiles, tiles_done.load() + 1), tiles);
    detail::Tile tile;
    tile.x0 = int(t % size_t(tiles_x)) * tile_size;
    tile.y0 = int(t / size_t(tiles_x)) * tile_size;
    tile.w = std::min(tile_size, options.width - tile.x0);
    tile.h = std::min(tile_size, options.height - tile.y0);
    detail::ImageEvaluator ev(cx, options, fixed);
    detail::Env env;
    std::vector<Rgba> buf;
    ev.eval(*root, tile, env, buf);
    for (int y = 0; y < tile.h; ++y)
      for (int x = 0; x < tile.w; ++x)
        out.at(tile.x0 + x, tile.y0 + y) = buf[size_t(y) * tile.w + x];
    rays += ev.rays();
    ++tiles_done;
    progress.advance();
  });
  progress.finish();

  // No NaN or Inf may reach an image. Every operator is finite on finite input, so this is a
  // last line of defence whose count the tests hold at zero.
  long long fixed_pixels = 0;
  for (auto& p : out.pixels) {
    if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) || !std::isfinite(p.a)) {
      p = Rgba(0.0f);
      ++fixed_pixels;
    }
  }
  if (stats) {
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->rays = rays;
    stats->nonfinite_fixed = fixed_pixels;
  }
  return out;
}

}  // namespace lf
