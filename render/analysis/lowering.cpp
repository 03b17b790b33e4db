// Lowering a bound render tree for evaluation: numbers, vectors, planes, transforms and lenses
// evaluated in an environment of lens variables, and field expressions compiled into
// FieldPrograms (warps pushed to the leaves). Shared by the pruning pass, the CPU evaluator and
// the GPU renderer's lens tables.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <sstream>

#include "field_program.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"

namespace lf {
namespace detail {

using ir::Node;
using ir::Op;

const LightField* EvalContext::lightfield(int index) const {
  LF_CHECK(needs && index >= 0 && index < int(needs->lightfields.size()), "light field index");
  const auto& lf = needs->lightfields[size_t(index)].lf;
  LF_CHECK(lf != nullptr, "light field used by the render expression was not opened");
  return lf.get();
}

const RayTable* EvalContext::table(const std::string& path, const SourceLoc& loc) const {
  if (needs)
    for (const auto& t : needs->tables)
      if (t.path == path && t.table) return t.table.get();
  fail(loc, "the ray table " + path + " was not opened for this render");
}

void EvalContext::fail(const SourceLoc& loc, const std::string& message) const {
  throw Error(scene ? scene->diagnostic(loc, message) : message);
}

namespace {

void check_finite(const EvalContext& cx, const Node& n, double v) {
  if (!std::isfinite(v)) cx.fail(n.loc, "this value is not a finite number");
}

void check_finite(const EvalContext& cx, const Node& n, const Vec3& v) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    cx.fail(n.loc, "this vector is not finite");
}

}  // namespace

double eval_number(const EvalContext& cx, const Node& n, const Env& env) {
  double v = 0.0;
  switch (n.op) {
    case Op::Constant:
      v = n.number;
      break;
    case Op::Param: {
      const int i = n.param_index();
      LF_CHECK(cx.scene && i >= 0 && i < int(cx.scene->params.size()), "param index");
      v = cx.scene->params[size_t(i)].value;
      break;
    }
    case Op::Neg:
      v = ir::arithmetic(n.op, eval_number(cx, n.operand(), env), 0.0);
      break;
    case Op::Add:
    case Op::Sub:
    case Op::Mul:
      v = ir::arithmetic(n.op, eval_number(cx, n.lhs(), env), eval_number(cx, n.rhs(), env));
      break;
    case Op::Div: {
      double d = eval_number(cx, n.rhs(), env);
      if (d == 0.0) cx.fail(n.loc, "division by zero");
      v = ir::arithmetic(n.op, eval_number(cx, n.lhs(), env), d);
      break;
    }
    default:
      internal_error(__FILE__, __LINE__, std::string("not a number op: ") + ir::op_name(n.op));
  }
  check_finite(cx, n, v);
  return v;
}

Vec3 eval_vec(const EvalContext& cx, const Node& n, const Env& env) {
  auto operand = [&](const Node& k) {
    return k.type == ir::Type::Number ? Vec3(eval_number(cx, k, env)) : eval_vec(cx, k, env);
  };
  Vec3 v(0.0);
  switch (n.op) {
    case Op::Constant:
      v = n.vec;
      break;
    case Op::LensVar: {
      const int d = n.lens_depth();
      LF_CHECK(d >= 0 && d < int(env.lens.size()), "lens variable out of scope");
      v = env.lens[size_t(d)];
      break;
    }
    case Op::MakeVec3:
      v = ir::arithmetic(n.op, Vec3(eval_number(cx, n.x(), env)), Vec3(eval_number(cx, n.y(), env)),
                         Vec3(eval_number(cx, n.z(), env)));
      break;
    case Op::Neg:
      v = ir::arithmetic(n.op, eval_vec(cx, n.operand(), env), Vec3(0.0));
      break;
    case Op::Add:
    case Op::Sub:
    case Op::Mul:
      v = ir::arithmetic(n.op, operand(n.lhs()), operand(n.rhs()));
      break;
    case Op::Div: {
      double d = eval_number(cx, n.rhs(), env);
      if (d == 0.0) cx.fail(n.loc, "division by zero");
      v = ir::arithmetic(n.op, eval_vec(cx, n.lhs(), env), Vec3(d));
      break;
    }
    default:
      internal_error(__FILE__, __LINE__, std::string("not a vector op: ") + ir::op_name(n.op));
  }
  check_finite(cx, n, v);
  return v;
}

Rect eval_plane(const EvalContext& cx, const Node& n, const Env& env) {
  LF_CHECK(n.op == Op::MakePlane, "plane expected");
  Vec3 c = eval_vec(cx, n.center(), env);
  Vec3 r = eval_vec(cx, n.right(), env);
  Vec3 u = eval_vec(cx, n.up(), env);
  double scale = std::max({glm::length(r), glm::length(u), 1e-300});
  if (glm::length(glm::cross(r, u)) <= 1e-12 * scale * scale)
    cx.fail(n.loc, "this plane is degenerate: its right and up vectors are zero or parallel");
  return Rect::from_center(c, r, u);
}

Mat4 eval_transform(const EvalContext& cx, const Node& n, const Env& env) {
  switch (n.op) {
    case Op::Translate:
      return glm::translate(Mat4(1.0), eval_vec(cx, n.offset(), env));
    case Op::Rotate: {
      Vec3 axis = eval_vec(cx, n.axis(), env);
      double len = glm::length(axis);
      if (!(len > 0.0)) cx.fail(n.axis().loc, "the rotation axis is the zero vector");
      double degrees = eval_number(cx, n.degrees(), env);
      return glm::rotate(Mat4(1.0), glm::radians(degrees), axis / len);
    }
    case Op::Scale: {
      double s = eval_number(cx, n.factor(), env);
      if (s == 0.0 || !std::isfinite(1.0 / s))
        cx.fail(n.factor().loc, "a scale factor must be non-zero");
      return glm::scale(Mat4(1.0), Vec3(s));
    }
    case Op::Compose:
      return eval_transform(cx, n.outer(), env) * eval_transform(cx, n.inner(), env);
    default:
      internal_error(__FILE__, __LINE__, std::string("not a transform: ") + ir::op_name(n.op));
  }
}

namespace {

// The world transform of an instance chain `L at T1 at T2 ...` and the light field under it.
Mat4 instance_transform(const EvalContext& cx, const Node& n, const Env& env, int* load_index) {
  if (n.op == Op::Load) {
    *load_index = n.lightfield_index();
    return Mat4(1.0);
  }
  LF_CHECK(n.op == Op::At, "an instance chain (cameras(), to_light()) of another op");
  return eval_transform(cx, n.transform(), env) *
         instance_transform(cx, n.field(), env, load_index);
}

}  // namespace

std::vector<LensSample> eval_lens(const EvalContext& cx, const Node& n, const Env& env) {
  std::vector<LensSample> out;
  switch (n.op) {
    case Op::LensCameras: {
      int index = -1;
      Mat4 m = instance_transform(cx, n.instance(), env, &index);
      const LightFieldInfo& info = cx.lightfield(index)->info();
      for (int i = 0; i < info.view_count(); ++i)
        out.push_back({transform_point(m, info.camera_position(i)), 1.0 / info.view_count()});
      break;
    }
    case Op::LensDisk: {
      // A sunflower (Vogel) pattern: sample k at radius sqrt((k + 0.5) / N) and angle k times the
      // golden angle. Every sample stands for an almost equal area of the disk, for any N, and
      // the pattern is deterministic, so renders are repeatable.
      Vec3 c = eval_vec(cx, n.center(), env);
      Vec3 r = eval_vec(cx, n.right(), env);
      Vec3 u = eval_vec(cx, n.up(), env);
      int count = n.samples();
      LF_CHECK(count > 0, "disk sample count");
      const double golden = M_PI * (3.0 - std::sqrt(5.0));
      for (int k = 0; k < count; ++k) {
        double rad = std::sqrt((k + 0.5) / count);
        double theta = golden * k;
        out.push_back({c + rad * std::cos(theta) * r + rad * std::sin(theta) * u, 1.0 / count});
      }
      break;
    }
    case Op::LensPoints:
      for (const auto& k : n.points())
        out.push_back({eval_vec(cx, *k, env), 1.0 / n.points().size()});
      break;
    default:
      internal_error(__FILE__, __LINE__, std::string("not a lens: ") + ir::op_name(n.op));
  }
  if (cx.lens_limit > 0 && out.size() > size_t(cx.lens_limit))
    return spread_lens(out, cx.lens_limit);
  return out;
}

std::vector<LensSample> spread_lens(const std::vector<LensSample>& all, int count) {
  LF_CHECK(count > 0, "spread_lens: no samples asked for");
  if (all.size() <= size_t(count)) return all;
  // The first pick is the sample nearest the lens's weighted centre; each next one the sample
  // farthest from those picked (farthest-point order, so any prefix covers the lens evenly).
  Vec3 centre(0.0);
  double total = 0.0;
  for (const auto& s : all) centre += s.weight * s.point, total += s.weight;
  if (total > 0.0) centre /= total;
  std::vector<double> gap(all.size());  // squared distance to the nearest pick
  size_t first = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    gap[i] = glm::dot(all[i].point - centre, all[i].point - centre);
    if (gap[i] < gap[first]) first = i;
  }
  std::vector<size_t> picked = {first};
  std::vector<size_t> nearest(all.size(), 0);  // index into picked
  for (size_t i = 0; i < all.size(); ++i)
    gap[i] = glm::dot(all[i].point - all[first].point, all[i].point - all[first].point);
  while (picked.size() < size_t(count)) {
    size_t far = 0;
    for (size_t i = 1; i < all.size(); ++i)
      if (gap[i] > gap[far]) far = i;
    picked.push_back(far);
    for (size_t i = 0; i < all.size(); ++i) {
      const double d = glm::dot(all[i].point - all[far].point, all[i].point - all[far].point);
      if (d < gap[i]) gap[i] = d, nearest[i] = picked.size() - 1;
    }
  }
  // Each pick stands for the samples nearest to it: it carries their weights, so the weights
  // still add up to the lens's total.
  std::vector<LensSample> out;
  for (size_t k : picked) out.push_back({all[k].point, 0.0});
  for (size_t i = 0; i < all.size(); ++i) out[nearest[i]].weight += all[i].weight;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Rays

namespace {

// Rotates p about the line through `origin` along the unit vector `axis` (Rodrigues' formula).
Vec3 rotate_about(const Vec3& p, const Vec3& origin, const Vec3& axis, double angle) {
  Vec3 v = p - origin;
  double c = std::cos(angle), s = std::sin(angle);
  return origin + v * c + glm::cross(axis, v) * s + axis * (glm::dot(axis, v) * (1.0 - c));
}

// Where the line of `ray` meets the planes of uv and st, as points.
bool plane_points(const Ray& ray, const Rect& uv, const Rect& st, Vec3* pu, Vec3* ps) {
  auto hu = intersect_plane(ray, uv);
  auto hs = intersect_plane(ray, st);
  if (!hu || !hs) return false;
  *pu = ray.origin + hu->t * ray.dir;
  *ps = ray.origin + hs->t * ray.dir;
  return finite(*pu) && finite(*ps);
}

bool ray_through(const Vec3& pu, const Vec3& ps, Ray& ray) {
  Vec3 d = ps - pu;
  if (!(glm::length(d) > 0.0) || !finite(d)) return false;
  ray = Ray{pu, d};
  return true;
}

// Distance from point p to the line of ray r.
double line_distance(const Ray& r, const Vec3& p) {
  double len = glm::length(r.dir);
  return glm::length(glm::cross(p - r.origin, r.dir)) / len;
}

bool apply_op(const RayOp& op, Ray& ray) {
  switch (op.kind) {
    case RayOp::Kind::Affine:
      ray = transform_ray(op.m, ray);
      return finite(ray.origin) && finite(ray.dir) && glm::length(ray.dir) > 0.0;
    case RayOp::Kind::Twist: {
      // The paper's F_twist: each of the ray's two plane points turns about the axis by an angle
      // proportional to its height along the axis; the warped ray joins the turned points.
      Vec3 pu, ps;
      if (!plane_points(ray, op.uv, op.st, &pu, &ps)) return false;
      double hu = glm::dot(pu - op.origin, op.axis);
      double hs = glm::dot(ps - op.origin, op.axis);
      pu = rotate_about(pu, op.origin, op.axis, op.radians_per_metre * hu);
      ps = rotate_about(ps, op.origin, op.axis, op.radians_per_metre * hs);
      return ray_through(pu, ps, ray);
    }
    case RayOp::Kind::Lut:
      // A ray the table does not send on (a miss, or outside its planes) reads transparent.
      return sample_ray_table(*op.table, ray);
    case RayOp::Kind::ToLight: {
      // The shadow ray: from where the ray meets the receiver's ST plane, toward the light.
      auto hit = intersect_plane(ray, op.receiver_st);
      if (!hit) return false;
      const Vec3 x = ray.origin + hit->t * ray.dir;
      const Vec3 d = op.light - x;
      if (!finite(x) || !(glm::length(d) > 0.0) || !finite(d)) return false;
      ray = Ray{x, d};
      return true;
    }
    case RayOp::Kind::Blend: {
      // The paper's F_look: the two warps weighted by the ray's proximity to w1 and w2, mixed
      // through the plane points so the result stays a two-plane ray.
      Ray r1 = ray, r2 = ray;
      bool ok1 = apply_op(*op.f1, r1), ok2 = apply_op(*op.f2, r2);
      if (!ok1 && !ok2) return false;
      if (!ok1 || !ok2) {
        ray = ok1 ? r1 : r2;
        return true;
      }
      double d1 = line_distance(ray, op.w1), d2 = line_distance(ray, op.w2);
      double w = (d1 + d2 > 0.0) ? d2 / (d1 + d2) : 0.5;  // weight of F1
      if (!std::isfinite(w)) w = 0.5;
      Vec3 pu1, ps1, pu2, ps2;
      if (!plane_points(r1, op.uv, op.st, &pu1, &ps1) ||
          !plane_points(r2, op.uv, op.st, &pu2, &ps2))
        return false;
      return ray_through(w * pu1 + (1.0 - w) * pu2, w * ps1 + (1.0 - w) * ps2, ray);
    }
  }
  return false;
}

}  // namespace

bool apply_ray_ops(const std::vector<RayOp>& ops, Ray& ray) {
  for (const auto& op : ops)
    if (!apply_op(op, ray)) return false;
  return true;
}

Ray pixel_ray(const Vec3& eye, const Rect& screen, int x, int y, int width, int height) {
  double a = (x + 0.5) / width;
  double b = 1.0 - (y + 0.5) / height;
  return Ray{eye, screen.at(a, b) - eye};
}

// ---------------------------------------------------------------------------------------------
// Compiling field expressions

namespace {

// A ray operation before it knows the leaf's planes.
struct PendingOp {
  RayOp::Kind kind = RayOp::Kind::Affine;
  Mat4 m{1.0};
  Vec3 axis{0.0}, origin{0.0};
  double radians_per_metre = 0.0;
  std::shared_ptr<PendingOp> f1, f2;
  Vec3 w1{0.0}, w2{0.0};
  const RayTable* table = nullptr;
  Vec3 light{0.0};
  Rect receiver_st;
};

PendingOp pending_warp(const EvalContext& cx, const Node& f, const Env& env) {
  PendingOp p;
  switch (f.op) {
    case Op::WarpTransform:
      p.kind = RayOp::Kind::Affine;
      p.m = eval_transform(cx, f.transform(), env);
      break;
    case Op::WarpTwist: {
      p.kind = RayOp::Kind::Twist;
      Vec3 axis = eval_vec(cx, f.axis(), env);
      if (!(glm::length(axis) > 0.0)) cx.fail(f.axis().loc, "the twist axis is the zero vector");
      p.axis = glm::normalize(axis);
      p.origin = eval_vec(cx, f.origin(), env);
      p.radians_per_metre = glm::radians(eval_number(cx, f.degrees_per_metre(), env));
      break;
    }
    case Op::WarpBlend:
      p.kind = RayOp::Kind::Blend;
      p.f1 = std::make_shared<PendingOp>(pending_warp(cx, f.f1(), env));
      p.f2 = std::make_shared<PendingOp>(pending_warp(cx, f.f2(), env));
      p.w1 = eval_vec(cx, f.w1(), env);
      p.w2 = eval_vec(cx, f.w2(), env);
      break;
    case Op::WarpLut:
      p.kind = RayOp::Kind::Lut;
      p.table = cx.table(f.lut_path(), f.loc);
      break;
    case Op::WarpToLight: {
      p.kind = RayOp::Kind::ToLight;
      p.light = eval_vec(cx, f.light(), env);
      int index = -1;
      Mat4 m = instance_transform(cx, f.receiver(), env, &index);
      p.receiver_st = transform_rect(m, cx.lightfield(index)->info().st);
      break;
    }
    case Op::WarpGlsl:
      // Only the pruning pass gets here (the CPU backend rejects GLSL before compiling): a GLSL
      // warp is an opaque ray function, so its light field needs every view.
      if (!cx.allow_glsl) cx.fail(f.loc, ir::op_facts(f).cpu_refusal);
      p.kind = RayOp::Kind::Blend;
      p.f1 = std::make_shared<PendingOp>();
      p.f2 = std::make_shared<PendingOp>();
      break;
    default:
      if (const char* refusal = ir::op_facts(f).cpu_refusal) cx.fail(f.loc, refusal);
      internal_error(__FILE__, __LINE__, std::string("not a warp: ") + ir::op_name(f.op));
  }
  return p;
}

// Resolves one pending op in a frame whose view of the leaf's planes is (uv, st).
RayOp resolve(const PendingOp& p, const Rect& uv, const Rect& st) {
  RayOp op;
  op.kind = p.kind;
  op.m = p.m;
  op.axis = p.axis;
  op.origin = p.origin;
  op.radians_per_metre = p.radians_per_metre;
  op.w1 = p.w1;
  op.w2 = p.w2;
  op.table = p.table;
  op.light = p.light;
  op.receiver_st = p.receiver_st;
  op.uv = uv;
  op.st = st;
  if (p.f1) op.f1 = std::make_shared<RayOp>(resolve(*p.f1, uv, st));
  if (p.f2) op.f2 = std::make_shared<RayOp>(resolve(*p.f2, uv, st));
  return op;
}

// Compiles a field lowered by ir::push_warps_to_leaves: its combiners become Combine nodes, each
// ray chain a Leaf (or Clear) with its ray operations evaluated.
class FieldCompiler {
 public:
  FieldCompiler(const EvalContext& cx, const Env& env) : cx_(cx), env_(env) {}

