#include "checker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string_view>

#include "lf/error.hpp"

namespace lf::lang {

using ir::Node;
using ir::NodePtr;
using ir::Op;
using ir::Type;

// ---- IR construction ----------------------------------------------------------------------------

namespace {

using ir::constant;
using ir::make;

}  // namespace

namespace {

class FindSymbolic : public ir::Visitor {
 public:
  void visit(const Node& n) override {
    if (found) return;
    if (n.op == Op::Param || n.op == Op::LensVar) {
      found = &n;
      return;
    }
    ir::Visitor::visit(n);
  }
  const Node* found = nullptr;
};

}  // namespace

const Node* first_symbolic(const Node& node) {
  FindSymbolic f;
  f.visit(node);
  return f.found;
}

// ---- The checker --------------------------------------------------------------------------------

namespace {

bool is_field(Type t) { return t == Type::LightField || t == Type::Image || t == Type::Clear; }

// A value of type `got` is usable where `want` is expected: the clear field is both a light
// field and an image.
bool accepts(Type want, Type got) {
  return got == want || (got == Type::Clear && (want == Type::LightField || want == Type::Image));
}

std::string with_article(std::string_view noun) {
  bool vowel = !noun.empty() && std::string_view("aeiou").find(noun[0]) != std::string_view::npos;
  return (vowel ? "an " : "a ") + std::string(noun);
}

std::string a_type(Type t) { return t == Type::Clear ? "clear" : with_article(ir::type_name(t)); }

// How a glsl function of `kind` named `name` is used, for messages about misusing it.
std::string glsl_usage(GlslFunction::Kind kind, const std::string& name) {
  switch (kind) {
    case GlslFunction::Kind::Apply:
      return "apply(" + name + ", A, B)";
    case GlslFunction::Kind::Warp:
      return "warp(L, " + name + ")";
    case GlslFunction::Kind::Blend:
      return "composite(" + name + ", 1, A, B)";
  }
  return name;
}

const char* glsl_kind_name(GlslFunction::Kind kind) {
  switch (kind) {
    case GlslFunction::Kind::Apply:
      return "apply";
    case GlslFunction::Kind::Warp:
      return "warp";
    case GlslFunction::Kind::Blend:
      return "blend";
  }
  return "?";
}

// The built-in apply functions: values only as apply()'s first argument.
const std::map<std::string_view, ir::ApplyFn>& apply_builtins() {
  static const std::map<std::string_view, ir::ApplyFn> table = {
      {"multiply", ir::ApplyFn::Multiply}, {"screen", ir::ApplyFn::Screen},
      {"add", ir::ApplyFn::Add},           {"min", ir::ApplyFn::Min},
      {"max", ir::ApplyFn::Max},
  };
  return table;
}

// Names with a built-in meaning as values (clear, alpha, the apply functions): no declaration or
// lens variable may take them, so that a name never means two things.
bool is_reserved_name(std::string_view name) {
  return name == "clear" || name == "alpha" || apply_builtins().count(name) > 0;
}

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? std::string(sep) : "") + items[i];
  return out;
}

class Checker : public SyntaxVisitor {
 public:
  Checker(const SourceText& source, Scene& scene) : source_(source), scene_(scene) {}

  void check(const Program& program);

  using SyntaxVisitor::visit;

  // Statements: each adds to the scene or to the symbol table.
  void visit(const DeclStmt& s) override;
  void visit(const ParamStmt& s) override;
  void visit(const GlslStmt& s) override;
  void visit(const RenderStmt& s) override;
  void visit(const CameraStmt& s) override;

  // Expressions: each sets result_ to its lowered IR.
  void visit(const NumberExpr& e) override;
  void visit(const StringExpr& e) override;
  void visit(const NameExpr& e) override;
  void visit(const TupleExpr& e) override;
  void visit(const NegExpr& e) override;
  void visit(const BinaryExpr& e) override;
  void visit(const CallExpr& e) override;
  void visit(const SumExpr& e) override;

  // The most arguments built-in `name` takes; none for an unknown or variadic name.
  static std::optional<size_t> most_arguments(const std::string& name);

 private:
  struct Symbol {
    enum class Kind { Value, Param, Glsl };
    Kind kind = Kind::Value;
    NodePtr node;    // Value: the declaration's IR; Param: its Param node
    int index = -1;  // Glsl: into Scene::glsl
    GlslFunction::Kind glsl_kind = GlslFunction::Kind::Apply;
    SourceLoc loc;     // of the declared name
    std::string what;  // for messages: "lightfield", "param", "glsl warp function"
  };

  struct LensScope {
    std::string name;
    SourceLoc loc;
  };

  struct Builtin;
  // A call to a built-in with its arguments bound to the parameters of one of its forms.
  struct Call {
    const CallExpr& expr;
    const Builtin& fn;
    size_t form = 0;
    std::vector<const Expr*> args;  // in the form's parameter order
  };
  using Lowering = NodePtr (Checker::*)(const Call&);
  struct Builtin {
    std::string name;
    // The parameter names of each accepted form; forms differ in their number of parameters.
    std::vector<std::vector<std::string>> forms;
    Lowering lower;
    ir::PorterDuff pd = ir::PorterDuff::Over;  // for the Porter-Duff functions
    bool variadic = false;                     // points(): one or more positional arguments
  };
  static const std::map<std::string, Builtin>& builtins();

  NodePtr lower(const Expr& e) {
    result_.reset();
    e.accept(*this);
    LF_CHECK(result_ != nullptr, "an expression lowered to nothing");
    return std::move(result_);
  }
  NodePtr numeric(Op op, Type type, const SourceLoc& loc, std::vector<NodePtr> kids) {
    return ir::fold(make(op, type, loc, std::move(kids)), source_);
  }

