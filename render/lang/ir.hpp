// The typed IR of a checked scene: what the pruning pass, the CPU evaluator and the GLSL
// generator consume. Private to the renderer's libraries (lf_lang_private).
#pragma once

#include <initializer_list>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "lf/geometry.hpp"
#include "lf/scene.hpp"

namespace lf {

namespace lang {
class SourceText;
}

namespace ir {

enum class Type {
  Number,
  Vec3,         // point or vector
  Plane,        // a rectangle: center +- right +- up
  Lens,         // a set of weighted sample points
  Transform,    // an affine transform of space
  Warp,         // a ray-to-ray function
  LightField,   // rays -> RGBA
  Image,        // pixels -> RGBA
  Clear,        // the empty field: usable as a light field or an image
  BlendFactor,  // composite()'s FA/FB
  ApplyFn,      // apply()'s function
};
const char* type_name(Type t);

// The twelve Porter-Duff operators, as in Porter & Duff 1984 (A = source, B = destination).
enum class PorterDuff {
  Clear,
  Copy,
  Dest,
  Over,
  DestOver,
  In,
  DestIn,
  Out,
  DestOut,
  Atop,
  DestAtop,
  Xor,
  Plus
};
const char* porter_duff_name(PorterDuff op);

enum class ApplyFn { Multiply, Screen, Add, Min, Max, Glsl };

enum class Op {
  // --- numbers and vectors (Type Number or Vec3) ---
  Constant,  // number (Number) or vec (Vec3)
  Param,     // index: into Scene::params (Type Number)
  LensVar,   // index: depth of the enclosing sum that binds it, 0 = outermost (Type Vec3)
  Neg,       // kids: x
  Add,       // kids: a, b (Number+Number, Vec3+Vec3)
  Sub,
  Mul,       // Number*Number, Number*Vec3, Vec3*Number, Vec3*Vec3 (component-wise)
  Div,       // Number/Number, Vec3/Number
  MakeVec3,  // kids: x, y, z (Numbers); folded to a Constant when all three are constant
  // --- planes ---
  MakePlane,  // kids: center, right, up (Vec3)
  // --- transforms ---
  Translate,  // kids: offset (Vec3)
  Rotate,     // kids: axis (Vec3), degrees (Number)
  Scale,      // kids: factor (Number)
  Compose,    // kids: T1, T2 — T1 * T2, T2 applied first
  // --- lenses ---
  LensCameras,  // kids: a light-field node made only of Load and At (the cameras of that L)
  LensDisk,     // kids: center, right, up (Vec3); number: sample count (a positive integer)
  LensPoints,   // kids: the points (Vec3), one or more
  // --- warps ---
  WarpTransform,  // kids: T
  WarpTwist,      // kids: axis (Vec3), origin (Vec3), degrees_per_metre (Number)
  WarpBlend,      // kids: F1, F2 (Warp), w1, w2 (Vec3)
  WarpGlsl,       // index: into Scene::glsl (kind Warp)
  WarpLut,        // text: the table file, resolved against the scene's folder
  WarpToLight,    // kids: light (Vec3), receiver (LightField)
  // --- composite() blend factors ---
  BlendZero,
  BlendOne,
  BlendAlpha,          // alpha of the other operand
  BlendOneMinusAlpha,  // 1 - alpha of the other operand
  BlendGlsl,           // index: into Scene::glsl (kind Blend)
  // --- fields (Type LightField, Image or Clear) ---
  Load,          // index: into Scene::lightfields
  ClearField,    // the transparent black field
  At,            // kids: field (LightField), T — (L at T)(r) = L(T^-1 r)
  PorterDuffOp,  // pd; kids: A, B (for Copy and Dest the unused operand is still present)
  Composite,     // kids: FA, FB (BlendFactor), A, B — A*FA(B) + B*FB(A)
  Multiply,      // kids: A, B — component-wise product, alpha included
  Apply,         // apply_fn (and index for Glsl); kids: A, B
  Warp,          // kids: field (LightField), F (Warp) — A(F(r))
  Project,       // kids: eye (Vec3), screen (Plane), field — the pinhole image
  Sum,           // kids: lens, body (Image); index: the depth of the variable it binds
};
const char* op_name(Op op);

// For tables and tests that cover every value of an enumeration.
inline constexpr int kOpCount = int(Op::Sum) + 1;
inline constexpr int kPorterDuffCount = int(PorterDuff::Plus) + 1;
inline constexpr int kApplyFnCount = int(ApplyFn::Glsl) + 1;

struct Node;
using NodePtr = std::shared_ptr<const Node>;

struct Node {
  Op op = Op::Constant;
  Type type = Type::Number;
  SourceLoc loc;  // where the form stands in the scene file
  std::vector<NodePtr> kids;
  double number = 0.0;  // Constant (Number); LensDisk sample count
  Vec3 vec{0.0};        // Constant (Vec3)
  int index = -1;       // Param, LensVar, Load, WarpGlsl, BlendGlsl, Apply(Glsl), Sum
  PorterDuff pd = PorterDuff::Over;
  ApplyFn apply_fn = ApplyFn::Multiply;
  std::string text;  // WarpLut path; LensVar/Sum variable name (for messages)

