// Names of the IR's enumerations and the IR printer.
#include "ir.hpp"

#include <cmath>
#include <sstream>

#include "diagnostics.hpp"
#include "lf/error.hpp"
#include "lf/scene.hpp"

namespace lf::ir {

const char* type_name(Type t) {
  switch (t) {
    case Type::Number:
      return "number";
    case Type::Vec3:
      return "vector";
    case Type::Plane:
      return "plane";
    case Type::Lens:
      return "lens";
    case Type::Transform:
      return "transform";
    case Type::Warp:
      return "warp";
    case Type::LightField:
      return "lightfield";
    case Type::Image:
      return "image";
    case Type::Clear:
      return "clear";
    case Type::BlendFactor:
      return "blend factor";
    case Type::ApplyFn:
      return "apply function";
  }
  return "?";
}

// ---- Operator facts ----------------------------------------------------------------------------

namespace {

constexpr const char* kGlslOnGpu =
    "glsl bodies run only on the GPU backend; this scene cannot render with --backend cpu";

OpFacts named(const char* name) {
  OpFacts f;
  f.name = name;
  return f;
}

// An operator --explain lists; `a` and `b`: whether it reads its operands' alpha.
OpFacts listed(const char* name, bool a = false, bool b = false) {
  OpFacts f = named(name);
  f.listed = true;
  f.reads_alpha_a = a;
  f.reads_alpha_b = b;
  return f;
}

OpFacts refused(OpFacts f, const char* cpu, const char* gpu) {
  f.cpu_refusal = cpu;
  f.gpu_refusal = gpu;
  return f;
}

OpFacts factor(const char* name, bool reads_other_alpha) {
  OpFacts f = named(name);
  f.reads_other_alpha = reads_other_alpha;
  return f;
}

struct FactsTable {
  std::vector<OpFacts> ops, porter_duff, apply;