  int compile(const Node& n) {
    if (n.is_combiner()) return combine_node(n);
    return chain(ir::ray_chain(n));
  }

  FieldProgram take() { return std::move(prog_); }

 private:
  int add(FieldNode f) {
    prog_.nodes.push_back(std::move(f));
    return int(prog_.nodes.size()) - 1;
  }

  int combine_node(const Node& n) {
    FieldNode f;
    f.kind = FieldNode::Kind::Combine;
    f.op = n.op;
    f.pd = n.pd;
    f.apply_fn = n.apply_fn;
    // The GLSL functions (only the GPU's pruning lets them through: the CPU backend refuses
    // them before compiling, with the same message).
    const char* refusal = ir::op_facts(n).cpu_refusal;
    if (refusal && !cx_.allow_glsl) cx_.fail(n.loc, refusal);
    if (n.op == Op::Composite) {
      for (const Node* k : {&n.factor_a(), &n.factor_b()})
        if (ir::op_facts(*k).cpu_refusal && !cx_.allow_glsl)
          cx_.fail(k->loc, ir::op_facts(*k).cpu_refusal);
      f.fa = n.factor_a().op;
      f.fb = n.factor_b().op;
    }
    f.a = compile(n.a());
    f.b = compile(n.b());
    return add(std::move(f));
  }