  bool is_constant() const { return op == Op::Constant; }

  // Named accessors: passes read a node through these rather than through kids[i] and index,
  // whose meaning depends on the op. Each one checks that the node is of an op that has it (an
  // lf::InternalError naming the accessor and the op otherwise).
  // Numbers and vectors.
  const Node& operand() const { return kid(0, "operand", {Op::Neg}); }
  const Node& lhs() const { return kid(0, "lhs", {Op::Add, Op::Sub, Op::Mul, Op::Div}); }
  const Node& rhs() const { return kid(1, "rhs", {Op::Add, Op::Sub, Op::Mul, Op::Div}); }
  const Node& x() const { return kid(0, "x", {Op::MakeVec3}); }
  const Node& y() const { return kid(1, "y", {Op::MakeVec3}); }
  const Node& z() const { return kid(2, "z", {Op::MakeVec3}); }
  int param_index() const { return attr("param_index", {Op::Param}); }
  int lens_depth() const { return attr("lens_depth", {Op::LensVar}); }
  // Planes and disks.
  const Node& center() const { return kid(0, "center", {Op::MakePlane, Op::LensDisk}); }
  const Node& right() const { return kid(1, "right", {Op::MakePlane, Op::LensDisk}); }
  const Node& up() const { return kid(2, "up", {Op::MakePlane, Op::LensDisk}); }
  // Transforms: Compose is outer() * inner(), inner() applied first.
  const Node& offset() const { return kid(0, "offset", {Op::Translate}); }
  const Node& axis() const { return kid(0, "axis", {Op::Rotate, Op::WarpTwist}); }
  const Node& degrees() const { return kid(1, "degrees", {Op::Rotate}); }
  const Node& factor() const { return kid(0, "factor", {Op::Scale}); }
  const Node& outer() const { return kid(0, "outer", {Op::Compose}); }
  const Node& inner() const { return kid(1, "inner", {Op::Compose}); }
  // Lenses.
  const Node& instance() const { return kid(0, "instance", {Op::LensCameras}); }
  int samples() const { return int(attr_number("samples", {Op::LensDisk})); }
  const std::vector<NodePtr>& points() const { return all_kids("points", {Op::LensPoints}); }
  // Warps. transform() is also the T of `L at T`.
  const Node& transform() const {
    return kid(op == Op::At ? 1 : 0, "transform", {Op::WarpTransform, Op::At});
  }
  const Node& origin() const { return kid(1, "origin", {Op::WarpTwist}); }
  const Node& degrees_per_metre() const { return kid(2, "degrees_per_metre", {Op::WarpTwist}); }
  const Node& f1() const { return kid(0, "f1", {Op::WarpBlend}); }
  const Node& f2() const { return kid(1, "f2", {Op::WarpBlend}); }
  const Node& w1() const { return kid(2, "w1", {Op::WarpBlend}); }
  const Node& w2() const { return kid(3, "w2", {Op::WarpBlend}); }
  const Node& light() const { return kid(0, "light", {Op::WarpToLight}); }
  const Node& receiver() const { return kid(1, "receiver", {Op::WarpToLight}); }
  const std::string& lut_path() const { return attr_text("lut_path", {Op::WarpLut}); }
  // The user function of a glsl warp, blend factor or apply: an index into Scene::glsl.
  int glsl_index() const;
  // Fields and images.
  int lightfield_index() const { return attr("lightfield_index", {Op::Load}); }
  const Node& field() const { return *field_ptr(); }
  const NodePtr& field_ptr() const {
    return kid_ptr(op == Op::Project ? 2 : 0, "field_ptr", {Op::At, Op::Warp, Op::Project});
  }
  const Node& warp() const { return kid(1, "warp", {Op::Warp}); }
  const Node& a() const { return kid(operand_base(), "a", kCombiners); }
  const Node& b() const { return kid(operand_base() + 1, "b", kCombiners); }
  const NodePtr& a_ptr() const { return kid_ptr(operand_base(), "a_ptr", kCombiners); }
  const NodePtr& b_ptr() const { return kid_ptr(operand_base() + 1, "b_ptr", kCombiners); }
  const Node& factor_a() const { return kid(0, "factor_a", {Op::Composite}); }
  const Node& factor_b() const { return kid(1, "factor_b", {Op::Composite}); }
  const Node& eye() const { return kid(0, "eye", {Op::Project}); }
  const Node& screen() const { return kid(1, "screen", {Op::Project}); }
  const Node& lens() const { return kid(0, "lens", {Op::Sum}); }
  const Node& body() const { return kid(1, "body", {Op::Sum}); }
  int depth() const { return attr("depth", {Op::Sum}); }  // of the lens variable it binds