  FactsTable() : ops(kOpCount), porter_duff(kPorterDuffCount), apply(kApplyFnCount) {
    auto op = [&](Op o, OpFacts f) { ops[size_t(o)] = f; };
    op(Op::Constant, named("constant"));
    op(Op::Param, named("param"));
    op(Op::LensVar, named("lens_var"));
    op(Op::Neg, named("neg"));
    op(Op::Add, named("add"));
    op(Op::Sub, named("sub"));
    op(Op::Mul, named("mul"));
    op(Op::Div, named("div"));
    op(Op::MakeVec3, named("vec3"));
    op(Op::MakePlane, named("plane"));
    op(Op::Translate, named("translate"));
    op(Op::Rotate, named("rotate"));
    op(Op::Scale, named("scale"));
    op(Op::Compose, named("compose"));
    op(Op::LensCameras, listed("cameras"));
    op(Op::LensDisk, listed("disk"));
    op(Op::LensPoints, listed("points"));
    op(Op::WarpTransform, listed("transform"));
    op(Op::WarpTwist, listed("twist"));
    op(Op::WarpBlend, listed("blend"));
    op(Op::WarpGlsl, refused(listed("glsl_warp"), kGlslOnGpu, nullptr));
    op(Op::WarpLut, listed("lut"));
    op(Op::WarpToLight, listed("to_light"));
    op(Op::BlendZero, factor("blend_zero", false));
    op(Op::BlendOne, factor("blend_one", false));
    op(Op::BlendAlpha, factor("blend_alpha", true));
    op(Op::BlendOneMinusAlpha, factor("blend_one_minus_alpha", true));
    // A glsl factor may read anything of the other operand.
    op(Op::BlendGlsl, refused(factor("glsl_blend", true), kGlslOnGpu, nullptr));
    op(Op::Load, named("load"));
    op(Op::ClearField, listed("clear_field"));
    op(Op::At, listed("at"));
    // PorterDuffOp and Apply: the operator's own facts are in the tables below (op_facts(Node)).
    op(Op::PorterDuffOp, listed("porter_duff"));
    // Composite: whether it reads alpha depends on its factors (reads_alpha()).
    op(Op::Composite, listed("composite"));
    // A product's alpha scales the other operand's.
    op(Op::Multiply, listed("multiply", true, true));
    op(Op::Apply, listed("apply"));
    op(Op::Warp, listed("warp"));
    op(Op::Project, listed("project"));
    op(Op::Sum, listed("sum"));

    // Porter & Duff 1984: the colour of the result depends on an operand's alpha exactly where
    // the formula weighs the other operand by it (see the CPU's porter_duff()).
    using PD = PorterDuff;
    auto pd = [&](PD p, const char* name, bool a, bool b) {
      porter_duff[size_t(p)] = listed(name, a, b);
    };
    pd(PD::Clear, "clear", false, false);
    pd(PD::Copy, "copy", false, false);
    pd(PD::Dest, "dest", false, false);
    pd(PD::Over, "over", true, false);           // A + B (1 - aA)
    pd(PD::DestOver, "dest_over", false, true);  // A (1 - aB) + B
    pd(PD::In, "in", false, true);               // A aB
    pd(PD::DestIn, "dest_in", true, false);      // B aA
    pd(PD::Out, "out", false, true);             // A (1 - aB)
    pd(PD::DestOut, "dest_out", true, false);    // B (1 - aA)
    pd(PD::Atop, "atop", true, true);
    pd(PD::DestAtop, "dest_atop", true, true);
    pd(PD::Xor, "xor", true, true);
    pd(PD::Plus, "plus", false, false);

    auto fn = [&](ApplyFn f, OpFacts facts) { apply[size_t(f)] = facts; };
    fn(ApplyFn::Multiply, listed("multiply", true, true));
    fn(ApplyFn::Screen, listed("screen", true, true));
    fn(ApplyFn::Add, listed("add"));
    fn(ApplyFn::Min, listed("min"));
    fn(ApplyFn::Max, listed("max"));
    fn(ApplyFn::Glsl, refused(listed("glsl", true, true), kGlslOnGpu, nullptr));
  }
};

const FactsTable& facts_table() {
  static const FactsTable table;
  return table;
}

template <typename E>
const OpFacts& lookup(const std::vector<OpFacts>& table, E e, const char* what) {
  LF_CHECK(size_t(e) < table.size(), std::string("no facts for this ") + what);
  return table[size_t(e)];
}

}  // namespace

const OpFacts& op_facts(Op op) { return lookup(facts_table().ops, op, "op"); }
const OpFacts& op_facts(PorterDuff pd) {
  return lookup(facts_table().porter_duff, pd, "Porter-Duff operator");
}
const OpFacts& op_facts(ApplyFn fn) { return lookup(facts_table().apply, fn, "apply function"); }

const OpFacts& op_facts(const Node& n) {
  if (n.op == Op::PorterDuffOp) return op_facts(n.pd);
  if (n.op == Op::Apply) {
    // The built-in functions are listed as "apply"; a glsl one carries its refusals.
    if (n.apply_fn == ApplyFn::Glsl) {
      static const OpFacts glsl_apply = [] {
        OpFacts f = op_facts(Op::Apply);
        f.cpu_refusal = op_facts(ApplyFn::Glsl).cpu_refusal;
        f.gpu_refusal = op_facts(ApplyFn::Glsl).gpu_refusal;
        return f;
      }();
      return glsl_apply;
    }
    return op_facts(Op::Apply);
  }
  return op_facts(n.op);
}

bool reads_alpha(const Node& n, int operand) {
  LF_CHECK(operand == 0 || operand == 1, "reads_alpha() of an operand other than a or b");
  switch (n.op) {
    case Op::PorterDuffOp: {
      const OpFacts& f = op_facts(n.pd);
      return operand == 0 ? f.reads_alpha_a : f.reads_alpha_b;
    }
    case Op::Apply: {
      const OpFacts& f = op_facts(n.apply_fn);
      return operand == 0 ? f.reads_alpha_a : f.reads_alpha_b;
    }
    case Op::Composite:
      // A FA(B) + B FB(A): A's alpha is read by FB, B's by FA.
      return op_facts((operand == 0 ? n.factor_b() : n.factor_a()).op).reads_other_alpha;
    case Op::Multiply: {
      const OpFacts& f = op_facts(n.op);
      return operand == 0 ? f.reads_alpha_a : f.reads_alpha_b;
    }
    default:
      internal_error(__FILE__, __LINE__,
                     std::string("reads_alpha() of a ") + op_name(n.op) + " node");
  }
}

const char* porter_duff_name(PorterDuff op) { return op_facts(op).name; }
const char* op_name(Op op) { return op_facts(op).name; }
const char* apply_fn_name(ApplyFn fn) { return op_facts(fn).name; }

// ---- Accessors and construction -----------------------------------------------------------------

void Node::accessor_error(const char* accessor) const {
  internal_error(__FILE__, __LINE__,
                 std::string("IR accessor ") + accessor + "() used on a " + op_name(op) + " node");
}

int Node::glsl_index() const {
  if (!(op == Op::WarpGlsl || op == Op::BlendGlsl ||
        (op == Op::Apply && apply_fn == ApplyFn::Glsl)))
    accessor_error("glsl_index");
  return index;
}

namespace {

Node bare(Op op, Type type, const SourceLoc& loc, std::vector<NodePtr> kids = {}) {
  Node n;
  n.op = op;
  n.type = type;
  n.loc = loc;
  n.kids = std::move(kids);
  return n;
}

NodePtr share(Node n) { return std::make_shared<const Node>(std::move(n)); }

}  // namespace

NodePtr constant(double value, const SourceLoc& loc) {
  Node n = bare(Op::Constant, Type::Number, loc);
  n.number = value;
  return share(std::move(n));
}

NodePtr constant(const Vec3& value, const SourceLoc& loc) {
  Node n = bare(Op::Constant, Type::Vec3, loc);
  n.vec = value;
  return share(std::move(n));
}

NodePtr make(Op op, Type type, const SourceLoc& loc, std::vector<NodePtr> kids) {
  return share(bare(op, type, loc, std::move(kids)));
}

NodePtr make_param(int param_index, const std::string& name, const SourceLoc& loc) {
  Node n = bare(Op::Param, Type::Number, loc);
  n.index = param_index;
  n.text = name;
  return share(std::move(n));
}

NodePtr make_lens_var(int depth, const std::string& name, const SourceLoc& loc) {
  Node n = bare(Op::LensVar, Type::Vec3, loc);
  n.index = depth;
  n.text = name;
  return share(std::move(n));
}

NodePtr make_load(int lightfield_index, const std::string& path, const SourceLoc& loc) {
  Node n = bare(Op::Load, Type::LightField, loc);
  n.index = lightfield_index;
  n.text = path;
  return share(std::move(n));
}

NodePtr make_glsl_ref(Op op, int glsl_index, const std::string& name, const SourceLoc& loc) {
  LF_CHECK(op == Op::WarpGlsl || op == Op::BlendGlsl, "make_glsl_ref() of another op");
  Node n = bare(op, op == Op::WarpGlsl ? Type::Warp : Type::BlendFactor, loc);
  n.index = glsl_index;
  n.text = name;
  return share(std::move(n));
}

NodePtr make_lut(const std::string& path, const SourceLoc& loc) {
  Node n = bare(Op::WarpLut, Type::Warp, loc);
  n.text = path;
  return share(std::move(n));
}

NodePtr make_disk(NodePtr center, NodePtr right, NodePtr up, int samples, const SourceLoc& loc) {
  Node n =
      bare(Op::LensDisk, Type::Lens, loc, {std::move(center), std::move(right), std::move(up)});
  n.number = samples;
  return share(std::move(n));
}

NodePtr make_porter_duff(PorterDuff pd, Type type, const SourceLoc& loc, NodePtr a, NodePtr b) {
  Node n = bare(Op::PorterDuffOp, type, loc, {std::move(a), std::move(b)});
  n.pd = pd;
  return share(std::move(n));
}

NodePtr make_apply(ApplyFn fn, int glsl_index, const std::string& name, Type type,
                   const SourceLoc& loc, NodePtr a, NodePtr b) {
  Node n = bare(Op::Apply, type, loc, {std::move(a), std::move(b)});
  n.apply_fn = fn;
  if (fn == ApplyFn::Glsl) {
    n.index = glsl_index;
    n.text = name;
  }
  return share(std::move(n));
}

NodePtr make_sum(NodePtr lens, NodePtr body, int depth, const std::string& var,
                 const SourceLoc& loc) {
  Node n = bare(Op::Sum, Type::Image, loc, {std::move(lens), std::move(body)});
  n.index = depth;
  n.text = var;
  return share(std::move(n));
}

NodePtr with_kids(const NodePtr& n, std::vector<NodePtr> kids) {
  LF_CHECK(kids.size() == n->kids.size(), "with_kids() with another number of kids");
  if (kids == n->kids) return n;
  auto copy = std::make_shared<Node>(*n);
  copy->kids = std::move(kids);
  return copy;
}

NodePtr with_field(const NodePtr& n, NodePtr field) {
  if (field == n->field_ptr()) return n;
  std::vector<NodePtr> kids = n->kids;
  kids[n->op == Op::Project ? 2 : 0] = std::move(field);
  return with_kids(n, std::move(kids));
}

NodePtr with_operands(const NodePtr& n, NodePtr a, NodePtr b) {
  if (a == n->a_ptr() && b == n->b_ptr()) return n;
  std::vector<NodePtr> kids = n->kids;
  const size_t base = n->op == Op::Composite ? 2 : 0;
  kids[base] = std::move(a);
  kids[base + 1] = std::move(b);
  return with_kids(n, std::move(kids));
}

// ---- Folding ------------------------------------------------------------------------------------

double arithmetic(Op op, double a, double b) {
  switch (op) {
    case Op::Neg:
      return -a;
    case Op::Add:
      return a + b;
    case Op::Sub:
      return a - b;
    case Op::Mul:
      return a * b;
    case Op::Div:
      return a / b;
    default:
      internal_error(__FILE__, __LINE__, std::string("not a number op: ") + op_name(op));
  }
}

Vec3 arithmetic(Op op, const Vec3& a, const Vec3& b, const Vec3& c) {
  switch (op) {
    case Op::Neg:
      return -a;
    case Op::Add:
      return a + b;
    case Op::Sub:
      return a - b;
    case Op::Mul:
      return a * b;
    case Op::Div:
      return a / b.x;  // a vector divided by a number: b broadcast
    case Op::MakeVec3:
      return Vec3(a.x, b.x, c.x);
    default:
      internal_error(__FILE__, __LINE__, std::string("not a vector op: ") + op_name(op));
  }
}

namespace {

bool is_numeric_op(Op op) {
  switch (op) {
    case Op::Neg:
    case Op::Add:
    case Op::Sub:
    case Op::Mul:
    case Op::Div:
    case Op::MakeVec3:
      return true;
    default:
      return false;
  }
}

}  // namespace

NodePtr fold(const NodePtr& node, const lang::SourceText& source) {
  if (!is_numeric_op(node->op)) return node;
  for (const auto& k : node->kids)
    if (!k->is_constant()) return node;

  // A Number operand of a vector operation broadcasts (Number * Vec3).
  auto vec = [](const Node& k) { return k.type == Type::Number ? Vec3(k.number) : k.vec; };
  const auto& kids = node->kids;
  if (node->op == Op::Div && node->rhs().number == 0.0) source.error(node->loc, "division by zero");

  if (node->type == Type::Number) {
    LF_CHECK(node->op != Op::MakeVec3, "MakeVec3 typed as a number");
    double r = arithmetic(node->op, kids[0]->number, kids.size() > 1 ? kids[1]->number : 0.0);
    if (!std::isfinite(r)) source.error(node->loc, "this value is not a finite number");
    return constant(r, node->loc);
  }

  LF_CHECK(node->type == Type::Vec3, "a numeric op that is neither number nor vector");
  Vec3 operands[3] = {Vec3(0.0), Vec3(0.0), Vec3(0.0)};
  for (size_t i = 0; i < kids.size() && i < 3; ++i) operands[i] = vec(*kids[i]);
  Vec3 r = arithmetic(node->op, operands[0], operands[1], operands[2]);
  if (!finite(r)) source.error(node->loc, "this vector is not finite");
  return constant(r, node->loc);
}

// ---- Traversal ----------------------------------------------------------------------------------

NodePtr Mutator::mutate(const NodePtr& n) {
  auto found = done_.find(n.get());
  if (found != done_.end()) return found->second;
  NodePtr result = visit(n);
  done_.emplace(n.get(), result);
  return result;
}

NodePtr Mutator::mutate_kids(const NodePtr& n) {
  std::vector<NodePtr> kids;
  kids.reserve(n->kids.size());
  for (const auto& k : n->kids) kids.push_back(mutate(k));
  return with_kids(n, std::move(kids));
}

// ---- The camera -------------------------------------------------------------------------------

NodePtr inverse_transform(const NodePtr& t) {
  const SourceLoc& loc = t->loc;
  switch (t->op) {
    case Op::Translate:
      return make(Op::Translate, Type::Transform, loc,
                  {make(Op::Neg, Type::Vec3, loc, {t->kids[0]})});
    case Op::Rotate:
      return make(Op::Rotate, Type::Transform, loc,
                  {t->kids[0], make(Op::Neg, Type::Number, loc, {t->kids[1]})});
    case Op::Scale:
      return make(Op::Scale, Type::Transform, loc,
                  {make(Op::Div, Type::Number, loc, {constant(1.0, loc), t->kids[0]})});
    case Op::Compose:
      return make(Op::Compose, Type::Transform, loc,
                  {inverse_transform(t->kids[1]), inverse_transform(t->kids[0])});
    default:
      internal_error(__FILE__, __LINE__,
                     std::string("inverse_transform of a ") + op_name(t->op) + " node");
  }
}

namespace {

class CameraMover : public Mutator {
 public:
  explicit CameraMover(NodePtr motion) : motion_(std::move(motion)) {}