  // One ray chain: its steps evaluated in the order a ray meets them, then the leaf.
  int chain(const ir::RayChain& c) {
    std::vector<PendingOp> ops;
    for (const Node* step : c.steps) {
      if (step->op == Op::At) {
        // (L at T)(r) = L(T^-1 r)
        PendingOp p;
        p.kind = RayOp::Kind::Affine;
        Mat4 t = eval_transform(cx_, step->transform(), env_);
        if (!(std::abs(glm::determinant(t)) > 0.0))
          cx_.fail(step->transform().loc, "this transform cannot be inverted");
        p.m = glm::inverse(t);
        ops.push_back(p);
      } else {
        ops.push_back(pending_warp(cx_, step->warp(), env_));
      }
    }
    if (c.leaf->op == Op::ClearField) {
      FieldNode f;
      f.kind = FieldNode::Kind::Clear;
      return add(std::move(f));
    }
    return leaf(*c.leaf, ops);
  }

  int leaf(const Node& n, const std::vector<PendingOp>& chain) {
    FieldNode f;
    f.kind = FieldNode::Kind::Leaf;
    f.lightfield_index = n.lightfield_index();
    f.lf = cx_.lightfield(f.lightfield_index);
    const Rect& uv = f.lf->info().uv;
    const Rect& st = f.lf->info().st;
    // Walk the chain from the leaf outwards, accumulating the affine maps between each op and
    // the leaf, so each warp sees the leaf's planes in its own frame.
    f.chain.resize(chain.size());
    Mat4 to_leaf(1.0);
    for (size_t k = chain.size(); k-- > 0;) {
      const PendingOp& p = chain[k];
      if (p.kind == RayOp::Kind::Affine) {
        f.chain[k] = resolve(p, uv, st);
        to_leaf = to_leaf * p.m;
      } else {
        Mat4 from_leaf = glm::inverse(to_leaf);
        f.chain[k] = resolve(p, transform_rect(from_leaf, uv), transform_rect(from_leaf, st));
        f.rigid = false;
      }
    }
    f.to_leaf = to_leaf;
    return add(std::move(f));
  }