  void check_new_name(const std::string& name, const SourceLoc& loc) const;
  void declare(const std::string& name, const SourceLoc& loc, Symbol symbol);
  const Symbol* symbol(const std::string& name) const {
    auto it = symbols_.find(name);
    return it == symbols_.end() ? nullptr : &it->second;
  }
  int lens_depth(const std::string& name) const;
  [[noreturn]] void undefined(const std::string& name, const SourceLoc& loc);
  Type combine(const SourceLoc& at, const std::string& op, Type a, Type b);
  std::string depends_on(const Node& n) const;
  std::filesystem::path resolve_path(const std::string& path) const;

  // Calls.
  Call bind(const CallExpr& e, const Builtin& fn);
  [[noreturn]] void wrong_count(const CallExpr& e, const Builtin& fn);
  std::string arg_name(const Call& c, size_t i) const;
  NodePtr lower_arg(const Call& c, size_t i, const std::vector<Type>& want);
  [[noreturn]] void wrong_arg(const Call& c, size_t i, const std::vector<Type>& want,
                              const std::string& found);
  NodePtr expect_arg(const Call& c, size_t i, const NodePtr& value, const std::vector<Type>& want);
  NodePtr arg(const Call& c, size_t i, const std::vector<Type>& want) {
    return expect_arg(c, i, lower_arg(c, i, want), want);
  }
  NodePtr field_arg(const Call& c, size_t i) { return arg(c, i, {Type::LightField, Type::Image}); }
  std::string string_arg(const Call& c, size_t i);
  double constant_arg(const Call& c, size_t i);
  void nonzero_axis(const Call& c, size_t i, const Node& axis);
  NodePtr blend_factor(const Call& c, size_t i);

  NodePtr lower_load(const Call& c);
  NodePtr lower_plane(const Call& c);
  NodePtr lower_translate(const Call& c);
  NodePtr lower_rotate(const Call& c);
  NodePtr lower_scale(const Call& c);
  NodePtr lower_cameras(const Call& c);
  // Argument i, which must be a loaded light field or an instance of one (L at T, nested).
  NodePtr instance_arg(const Call& c, size_t i, const char* form);
  NodePtr lower_disk(const Call& c);
  NodePtr lower_points(const Call& c);
  NodePtr lower_transform(const Call& c);
  NodePtr lower_twist(const Call& c);
  NodePtr lower_blend(const Call& c);
  NodePtr lower_lut(const Call& c);
  NodePtr lower_to_light(const Call& c);
  NodePtr lower_warp(const Call& c);
  NodePtr lower_project(const Call& c);
  NodePtr lower_composite(const Call& c);
  NodePtr lower_apply(const Call& c);
  NodePtr lower_porter_duff(const Call& c);
  NodePtr canonical_project(const NodePtr& field, const SourceLoc& loc);

  const SourceText& source_;
  Scene& scene_;
  std::map<std::string, Symbol> symbols_;          // declared so far
  std::map<std::string, SourceLoc> declarations_;  // every declaration in the file, first one
  std::string declaring_;                          // the name whose value is being lowered
  std::vector<LensScope> lens_scopes_;             // enclosing sums, outermost first
  std::map<std::filesystem::path, int> load_index_;
  NodePtr result_;
};

// ---- statements -------------------------------------------------------------------------------

void Checker::check(const Program& program) {
  // Every declared name, so that a use before its declaration is told apart from a typo.
  for (const auto& s : program.statements) {
    const std::string* name = nullptr;
    const SourceLoc* loc = nullptr;
    if (const auto* d = s->as<DeclStmt>()) name = &d->name, loc = &d->name_loc;
    if (const auto* p = s->as<ParamStmt>()) name = &p->name, loc = &p->name_loc;
    if (const auto* g = s->as<GlslStmt>()) name = &g->function.name, loc = &g->function.loc;
    if (name) declarations_.emplace(*name, *loc);
  }
  for (const auto& s : program.statements) s->accept(*this);
  LF_CHECK(scene_.render != nullptr, "the parser let a scene without 'render' through");
  // Wherever the statements stand, the camera moves the render expression's projections.
  if (scene_.camera)
    scene_.render = ir::move_camera(scene_.render, ir::inverse_transform(scene_.camera));
}

void Checker::declare(const std::string& name, const SourceLoc& loc, Symbol symbol) {
  symbol.loc = loc;
  auto [it, fresh] = symbols_.emplace(name, std::move(symbol));
  LF_CHECK(fresh, "declare() of a name already declared");
}

void Checker::check_new_name(const std::string& name, const SourceLoc& loc) const {
  if (is_reserved_name(name))
    source_.error(loc, "'" + name + "' is a built-in name; choose another name");
  if (const Symbol* previous = symbol(name))
    source_.error(loc, "redeclaration of '" + name + "'", previous->loc,
                  "'" + name + "' was first declared here");
}

void Checker::visit(const DeclStmt& s) {
  check_new_name(s.name, s.name_loc);
  declaring_ = s.name;
  NodePtr value = lower(*s.value);
  declaring_.clear();
  if (!accepts(s.type, value->type)) {
    std::string message = "'" + s.name + "' is declared as " + with_article(s.keyword) +
                          ", but its value is " + a_type(value->type);
    if (s.type == Type::Image && value->type == Type::LightField)
      message += ": project it first, with project(...)";
    source_.error(s.value->loc, message);
  }
  if (value->op == Op::Load && scene_.lightfields[size_t(value->lightfield_index())].name.empty())
    scene_.lightfields[size_t(value->lightfield_index())].name = s.name;
  Symbol sym;
  sym.node = value;
  sym.what = s.keyword;
  declare(s.name, s.name_loc, std::move(sym));
}