  // The ops that combine two fields, operands a() and b().
  static constexpr std::initializer_list<Op> kCombiners = {Op::PorterDuffOp, Op::Composite,
                                                           Op::Multiply, Op::Apply};
  bool is_combiner() const { return is_one_of(kCombiners); }
  bool is_one_of(std::initializer_list<Op> ops) const {
    for (Op o : ops)
      if (o == op) return true;
    return false;
  }

 private:
  [[noreturn]] void accessor_error(const char* accessor) const;
  void expect(const char* accessor, std::initializer_list<Op> ops) const {
    if (!is_one_of(ops)) accessor_error(accessor);
  }
  const NodePtr& kid_ptr(size_t i, const char* accessor, std::initializer_list<Op> ops) const {
    expect(accessor, ops);
    if (i >= kids.size() || !kids[i]) accessor_error(accessor);
    return kids[i];
  }
  const Node& kid(size_t i, const char* accessor, std::initializer_list<Op> ops) const {
    return *kid_ptr(i, accessor, ops);
  }
  const std::vector<NodePtr>& all_kids(const char* accessor, std::initializer_list<Op> ops) const {
    expect(accessor, ops);
    return kids;
  }
  int attr(const char* accessor, std::initializer_list<Op> ops) const {
    expect(accessor, ops);
    return index;
  }
  double attr_number(const char* accessor, std::initializer_list<Op> ops) const {
    expect(accessor, ops);
    return number;
  }
  const std::string& attr_text(const char* accessor, std::initializer_list<Op> ops) const {
    expect(accessor, ops);
    return text;
  }
  size_t operand_base() const { return op == Op::Composite ? 2 : 0; }
};
// (The front end also sets `text` to the name for Param and for the glsl references WarpGlsl,
// BlendGlsl and Apply(Glsl), and to the resolved path for Load: for messages and print().)

// ---- Building nodes (the checker, and passes that rewrite trees) -----------------------------

NodePtr constant(double value, const SourceLoc& loc);
NodePtr constant(const Vec3& value, const SourceLoc& loc);
// A node of an op that has only kids (no index, number or text).
NodePtr make(Op op, Type type, const SourceLoc& loc, std::vector<NodePtr> kids = {});
NodePtr make_param(int param_index, const std::string& name, const SourceLoc& loc);
NodePtr make_lens_var(int depth, const std::string& name, const SourceLoc& loc);
NodePtr make_load(int lightfield_index, const std::string& path, const SourceLoc& loc);
// WarpGlsl or BlendGlsl.
NodePtr make_glsl_ref(Op op, int glsl_index, const std::string& name, const SourceLoc& loc);
NodePtr make_lut(const std::string& path, const SourceLoc& loc);
NodePtr make_disk(NodePtr center, NodePtr right, NodePtr up, int samples, const SourceLoc& loc);
NodePtr make_porter_duff(PorterDuff pd, Type type, const SourceLoc& loc, NodePtr a, NodePtr b);
// glsl_index and name only for ApplyFn::Glsl.
NodePtr make_apply(ApplyFn fn, int glsl_index, const std::string& name, Type type,
                   const SourceLoc& loc, NodePtr a, NodePtr b);
NodePtr make_sum(NodePtr lens, NodePtr body, int depth, const std::string& var,
                 const SourceLoc& loc);

// n itself when `kids` are n's kids (the same pointers), otherwise a copy of n with these kids.
NodePtr with_kids(const NodePtr& n, std::vector<NodePtr> kids);
// n with field() replaced (At, Warp, Project), or with a() and b() replaced (the combiners);
// n itself when nothing changes.
NodePtr with_field(const NodePtr& n, NodePtr field);
NodePtr with_operands(const NodePtr& n, NodePtr a, NodePtr b);

// ---- Constant folding ------------------------------------------------------------------------

// The arithmetic of the number and vector ops (Neg, Add, Sub, Mul, Div, MakeVec3), shared by
// folding and by evaluation. A Number operand of a vector op broadcasts. `b` and `c` are unused
// by the ops that take fewer operands; no check is made here (division by zero, finiteness).
double arithmetic(Op op, double a, double b);
Vec3 arithmetic(Op op, const Vec3& a, const Vec3& b, const Vec3& c = Vec3(0.0));

// The one constant folder: `node` as a Constant when it is a number or vector op whose kids are
// all constants, else `node` itself. A constant division by zero or a result that is not finite
// is an error at the node's place in `source`. The checker folds every tree as it builds it, and
// bind_params folds again where a param became a constant.
NodePtr fold(const NodePtr& node, const lang::SourceText& source);

// ---- Traversal -------------------------------------------------------------------------------

// A visitor over IR trees that recurses into every kid by default; a pass overrides visit()
// for the ops it cares about and calls Visitor::visit(n) to keep recursing. Shared subtrees are
// visited once per reference.
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void visit(const Node& n) {
    for (const auto& k : n.kids) visit(*k);
  }
};

// A rewriter of IR trees. mutate() rewrites each distinct node once (a subtree shared in the
// input stays shared in the output); the default visit() rebuilds a node from its rewritten
// kids, and returns the node itself when no kid changed, so unchanged subtrees are shared with
// the input. A pass overrides visit() for the ops it rewrites and calls mutate_kids() for the
// rest.
class Mutator {
 public:
  virtual ~Mutator() = default;
  NodePtr mutate(const NodePtr& n);

