// The typed IR of a checked scene: what the pruning pass, the CPU evaluator and the GLSL
// generator consume. Private to the renderer's libraries (lf_lang_private).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lf/geometry.hpp"
#include "lf/scene.hpp"

namespace lf {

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
  Clear, Copy, Dest, Over, DestOver, In, DestIn, Out, DestOut, Atop, DestAtop, Xor, Plus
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
  Load,        // index: into Scene::lightfields
  ClearField,  // the transparent black field
  At,          // kids: field (LightField), T — (L at T)(r) = L(T^-1 r)
  PorterDuffOp,  // pd; kids: A, B (for Copy and Dest the unused operand is still present)
  Composite,   // kids: FA, FB (BlendFactor), A, B — A*FA(B) + B*FB(A)
  Multiply,    // kids: A, B — component-wise product, alpha included
  Apply,       // apply_fn (and index for Glsl); kids: A, B
  Warp,        // kids: field (LightField), F (Warp) — A(F(r))
  Project,     // kids: eye (Vec3), screen (Plane), field — the pinhole image
  Sum,         // kids: lens, body (Image); index: the depth of the variable it binds
};
const char* op_name(Op op);

struct Node;
using NodePtr = std::shared_ptr<const Node>;

struct Node {
  Op op = Op::Constant;
  Type type = Type::Number;
  SourceLoc loc;               // where the form stands in the scene file
  std::vector<NodePtr> kids;
  double number = 0.0;         // Constant (Number); LensDisk sample count
  Vec3 vec{0.0};               // Constant (Vec3)
  int index = -1;              // Param, LensVar, Load, WarpGlsl, BlendGlsl, Apply(Glsl), Sum
  PorterDuff pd = PorterDuff::Over;
  ApplyFn apply_fn = ApplyFn::Multiply;
  std::string text;            // WarpLut path; LensVar/Sum variable name (for messages)

  bool is_constant() const { return op == Op::Constant; }
};
// (The front end also sets `text` to the name for Param and for the glsl references WarpGlsl,
// BlendGlsl and Apply(Glsl), and to the resolved path for Load: for messages and print().)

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

// Prints an IR tree as an s-expression, one form per op (for tests and --explain).
std::string print(const Node& n);

}  // namespace ir

// Replaces every Param node by its current value and folds constants again: what the CPU
// evaluator and the pruning pass work on. Lens variables stay.
ir::NodePtr bind_params(const Scene& scene, const ir::NodePtr& node);

}  // namespace lf