void Checker::visit(const ParamStmt& s) {
  check_new_name(s.name, s.name_loc);

  // The default, and the bounds, must be numbers known now: they set the param's slider.
  auto constant_number = [&](const Expr& e, const std::string& what) {
    declaring_ = s.name;
    NodePtr v = lower(e);
    declaring_.clear();
    if (v->type != Type::Number)
      source_.error(e.loc,
                    what + " of param '" + s.name + "' must be a number, found " + a_type(v->type));
    if (!v->is_constant())
      source_.error(
          e.loc, what + " of param '" + s.name + "' must be a constant, but it " + depends_on(*v));
    return v->number;
  };
  ParamDecl decl;
  decl.name = s.name;
  decl.loc = s.name_loc;
  decl.value = constant_number(*s.value, "the default");
  if (s.min) {
    decl.min = constant_number(*s.min, "the lower bound");
    decl.max = constant_number(*s.max, "the upper bound");
    const std::string range = format_range(*decl.min, *decl.max);
    if (*decl.min > *decl.max)
      source_.error(s.range_loc, "the range " + range + " of param '" + s.name +
                                     "' is empty: its lower bound is above its upper bound");
    if (decl.value < *decl.min || decl.value > *decl.max)
      source_.error(s.value->loc, "the default " + format_number(decl.value) + " of param '" +
                                      s.name + "' is outside its range " + range);
  }

  NodePtr n = ir::make_param(int(scene_.params.size()), s.name, s.name_loc);
  scene_.params.push_back(std::move(decl));
  Symbol sym;
  sym.kind = Symbol::Kind::Param;
  sym.node = std::move(n);
  sym.what = "param";
  declare(s.name, s.name_loc, std::move(sym));
}

void Checker::visit(const GlslStmt& s) {
  const GlslFunction& f = s.function;
  check_new_name(f.name, f.loc);
  Symbol sym;
  sym.kind = Symbol::Kind::Glsl;
  sym.index = int(scene_.glsl.size());
  sym.glsl_kind = f.kind;
  sym.what = std::string("glsl ") + glsl_kind_name(f.kind) + " function";
  scene_.glsl.push_back(f);
  declare(f.name, f.loc, std::move(sym));
}

void Checker::visit(const RenderStmt& s) {
  NodePtr e = lower(*s.expr);
  scene_.render_loc = s.expr->loc;
  if (e->type == Type::LightField) {
    // A light field alone is seen through the canonical pinhole, as project(L) would be.
    e = canonical_project(e, s.expr->loc);
    scene_.implicit_project = true;
  } else if (e->type != Type::Image && e->type != Type::Clear) {
    source_.error(s.expr->loc, "the render expression must be an image or a light field, found " +
                                   a_type(e->type));
  }
  scene_.render = e;
}

void Checker::visit(const CameraStmt& s) {
  NodePtr t = lower(*s.expr);
  if (t->type != Type::Transform)
    source_.error(s.expr->loc,
                  "the camera must be a transform, such as 'camera translate(0, 0, "
                  "1) * rotate(axis: (0, 1, 0), degrees: 10)', found " +
                      a_type(t->type));
  scene_.camera = t;
  scene_.camera_loc = s.expr->loc;
  scene_.camera_begin = s.begin;
  scene_.camera_end = s.end;
}

// ---- names ------------------------------------------------------------------------------------

int Checker::lens_depth(const std::string& name) const {
  for (size_t d = lens_scopes_.size(); d-- > 0;)
    if (lens_scopes_[d].name == name) return int(d);
  return -1;
}

void Checker::undefined(const std::string& name, const SourceLoc& loc) {
  if (name == declaring_)
    source_.error(loc, "'" + name + "' cannot be used in its own declaration");
  auto later = declarations_.find(name);
  if (later != declarations_.end())
    source_.error(loc, "'" + name + "' is used before its declaration", later->second,
                  "'" + name + "' is declared here");
  std::vector<std::string> candidates = {"clear"};
  for (const auto& [n, sym] : symbols_) candidates.push_back(n);
  for (const auto& scope : lens_scopes_) candidates.push_back(scope.name);
  std::string message = "undefined name '" + name + "'";
  std::string guess = closest_name(name, candidates);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  source_.error(loc, message);
}

void Checker::visit(const NameExpr& e) {
  if (int depth = lens_depth(e.name); depth >= 0) {
    result_ = ir::make_lens_var(depth, e.name, e.loc);
    return;
  }
  if (const Symbol* sym = symbol(e.name)) {
    if (sym->kind != Symbol::Kind::Glsl) {
      result_ = sym->node;  // declarations are shared subtrees
      return;
    }
    switch (sym->glsl_kind) {
      case GlslFunction::Kind::Warp: {
        // A glsl warp function is a warp value, usable wherever a warp is.
        result_ = ir::make_glsl_ref(Op::WarpGlsl, sym->index, e.name, e.loc);
        return;
      }
      case GlslFunction::Kind::Blend:
        source_.error(e.loc, "'" + e.name +
                                 "' is a glsl blend function: it can only be a factor of "
                                 "composite(), as in " +
                                 glsl_usage(sym->glsl_kind, e.name));
      case GlslFunction::Kind::Apply:
        source_.error(e.loc, "'" + e.name +
                                 "' is a glsl apply function: it can only be the first "
                                 "argument of apply(), as in " +
                                 glsl_usage(sym->glsl_kind, e.name));
    }
  }
  if (e.name == "clear") {
    result_ = make(Op::ClearField, Type::Clear, e.loc);
    return;
  }
  if (e.name == "alpha")
    source_.error(e.loc,
                  "'alpha' can only be a factor of composite(), as in "
                  "composite(1, 1-alpha, A, B)");
  if (apply_builtins().count(e.name))
    source_.error(e.loc, "'" + e.name +
                             "' is a built-in apply function: it can only be the first argument "
                             "of apply(), as in apply(" +
                             e.name + ", A, B)");
  if (builtins().count(e.name))
    source_.error(e.loc, "'" + e.name + "' is a function: call it, as in " + e.name + "(...)");
  undefined(e.name, e.loc);
}