 protected:
  virtual NodePtr visit(const NodePtr& n) { return mutate_kids(n); }
  NodePtr mutate_kids(const NodePtr& n);

 private:
  std::unordered_map<const Node*, NodePtr> done_;
};

// ---- The camera -------------------------------------------------------------------------------

// The inverse of a transform tree (Translate, Rotate, Scale and Compose of them), built from its
// own kids: (T1 * T2)^-1 = T2^-1 * T1^-1, translate(v)^-1 = translate(-v), rotate(a, d)^-1 =
// rotate(a, -d), scale(s)^-1 = scale(1 / s). Params stay params.
NodePtr inverse_transform(const NodePtr& t);

// `root` with every projection's field F replaced by `F at world_motion`, where world_motion is
// the inverse of a camera motion C: project(e, s, F at C^-1) is the image of project(C e, C s, F),
// every ray of the projection (through any lens sample) moved by C. Applied twice, first with
// C1^-1 and then with C2^-1, the camera is C1 * C2 (C2 moves the camera in C1's frame).
NodePtr move_camera(const NodePtr& root, const NodePtr& world_motion);

// ---- Lowering: warps pushed to the leaves ----------------------------------------------------

// The one push-down of ray operations, used by the CPU's compile_field and by the GLSL
// generator. Every operator of the language acts ray by ray, so
//   warp(A op B, F) = warp(A, F) op warp(B, F)   and   (A op B) at T = (A at T) op (B at T).
// push_warps_to_leaves rewrites a field expression (LightField or Clear) into combiners whose
// operands are, at the bottom, ray chains: At and Warp nodes, each with its field() the next,
// down to a Load or ClearField. Works on unbound trees (params stay), keeps every node's place,
// and shares what it does not move.
NodePtr push_warps_to_leaves(const NodePtr& field);

// One ray chain of a lowered field: `steps` are the At and Warp nodes in the order a ray meets
// them (outermost first), `leaf` the Load or ClearField at its end.
struct RayChain {
  std::vector<const Node*> steps;
  const Node* leaf = nullptr;
  // Whether step k is an affine map of rays (At, or a warp by transform()).
  bool affine(size_t k) const;
  bool rigid() const;  // every step is affine
};
// The chain that starts at n, an At, Warp, Load or ClearField of a lowered field.
RayChain ray_chain(const Node& n);

// ---- Operator facts --------------------------------------------------------------------------

// What the passes know about an operator, in one table (ir.cpp): the pruner, --explain, the
// checker's messages and both backends read it.
struct OpFacts {
  const char* name = "?";             // as print(), --explain and the GPU's operator list spell it
  bool listed = false;                // --explain lists it among the operators a scene uses
  bool reads_alpha_a = false;         // a combiner: its result depends on operand A's alpha
  bool reads_alpha_b = false;         //   ... on operand B's alpha (beyond passing it through)
  bool reads_other_alpha = false;     // a composite() factor: it reads the other operand's alpha
  const char* cpu_refusal = nullptr;  // the CPU backend refuses it with this message
  const char* gpu_refusal = nullptr;  // the GPU backend refuses it with this message
};
const OpFacts& op_facts(Op op);
const OpFacts& op_facts(PorterDuff pd);
const OpFacts& op_facts(ApplyFn fn);
// The facts of node n: its Porter-Duff operator's or its apply function's where it has one.
const OpFacts& op_facts(const Node& n);
// The name of n's operator: the Porter-Duff operator's name for PorterDuffOp.
inline const char* operator_name(const Node& n) { return op_facts(n).name; }
// Whether combiner n reads the alpha of operand a() (operand 0) or b() (operand 1); for
// Composite that is when the other operand's factor reads alpha.
bool reads_alpha(const Node& n, int operand);
const char* apply_fn_name(ApplyFn fn);

// Prints an IR tree as an s-expression, one form per op (for tests and --explain).
std::string print(const Node& n);

}  // namespace ir

// Replaces every Param node by its current value and folds constants again (an ir::Mutator and
// ir::fold): what the CPU evaluator and the pruning pass work on. Lens variables stay.
ir::NodePtr bind_params(const Scene& scene, const ir::NodePtr& node);

}  // namespace lf