 protected:
  NodePtr visit(const NodePtr& n) override {
    NodePtr m = mutate_kids(n);
    if (m->op != Op::Project || m->field().type != Type::LightField) return m;
    return with_field(m, make(Op::At, Type::LightField, m->field().loc, {m->field_ptr(), motion_}));
  }

 private:
  NodePtr motion_;
};

}  // namespace

NodePtr move_camera(const NodePtr& root, const NodePtr& world_motion) {
  LF_CHECK(world_motion && world_motion->type == Type::Transform, "move_camera: not a transform");
  CameraMover mover(world_motion);
  return mover.mutate(root);
}

// ---- Lowering: warps pushed to the leaves -------------------------------------------------------

namespace {

class PushDown {
 public:
  // n with the ray operations in `above_` (outermost first) pushed into every leaf below it.
  NodePtr push(const NodePtr& n) {
    switch (n->op) {
      case Op::Load:
      case Op::ClearField: {
        // The chain rebuilt around the leaf, innermost first: the nodes keep their places.
        NodePtr r = n;
        for (size_t k = above_.size(); k-- > 0;) r = with_field(above_[k], r);
        return r;
      }
      case Op::At:
      case Op::Warp: {
        above_.push_back(n);
        NodePtr r = push(n->field_ptr());
        above_.pop_back();
        return r;
      }
      default:
        if (!n->is_combiner())
          internal_error(__FILE__, __LINE__, std::string("not a field op: ") + op_name(n->op));
        // warp(A op B, F) = warp(A, F) op warp(B, F); likewise for at.
        NodePtr a = push(n->a_ptr());
        NodePtr b = push(n->b_ptr());
        return with_operands(n, std::move(a), std::move(b));
    }
  }