// ---- literals and arithmetic ------------------------------------------------------------------

void Checker::visit(const NumberExpr& e) { result_ = constant(e.value, e.loc); }

void Checker::visit(const StringExpr& e) {
  source_.error(e.loc, "a string can only be the path given to load() or lut()");
}

void Checker::visit(const TupleExpr& e) {
  if (e.elements.size() != 3)
    source_.error(e.loc, "a point or vector has 3 coordinates (x, y, z); this tuple has " +
                             std::to_string(e.elements.size()));
  std::vector<NodePtr> xyz;
  for (size_t i = 0; i < 3; ++i) {
    NodePtr v = lower(*e.elements[i]);
    if (v->type != Type::Number)
      source_.error(e.elements[i]->loc, "coordinate " + std::to_string(i + 1) +
                                            " of the tuple must be a number, found " +
                                            a_type(v->type));
    xyz.push_back(std::move(v));
  }
  result_ = numeric(Op::MakeVec3, Type::Vec3, e.loc, std::move(xyz));
}

void Checker::visit(const NegExpr& e) {
  NodePtr x = lower(*e.operand);
  if (x->type != Type::Number && x->type != Type::Vec3)
    source_.error(SourceLoc{e.loc.line, e.loc.column, 1},
                  "operator '-' cannot take " + std::string(ir::type_name(x->type)));
  result_ = numeric(Op::Neg, x->type, e.loc, {x});
}

Type Checker::combine(const SourceLoc& at, const std::string& op, Type a, Type b) {
  if (!is_field(a) || !is_field(b))
    source_.error(at, op + " cannot take " + ir::type_name(a) + " and " + ir::type_name(b));
  if (a == Type::Clear) return b;
  if (b == Type::Clear || a == b) return a;
  source_.error(at, "cannot combine a lightfield and an image: project the light field first");
}

void Checker::visit(const BinaryExpr& e) {
  NodePtr a = lower(*e.lhs);
  NodePtr b = lower(*e.rhs);
  const Type ta = a->type, tb = b->type;
  const std::string op = std::string("operator '") + binary_op_spelling(e.op) + "'";
  const auto fail = [&](const std::string& hint = "") {
    source_.error(e.op_loc,
                  op + " cannot take " + ir::type_name(ta) + " and " + ir::type_name(tb) + hint);
  };
  const bool numbers = ta == Type::Number && tb == Type::Number;
  const bool vectors = ta == Type::Vec3 && tb == Type::Vec3;
  const bool fields = is_field(ta) && is_field(tb);

  switch (e.op) {
    case BinaryOp::Add:
    case BinaryOp::Sub:
      if (numbers || vectors) {
        result_ = numeric(e.op == BinaryOp::Add ? Op::Add : Op::Sub, ta, e.op_loc, {a, b});
      } else if (e.op == BinaryOp::Add && fields) {
        result_ = ir::make_porter_duff(ir::PorterDuff::Plus, combine(e.op_loc, op, ta, tb),
                                       e.op_loc, a, b);
      } else {
        fail();
      }
      return;
    case BinaryOp::Mul:
      if (numbers) {
        result_ = numeric(Op::Mul, Type::Number, e.op_loc, {a, b});
      } else if ((ta == Type::Number || ta == Type::Vec3) &&
                 (tb == Type::Number || tb == Type::Vec3)) {
        result_ = numeric(Op::Mul, Type::Vec3, e.op_loc, {a, b});
      } else if (ta == Type::Transform && tb == Type::Transform) {
        result_ = make(Op::Compose, Type::Transform, e.op_loc, {a, b});
      } else if (fields) {
        result_ = make(Op::Multiply, combine(e.op_loc, op, ta, tb), e.op_loc, {a, b});
      } else {
        fail();
      }
      return;
    case BinaryOp::Div:
      if (tb != Type::Number || (ta != Type::Number && ta != Type::Vec3)) fail();
      if (b->is_constant() && b->number == 0.0) source_.error(e.op_loc, "division by zero");
      result_ = numeric(Op::Div, ta, e.op_loc, {a, b});
      return;
    case BinaryOp::At:
      if ((ta != Type::LightField && ta != Type::Clear) || tb != Type::Transform)
        fail(ta == Type::Image && tb == Type::Transform
                 ? ": 'at' places a light field; place it before projecting"
                 : "");
      result_ = make(Op::At, ta, e.op_loc, {a, b});
      return;
    case BinaryOp::Over:
    case BinaryOp::In:
    case BinaryOp::Out:
    case BinaryOp::Atop:
    case BinaryOp::Xor: {
      static const std::map<BinaryOp, ir::PorterDuff> pd = {{BinaryOp::Over, ir::PorterDuff::Over},
                                                            {BinaryOp::In, ir::PorterDuff::In},
                                                            {BinaryOp::Out, ir::PorterDuff::Out},
                                                            {BinaryOp::Atop, ir::PorterDuff::Atop},
                                                            {BinaryOp::Xor, ir::PorterDuff::Xor}};
      result_ = ir::make_porter_duff(pd.at(e.op), combine(e.op_loc, op, ta, tb), e.op_loc, a, b);
      return;
    }
  }
}

// ---- sum ----------------------------------------------------------------------------------------

