// The evaluator's compiled form of a scene, shared by the CPU renderer and the pruning pass.
//
// Numbers, vectors, planes, transforms and lenses are evaluated in an environment that binds the
// lens variables of the enclosing sums. A field expression (what `project` looks through) is
// compiled into a FieldProgram: a flat tree of combining nodes whose leaves are light fields,
// each with the chain of ray operations that leads to it. The warps are pushed down to the leaves
// by ir::push_warps_to_leaves (the pass the GLSL generator uses too), which is exact because
// every operator of the language acts ray by ray: warp(A over B, F) = warp(A, F) over warp(B, F).
// At the leaf each non-rigid warp knows the light field's UV and ST planes expressed in the frame
// where the warp applies, which twist() and blend() need; lut() carries its table and to_light()
// the light and the receiver's ST plane, both in the warp's own frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ir.hpp"
#include "lf/geometry.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/raytable.hpp"
#include "lf/render.hpp"
#include "lf/scene.hpp"

namespace lf::detail {

// Values of the lens variables: lens[d] is the point bound by the sum at nesting depth d.
struct Env {
  std::vector<Vec3> lens;
};

struct LensSample {
  Vec3 point;
  double weight = 0.0;
};

// The context every evaluation needs: the scene (for diagnostics) and its opened light fields.
struct EvalContext {
  const Scene* scene = nullptr;
  const SceneNeeds* needs = nullptr;
  // Pruning for the GPU: GLSL functions compile as opaque (their light fields need every
  // view) instead of being refused.
  bool allow_glsl = false;
  // Progressive refinement (lfedit view while the user drags): a lens of more samples than this
  // is evaluated as spread_lens(samples, lens_limit); 0: every sample.
  int lens_limit = 0;
  const LightField* lightfield(int index) const;
  // The table a lut() names (its path as the checker resolved it), from needs->tables.
  const RayTable* table(const std::string& path, const SourceLoc& loc) const;
  [[noreturn]] void fail(const SourceLoc& loc, const std::string& message) const;
};

double eval_number(const EvalContext& cx, const ir::Node& n, const Env& env);
Vec3 eval_vec(const EvalContext& cx, const ir::Node& n, const Env& env);
Rect eval_plane(const EvalContext& cx, const ir::Node& n, const Env& env);
Mat4 eval_transform(const EvalContext& cx, const ir::Node& n, const Env& env);
std::vector<LensSample> eval_lens(const EvalContext& cx, const ir::Node& n, const Env& env);
// `count` of the samples spread over the lens (farthest-point order from the one nearest the
// weighted centre), each weighted with the weights of the samples nearest to it, so that the
// weights keep their sum; `all` itself when it has no more than `count`.
std::vector<LensSample> spread_lens(const std::vector<LensSample>& all, int count);

// One operation on a ray on its way to a light field. Affine ops change the frame; the others
// are warps within a frame and carry the leaf's planes as seen from that frame.
struct RayOp {
  enum class Kind { Affine, Twist, Blend, Lut, ToLight };
  Kind kind = Kind::Affine;
  Mat4 m{1.0};               // Affine: r -> m r
  Vec3 axis{0.0, 1.0, 0.0};  // Twist: unit axis through `origin`
  Vec3 origin{0.0};
  double radians_per_metre = 0.0;
  std::shared_ptr<RayOp> f1, f2;  // Blend: the two warps, and the points that weight them
  Vec3 w1{0.0}, w2{0.0};
  Rect uv, st;                      // Twist, Blend: the leaf's planes in this op's frame
  const RayTable* table = nullptr;  // Lut: the table (owned by SceneNeeds)
  Vec3 light{0.0};                  // ToLight: the point light, and the receiver's ST plane,
  Rect receiver_st;                 //   both in this op's frame
};

// Applies ops in order; returns false when the ray became undefined (parallel to a plane,
// zero direction, not finite): the leaf then reads transparent black.
bool apply_ray_ops(const std::vector<RayOp>& ops, Ray& ray);

struct FieldNode {
  enum class Kind { Leaf, Clear, Combine };
  Kind kind = Kind::Clear;
  // Leaf
  const LightField* lf = nullptr;
  int lightfield_index = -1;
  std::vector<RayOp> chain;
  bool rigid = true;  // the chain has only affine ops
  Mat4 to_leaf{1.0};  // for rigid chains: the whole chain as one matrix
  // Combine
  ir::Op op = ir::Op::PorterDuffOp;
  ir::PorterDuff pd = ir::PorterDuff::Over;
  ir::Op fa = ir::Op::BlendOne, fb = ir::Op::BlendOne;  // Composite factors
  ir::ApplyFn apply_fn = ir::ApplyFn::Multiply;
  int a = -1, b = -1;  // child indices
};

// A compiled field expression; the CPU evaluates it with eval_field (cpu/cpu_eval.hpp).
struct FieldProgram {
  std::vector<FieldNode> nodes;  // nodes.back() is the root
};

// Compiles a LightField/Clear-typed IR node. Compiling touches no texels, so pruning can compile
// before any view is loaded.
FieldProgram compile_field(const EvalContext& cx, const ir::Node& n, const Env& env);

// The ray of output pixel (x, y) of a width x height image through `screen` from `eye`.
Ray pixel_ray(const Vec3& eye, const Rect& screen, int x, int y, int width, int height);

// True when the subtree refers to a lens variable (its value changes per lens sample).
bool depends_on_lens(const ir::Node& n);

// Reports GLSL bodies in the bound render tree as unsupported by the CPU backend (an lf::Error at
// their place).
void reject_cpu_unsupported(const EvalContext& cx, const ir::Node& render);

}  // namespace lf::detail