 private:
  std::vector<NodePtr> above_;
};

}  // namespace

NodePtr push_warps_to_leaves(const NodePtr& field) { return PushDown().push(field); }

bool RayChain::affine(size_t k) const {
  const Node& step = *steps[k];
  return step.op == Op::At || step.warp().op == Op::WarpTransform;
}

bool RayChain::rigid() const {
  for (size_t k = 0; k < steps.size(); ++k)
    if (!affine(k)) return false;
  return true;
}

RayChain ray_chain(const Node& n) {
  RayChain chain;
  const Node* at = &n;
  while (at->op == Op::At || at->op == Op::Warp) {
    chain.steps.push_back(at);
    at = &at->field();
  }
  if (at->op != Op::Load && at->op != Op::ClearField)
    internal_error(__FILE__, __LINE__,
                   std::string("a ray chain that ends in a ") + op_name(at->op) +
                       " node: the field was not lowered with push_warps_to_leaves()");
  chain.leaf = at;
  return chain;
}

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void print_node(const Node& n, std::ostringstream& out) {
  using lang::format_number;
  if (n.op == Op::Constant) {
    if (n.type == Type::Vec3) {
      out << "(vec3 " << format_number(n.vec.x) << " " << format_number(n.vec.y) << " "
          << format_number(n.vec.z) << ")";
    } else {
      out << format_number(n.number);
    }
    return;
  }
  out << "(" << operator_name(n);
  // The attributes that are not kids, in the order scene.hpp documents them.
  switch (n.op) {
    case Op::Param:
      out << " ";
      if (n.text.empty()) {
        out << "#" << n.index;
      } else {
        out << n.text;
      }
      break;
    case Op::LensVar:
    case Op::Sum:
      out << " " << n.text << " " << n.index;
      break;
    case Op::Load:
      out << " " << n.index << " " << quoted(n.text);
      break;
    case Op::WarpLut:
      out << " " << quoted(n.text);
      break;
    case Op::WarpGlsl:
    case Op::BlendGlsl:
      out << " " << n.text;
      break;
    case Op::Apply:
      out << " " << (n.apply_fn == ApplyFn::Glsl ? n.text : apply_fn_name(n.apply_fn));
      break;
    case Op::LensDisk:
      out << " " << format_number(n.number);
      break;
    default:
      break;
  }
  for (const auto& k : n.kids) {
    out << " ";
    print_node(*k, out);
  }
  out << ")";
}

}  // namespace

std::string print(const Node& n) {
  std::ostringstream out;
  print_node(n, out);
  return out.str();
}

}  // namespace lf::ir