void Checker::visit(const SumExpr& e) {
  NodePtr lens = lower(*e.lens);
  if (lens->type != Type::Lens)
    source_.error(e.lens->loc,
                  "the lens of sum() must be a lens (cameras(), disk() or points()), "
                  "found " +
                      a_type(lens->type));

  // The lens variable shadows nothing: a second meaning for a name is a trap in a scene file.
  if (is_reserved_name(e.var))
    source_.error(e.var_loc, "'" + e.var + "' is a built-in name; choose another name");
  if (auto decl = declarations_.find(e.var); decl != declarations_.end())
    source_.error(e.var_loc,
                  "lens variable '" + e.var +
                      "' has the name of a declaration; choose "
                      "another name",
                  decl->second, "'" + e.var + "' is declared here");
  if (int outer = lens_depth(e.var); outer >= 0)
    source_.error(e.var_loc,
                  "lens variable '" + e.var +
                      "' is already bound by an enclosing sum; "
                      "choose another name",
                  lens_scopes_[size_t(outer)].loc, "the enclosing sum binds it here");

  const int depth = int(lens_scopes_.size());
  lens_scopes_.push_back({e.var, e.var_loc});
  NodePtr body = lower(*e.body);
  lens_scopes_.pop_back();

  if (body->type != Type::Image && body->type != Type::Clear) {
    std::string message = "the body of sum() must be an image, found " + a_type(body->type);
    if (body->type == Type::LightField)
      message += ": project it through the lens point, as in project(" + e.var + ", screen, L)";
    source_.error(e.body->loc, message);
  }
  result_ = ir::make_sum(lens, body, depth, e.var, e.loc);
}

// ---- calls --------------------------------------------------------------------------------------

void Checker::visit(const CallExpr& e) {
  auto it = builtins().find(e.callee);
  if (it == builtins().end()) {
    if (const Symbol* sym = symbol(e.callee)) {
      std::string message = "'" + e.callee + "' is " + with_article(sym->what);
      message += sym->kind == Symbol::Kind::Glsl ? ": it is not called but passed by name, as in " +
                                                       glsl_usage(sym->glsl_kind, e.callee)
                                                 : ", not a function";
      source_.error(e.callee_loc, message);
    }
    if (lens_depth(e.callee) >= 0)
      source_.error(e.callee_loc, "'" + e.callee + "' is a lens variable, not a function");
    std::vector<std::string> names;
    for (const auto& [name, fn] : builtins()) names.push_back(name);
    std::string message = "unknown function '" + e.callee + "'";
    std::string guess = closest_name(e.callee, names);
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    source_.error(e.callee_loc, message);
  }
  const Builtin& fn = it->second;
  Call call = bind(e, fn);
  result_ = (this->*fn.lower)(call);
}

void Checker::wrong_count(const CallExpr& e, const Builtin& fn) {
  std::vector<std::string> forms;
  for (const auto& f : fn.forms) {
    if (f.empty()) {
      forms.push_back("no arguments");
    } else {
      forms.push_back(std::to_string(f.size()) + (f.size() == 1 ? " argument (" : " arguments (") +
                      join(f, ", ") + ")");
    }
  }
  source_.error(e.callee_loc, fn.name + "() takes " + join(forms, " or ") + ", found " +
                                  std::to_string(e.args.size()));
}

Checker::Call Checker::bind(const CallExpr& e, const Builtin& fn) {
  Call call{e, fn, 0, {}};
  const std::string what = fn.name + "()";
  bool named = false;
  for (const auto& a : e.args) {
    if (!a.name.empty()) {
      named = true;
    } else if (named) {
      source_.error(a.value->loc, "positional argument after a named one in the call to " + what +
                                      ": name it too, or move it first");
    }
  }

  if (fn.variadic) {
    for (const auto& a : e.args)
      if (!a.name.empty())
        source_.error(a.name_loc,
                      what + " takes only positional arguments, found '" + a.name + ":'");
    if (e.args.empty()) source_.error(e.callee_loc, what + " needs at least one argument");
    for (const auto& a : e.args) call.args.push_back(a.value.get());
    return call;
  }

  // Forms differ in arity; with a single form, missing named arguments are reported by name.
  if (fn.forms.size() > 1) {
    auto form = std::find_if(fn.forms.begin(), fn.forms.end(),
                             [&](const auto& f) { return f.size() == e.args.size(); });
    if (form == fn.forms.end()) wrong_count(e, fn);
    call.form = size_t(form - fn.forms.begin());
  }
  const std::vector<std::string>& params = fn.forms[call.form];
  if (e.args.size() > params.size() || (!named && e.args.size() != params.size()))
    wrong_count(e, fn);

  call.args.assign(params.size(), nullptr);
  std::vector<SourceLoc> given(params.size());
  for (size_t i = 0; i < e.args.size(); ++i) {
    const CallArg& a = e.args[i];
    size_t slot = i;
    SourceLoc loc = a.value->loc;
    if (!a.name.empty()) {
      auto p = std::find(params.begin(), params.end(), a.name);
      if (p == params.end()) {
        std::string message = what + " has no argument '" + a.name + "'";
        std::string guess = closest_name(a.name, params);
        message += guess.empty() ? " (its arguments are " + join(params, ", ") + ")"
                                 : "; did you mean '" + guess + "'?";
        source_.error(a.name_loc, message);
      }
      slot = size_t(p - params.begin());
      loc = a.name_loc;
    }
    if (call.args[slot])
      source_.error(loc, "argument '" + params[slot] + "' of " + what + " is given twice",
                    given[slot], "it is first given here");
    call.args[slot] = a.value.get();
    given[slot] = loc;
  }
  for (size_t i = 0; i < params.size(); ++i)
    if (!call.args[i])
      source_.error(e.callee_loc, what + " is missing argument '" + params[i] + "'");
  return call;
}