  const EvalContext& cx_;
  const Env& env_;
  FieldProgram prog_;
};

}  // namespace

FieldProgram compile_field(const EvalContext& cx, const Node& n, const Env& env) {
  // The lowering shares every kid of n; only the root is copied to give the pass a NodePtr.
  ir::NodePtr lowered = ir::push_warps_to_leaves(std::make_shared<const Node>(n));
  FieldCompiler c(cx, env);
  c.compile(*lowered);
  return c.take();
}

bool depends_on_lens(const Node& n) {
  if (n.op == Op::LensVar) return true;
  for (const auto& k : n.kids)
    if (depends_on_lens(*k)) return true;
  return false;
}

void reject_cpu_unsupported(const EvalContext& cx, const Node& render) {
  struct Finder : ir::Visitor {
    const EvalContext* cx;
    void visit(const Node& n) override {
      if (const char* refusal = ir::op_facts(n).cpu_refusal) cx->fail(n.loc, refusal);
      ir::Visitor::visit(n);
    }
  } finder;
  finder.cx = &cx;
  finder.visit(render);
}

}  // namespace detail

void RenderOptions::check() const {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width < 1 || height < 1 || width > 65536 || height > 65536)
    throw Error("render size must be between 1x1 and 65536x65536, got " + size);
  if (!(timeout_seconds >= 0.0) || !std::isfinite(timeout_seconds))
    throw Error("the render timeout must be a finite number of seconds, 0 or more");
  if (lens_limit < 0)
    throw Error("the lens sample limit must be 0 (every sample) or more, got " +
                std::to_string(lens_limit));
  if (max_glsl_pixels_per_pass < 1)
    throw Error("max_glsl_pixels_per_pass must be at least 1, got " +
                std::to_string(max_glsl_pixels_per_pass));
  // The output image alone is float RGBA on either backend (the GPU's frame is read back into
  // one): refused here, before any view is read, when even that cannot be held.
  check_memory("--size " + size, uint64_t(width) * uint64_t(height) * sizeof(Rgba),
               "the output image, " + std::to_string(sizeof(Rgba)) + " bytes a pixel",
               "render a smaller --size");
}

}  // namespace lf