std::string Checker::arg_name(const Call& c, size_t i) const {
  if (c.fn.variadic) return "argument " + std::to_string(i + 1) + " of " + c.fn.name + "()";
  return "argument '" + c.fn.forms[c.form][i] + "' of " + c.fn.name + "()";
}

NodePtr Checker::lower_arg(const Call& c, size_t i, const std::vector<Type>& want) {
  // A glsl blend or apply function is not a value: say which argument wanted what.
  if (const auto* name = c.args[i]->as<NameExpr>(); name && lens_depth(name->name) < 0) {
    const Symbol* sym = symbol(name->name);
    if (sym && sym->kind == Symbol::Kind::Glsl && sym->glsl_kind != GlslFunction::Kind::Warp)
      wrong_arg(c, i, want, "'" + name->name + "', " + with_article(sym->what));
  }
  return lower(*c.args[i]);
}

void Checker::wrong_arg(const Call& c, size_t i, const std::vector<Type>& want,
                        const std::string& found) {
  std::vector<std::string> names;
  for (Type t : want) names.push_back(a_type(t));
  source_.error(c.args[i]->loc,
                arg_name(c, i) + " must be " + join(names, " or ") + ", found " + found);
}

NodePtr Checker::expect_arg(const Call& c, size_t i, const NodePtr& value,
                            const std::vector<Type>& want) {
  for (Type t : want)
    if (accepts(t, value->type)) return value;
  wrong_arg(c, i, want, a_type(value->type));
}

std::string Checker::string_arg(const Call& c, size_t i) {
  const auto* s = c.args[i]->as<StringExpr>();
  if (!s) {
    NodePtr v = lower(*c.args[i]);
    source_.error(c.args[i]->loc, arg_name(c, i) + " must be a string, found " + a_type(v->type));
  }
  if (s->value.empty()) source_.error(s->loc, arg_name(c, i) + " must not be empty");
  return s->value;
}

std::string Checker::depends_on(const Node& n) const {
  const Node* sym = first_symbolic(n);
  LF_CHECK(sym != nullptr, "depends_on() of a constant");
  return sym->op == Op::Param ? "depends on param '" + sym->text + "'"
                              : "depends on lens variable '" + sym->text + "'";
}

double Checker::constant_arg(const Call& c, size_t i) {
  NodePtr v = arg(c, i, {Type::Number});
  if (!v->is_constant())
    source_.error(c.args[i]->loc, arg_name(c, i) + " must be a constant, but it " + depends_on(*v));
  return v->number;
}

void Checker::nonzero_axis(const Call& c, size_t i, const Node& axis) {
  if (axis.is_constant() && axis.vec == Vec3(0.0))
    source_.error(c.args[i]->loc, arg_name(c, i) + " must not be the zero vector");
}

std::filesystem::path Checker::resolve_path(const std::string& path) const {
  std::filesystem::path p(path);
  if (p.is_relative()) p = scene_.file.parent_path() / p;
  return p.lexically_normal();
}

NodePtr Checker::lower_load(const Call& c) {
  std::filesystem::path path = resolve_path(string_arg(c, 0));
  auto [it, fresh] = load_index_.emplace(path, int(scene_.lightfields.size()));
  if (fresh) scene_.lightfields.push_back(LightFieldDecl{"", path, c.expr.loc});
  return ir::make_load(it->second, path.string(), c.expr.loc);
}

NodePtr Checker::lower_plane(const Call& c) {
  return make(Op::MakePlane, Type::Plane, c.expr.loc,
              {arg(c, 0, {Type::Vec3}), arg(c, 1, {Type::Vec3}), arg(c, 2, {Type::Vec3})});
}

NodePtr Checker::lower_translate(const Call& c) {
  NodePtr offset;
  if (c.form == 0) {
    offset = arg(c, 0, {Type::Vec3});
  } else {
    offset =
        numeric(Op::MakeVec3, Type::Vec3, c.expr.loc,
                {arg(c, 0, {Type::Number}), arg(c, 1, {Type::Number}), arg(c, 2, {Type::Number})});
  }
  return make(Op::Translate, Type::Transform, c.expr.loc, {offset});
}

NodePtr Checker::lower_rotate(const Call& c) {
  NodePtr axis = arg(c, 0, {Type::Vec3});
  nonzero_axis(c, 0, *axis);
  return make(Op::Rotate, Type::Transform, c.expr.loc, {axis, arg(c, 1, {Type::Number})});
}

NodePtr Checker::lower_scale(const Call& c) {
  NodePtr s = arg(c, 0, {Type::Number});
  if (s->is_constant() && s->number == 0.0)
    source_.error(c.args[0]->loc, arg_name(c, 0) +
                                      " must not be 0: the transform would have no "
                                      "inverse");
  return make(Op::Scale, Type::Transform, c.expr.loc, {s});
}

NodePtr Checker::instance_arg(const Call& c, size_t i, const char* form) {
  NodePtr l = arg(c, i, {Type::LightField});
  const Node* n = l.get();
  while (n->op == Op::At) n = &n->field();
  if (n->op != Op::Load) {
    std::string found = n->op == Op::PorterDuffOp ? std::string("'") + ir::operator_name(*n) + "'"
                        : n->op == Op::ClearField ? std::string("clear")
                                                  : std::string(ir::operator_name(*n)) + "()";
    std::string message = form;
    message += " needs a loaded light field or an instance of one (L at T), found the result of ";
    message += found;
    source_.error(c.args[i]->loc, message);
  }
  return l;
}

NodePtr Checker::lower_cameras(const Call& c) {
  // The cameras of an instance are the loaded light field's, moved by its transforms.
  return make(Op::LensCameras, Type::Lens, c.expr.loc, {instance_arg(c, 0, "cameras()")});
}

NodePtr Checker::lower_disk(const Call& c) {
  NodePtr center = arg(c, 0, {Type::Vec3});
  NodePtr right = arg(c, 1, {Type::Vec3});
  NodePtr up = arg(c, 2, {Type::Vec3});
  double samples = constant_arg(c, 3);
  if (!(samples >= 1 && samples <= 65536 && samples == std::floor(samples)))
    source_.error(c.args[3]->loc, arg_name(c, 3) +
                                      " must be a whole number from 1 to 65536, "
                                      "found " +
                                      format_number(samples));
  return ir::make_disk(center, right, up, int(samples), c.expr.loc);
}

NodePtr Checker::lower_points(const Call& c) {
  std::vector<NodePtr> points;
  for (size_t i = 0; i < c.args.size(); ++i) points.push_back(arg(c, i, {Type::Vec3}));
  return make(Op::LensPoints, Type::Lens, c.expr.loc, std::move(points));
}

NodePtr Checker::lower_transform(const Call& c) {
  return make(Op::WarpTransform, Type::Warp, c.expr.loc, {arg(c, 0, {Type::Transform})});
}

NodePtr Checker::lower_twist(const Call& c) {
  NodePtr axis = arg(c, 0, {Type::Vec3});
  nonzero_axis(c, 0, *axis);
  return make(Op::WarpTwist, Type::Warp, c.expr.loc,
              {axis, arg(c, 1, {Type::Vec3}), arg(c, 2, {Type::Number})});
}

NodePtr Checker::lower_blend(const Call& c) {
  return make(Op::WarpBlend, Type::Warp, c.expr.loc,
              {arg(c, 0, {Type::Warp}), arg(c, 1, {Type::Warp}), arg(c, 2, {Type::Vec3}),
               arg(c, 3, {Type::Vec3})});
}

NodePtr Checker::lower_lut(const Call& c) {
  return ir::make_lut(resolve_path(string_arg(c, 0)).string(), c.expr.loc);
}

NodePtr Checker::lower_to_light(const Call& c) {
  // The receiver gives its ST plane, placed by its transforms: a light field or an instance.
  return make(Op::WarpToLight, Type::Warp, c.expr.loc,
              {arg(c, 0, {Type::Vec3}), instance_arg(c, 1, "to_light()'s receiver")});
}

NodePtr Checker::lower_warp(const Call& c) {
  NodePtr a = arg(c, 0, {Type::LightField});
  NodePtr f = arg(c, 1, {Type::Warp});
  return make(Op::Warp, a->type, c.expr.loc, {a, f});
}

NodePtr Checker::canonical_project(const NodePtr& field, const SourceLoc& loc) {
  NodePtr eye = constant(Vec3(0.0), loc);
  NodePtr screen = make(
      Op::MakePlane, Type::Plane, loc,
      {constant(Vec3(0, 0, -1), loc), constant(Vec3(1, 0, 0), loc), constant(Vec3(0, 1, 0), loc)});
  return make(Op::Project, Type::Image, loc, {eye, screen, field});
}

NodePtr Checker::lower_project(const Call& c) {
  const size_t field = c.form == 0 ? 0 : 2;
  NodePtr eye, screen;
  if (c.form == 1) {
    eye = arg(c, 0, {Type::Vec3});
    screen = arg(c, 1, {Type::Plane});
  }
  NodePtr a = lower_arg(c, field, {Type::LightField});
  if (a->type == Type::Image)
    wrong_arg(c, field, {Type::LightField}, "an image (it is projected already)");
  expect_arg(c, field, a, {Type::LightField});
  if (c.form == 0) return canonical_project(a, c.expr.loc);
  return make(Op::Project, Type::Image, c.expr.loc, {eye, screen, a});
}

NodePtr Checker::blend_factor(const Call& c, size_t i) {
  // The factors are a closed set of forms, recognised as written rather than evaluated.
  const Expr& e = *c.args[i];
  auto factor = [&](Op op) { return make(op, Type::BlendFactor, e.loc); };
  auto is_alpha = [&](const Expr& x) {
    const auto* n = x.as<NameExpr>();
    return n && n->name == "alpha";
  };
  if (const auto* n = e.as<NumberExpr>()) {
    if (n->value == 0.0) return factor(Op::BlendZero);
    if (n->value == 1.0) return factor(Op::BlendOne);
  }
  if (is_alpha(e)) return factor(Op::BlendAlpha);
  if (const auto* b = e.as<BinaryExpr>(); b && b->op == BinaryOp::Sub && is_alpha(*b->rhs)) {
    const auto* one = b->lhs->as<NumberExpr>();
    if (one && one->value == 1.0) return factor(Op::BlendOneMinusAlpha);
  }
  std::string found = quote(source_.text_at(e.loc));
  if (const auto* n = e.as<NameExpr>()) {
    if (const Symbol* sym = symbol(n->name)) {
      if (sym->kind == Symbol::Kind::Glsl && sym->glsl_kind == GlslFunction::Kind::Blend) {
        return ir::make_glsl_ref(Op::BlendGlsl, sym->index, n->name, e.loc);
      }
      found += ", " + with_article(sym->what);
    }
  }
  source_.error(
      e.loc,
      arg_name(c, i) + " must be 0, 1, alpha, 1-alpha or a glsl blend function, found " + found);
}

NodePtr Checker::lower_composite(const Call& c) {
  NodePtr fa = blend_factor(c, 0);
  NodePtr fb = blend_factor(c, 1);
  NodePtr a = field_arg(c, 2);
  NodePtr b = field_arg(c, 3);
  Type t = combine(c.expr.callee_loc, "composite()", a->type, b->type);
  return make(Op::Composite, t, c.expr.loc, {fa, fb, a, b});
}

NodePtr Checker::lower_apply(const Call& c) {
  const Expr& f = *c.args[0];
  ir::ApplyFn fn = ir::ApplyFn::Multiply;
  int glsl_index = -1;
  std::string glsl_name;
  std::string found = quote(source_.text_at(f.loc));
  bool ok = false;
  if (const auto* name = f.as<NameExpr>()) {
    const Symbol* sym = symbol(name->name);
    if (sym && sym->kind == Symbol::Kind::Glsl && sym->glsl_kind == GlslFunction::Kind::Apply) {
      fn = ir::ApplyFn::Glsl;
      glsl_index = sym->index;
      glsl_name = name->name;
      ok = true;
    } else if (auto builtin = apply_builtins().find(name->name);
               builtin != apply_builtins().end()) {
      fn = builtin->second;
      ok = true;
    } else if (sym) {
      found += ", " + with_article(sym->what);
    }
  }
  if (!ok)
    source_.error(f.loc, arg_name(c, 0) +
                             " must be multiply, screen, add, min, max or a glsl apply function, "
                             "found " +
                             found);
  NodePtr a = field_arg(c, 1);
  NodePtr b = field_arg(c, 2);
  Type type = combine(c.expr.callee_loc, "apply()", a->type, b->type);
  return ir::make_apply(fn, glsl_index, glsl_name, type, c.expr.loc, a, b);
}

NodePtr Checker::lower_porter_duff(const Call& c) {
  const ir::PorterDuff pd = c.fn.pd;
  if (c.args.empty()) return make(Op::ClearField, Type::Clear, c.expr.loc);  // clear()
  NodePtr a, b;
  if (c.args.size() == 1) {
    // copy(A) and dest(B): the operand the operator ignores is still there, as the clear field.
    NodePtr only = field_arg(c, 0);
    NodePtr none = make(Op::ClearField, Type::Clear, c.expr.loc);
    a = pd == ir::PorterDuff::Dest ? none : only;
    b = pd == ir::PorterDuff::Dest ? only : none;
  } else {
    a = field_arg(c, 0);
    b = field_arg(c, 1);
  }
  return ir::make_porter_duff(pd, combine(c.expr.callee_loc, c.fn.name + "()", a->type, b->type),
                              c.expr.loc, a, b);
}

const std::map<std::string, Checker::Builtin>& Checker::builtins() {
  static const std::map<std::string, Builtin> table = [] {
    // Parameter names are those of the language reference, lower-cased.
    std::vector<Builtin> list = {
        {"load", {{"path"}}, &Checker::lower_load},
        {"plane", {{"center", "right", "up"}}, &Checker::lower_plane},
        {"translate", {{"offset"}, {"x", "y", "z"}}, &Checker::lower_translate},
        {"rotate", {{"axis", "degrees"}}, &Checker::lower_rotate},
        {"scale", {{"s"}}, &Checker::lower_scale},
        {"cameras", {{"l"}}, &Checker::lower_cameras},
        {"disk", {{"center", "right", "up", "samples"}}, &Checker::lower_disk},
        {"points", {{}}, &Checker::lower_points, ir::PorterDuff::Over, true},
        {"transform", {{"t"}}, &Checker::lower_transform},
        {"twist", {{"axis", "origin", "degrees_per_metre"}}, &Checker::lower_twist},
        {"blend", {{"f1", "f2", "w1", "w2"}}, &Checker::lower_blend},
        {"lut", {{"path"}}, &Checker::lower_lut},
        {"to_light", {{"light", "receiver"}}, &Checker::lower_to_light},
        {"warp", {{"a", "f"}}, &Checker::lower_warp},
        {"project", {{"a"}, {"eye", "screen", "a"}}, &Checker::lower_project},
        {"composite", {{"fa", "fb", "a", "b"}}, &Checker::lower_composite},
        {"apply", {{"f", "a", "b"}}, &Checker::lower_apply},
    };
    // The Porter-Duff operators as functions, all twelve and plus.
    using PD = ir::PorterDuff;
    const std::vector<std::string> ab = {"a", "b"};
    list.push_back({"clear", {{}, ab}, &Checker::lower_porter_duff, PD::Clear});
    list.push_back({"copy", {{"a"}, ab}, &Checker::lower_porter_duff, PD::Copy});
    list.push_back({"dest", {{"b"}, ab}, &Checker::lower_porter_duff, PD::Dest});
    for (PD pd : {PD::Over, PD::DestOver, PD::In, PD::DestIn, PD::Out, PD::DestOut, PD::Atop,
                  PD::DestAtop, PD::Xor, PD::Plus})
      list.push_back({ir::porter_duff_name(pd), {ab}, &Checker::lower_porter_duff, pd});
    std::map<std::string, Builtin> by_name;
    for (auto& b : list) by_name.emplace(b.name, std::move(b));
    return by_name;
  }();
  return table;
}

std::optional<size_t> Checker::most_arguments(const std::string& name) {
  auto it = builtins().find(name);
  if (it == builtins().end() || it->second.variadic) return std::nullopt;
  size_t most = 0;
  for (const auto& form : it->second.forms) most = std::max(most, form.size());
  return most;
}

}  // namespace

std::optional<size_t> builtin_most_arguments(const std::string& name) {
  return Checker::most_arguments(name);
}

void check_program(const Program& program, const SourceText& source, Scene& scene) {
  Checker(source, scene).check(program);
}

}  // namespace lf::lang
