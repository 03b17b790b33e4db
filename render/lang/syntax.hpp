// The scene language's syntax tree: what the parser read, before names and types mean anything.
//
// Nodes are immutable once built and carry their SourceLoc, so every later diagnostic can point
// at the form it is about. As in Halide's IR, each node has a kind tag and
// accept(); SyntaxVisitor recurses into every child by default, so a pass (the printer, the
// checker) overrides only the nodes it cares about.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ir.hpp"
#include "lf/scene.hpp"

namespace lf::lang {

class SyntaxVisitor;

// ---- Expressions ------------------------------------------------------------------------------

enum class ExprKind { Number, String, Name, Tuple, Neg, Binary, Call, Sum };

struct Expr {
  virtual ~Expr() = default;
  virtual void accept(SyntaxVisitor& v) const = 0;

  // The node as a T when it is one, else null.
  template <typename T>
  const T* as() const {
    return kind == T::kKind ? static_cast<const T*>(this) : nullptr;
  }

  const ExprKind kind;
  SourceLoc loc;   // the whole form (clipped to its first line, as a SourceLoc is one line)
  int height = 1;  // of the subtree: the parser bounds it so that recursive passes cannot overflow

 protected:
  Expr(ExprKind k, const SourceLoc& l) : kind(k), loc(l) {}
};
using ExprPtr = std::unique_ptr<const Expr>;

template <typename T, ExprKind K>
struct ExprNode : Expr {
  static constexpr ExprKind kKind = K;
  void accept(SyntaxVisitor& v) const override;

 protected:
  explicit ExprNode(const SourceLoc& l) : Expr(K, l) {}
};

struct NumberExpr final : ExprNode<NumberExpr, ExprKind::Number> {
  NumberExpr(const SourceLoc& l, double v) : ExprNode(l), value(v) {}
  double value;
};

struct StringExpr final : ExprNode<StringExpr, ExprKind::String> {
  StringExpr(const SourceLoc& l, std::string v) : ExprNode(l), value(std::move(v)) {}
  std::string value;  // escapes decoded
};

// A bare identifier: a declaration, a param, a lens variable, a glsl function, or one of the
// built-in values (`clear`, `alpha`, the apply functions).
struct NameExpr final : ExprNode<NameExpr, ExprKind::Name> {
  NameExpr(const SourceLoc& l, std::string n) : ExprNode(l), name(std::move(n)) {}
  std::string name;
};

// `(x, y, z)`.
struct TupleExpr final : ExprNode<TupleExpr, ExprKind::Tuple> {
  TupleExpr(const SourceLoc& l, std::vector<ExprPtr> e);
  std::vector<ExprPtr> elements;
};

// Unary `-x`.
struct NegExpr final : ExprNode<NegExpr, ExprKind::Neg> {
  NegExpr(const SourceLoc& l, ExprPtr x);
  ExprPtr operand;
};

enum class BinaryOp { Add, Sub, Mul, Div, At, Over, In, Out, Atop, Xor };
const char* binary_op_spelling(BinaryOp op);  // "+", "at", "over", ...

struct BinaryExpr final : ExprNode<BinaryExpr, ExprKind::Binary> {
  BinaryExpr(const SourceLoc& l, BinaryOp o, const SourceLoc& ol, ExprPtr a, ExprPtr b);
  BinaryOp op;
  SourceLoc op_loc;  // the operator token: type errors point here
  ExprPtr lhs, rhs;
};

// `name(args)`, each argument positional or `name: value`.
struct CallArg {
  std::string name;    // empty for a positional argument
  SourceLoc name_loc;  // of the name, when there is one
  ExprPtr value;
};

struct CallExpr final : ExprNode<CallExpr, ExprKind::Call> {
  CallExpr(const SourceLoc& l, std::string c, const SourceLoc& cl, const SourceLoc& ol,
           std::vector<CallArg> a);
  std::string callee;
  SourceLoc callee_loc;
  SourceLoc open_loc;  // the '('
  std::vector<CallArg> args;
};

// `sum(var in lens) body`.
struct SumExpr final : ExprNode<SumExpr, ExprKind::Sum> {
  SumExpr(const SourceLoc& l, std::string v, const SourceLoc& vl, ExprPtr ln, ExprPtr b);
  std::string var;
  SourceLoc var_loc;
  ExprPtr lens, body;
};

// ---- Statements -------------------------------------------------------------------------------

enum class StmtKind { Decl, Param, Glsl, Render, Camera };

struct Stmt {
  virtual ~Stmt() = default;
  virtual void accept(SyntaxVisitor& v) const = 0;

  template <typename T>
  const T* as() const {
    return kind == T::kKind ? static_cast<const T*>(this) : nullptr;
  }

  const StmtKind kind;
  SourceLoc loc;  // the statement's first keyword

 protected:
  Stmt(StmtKind k, const SourceLoc& l) : kind(k), loc(l) {}
};
using StmtPtr = std::unique_ptr<const Stmt>;

template <typename T, StmtKind K>
struct StmtNode : Stmt {
  static constexpr StmtKind kKind = K;
  void accept(SyntaxVisitor& v) const override;

 protected:
  explicit StmtNode(const SourceLoc& l) : Stmt(K, l) {}
};

// `TYPE NAME = value`, TYPE one of the type keywords (`point` and `vector` both mean Vec3).
struct DeclStmt final : StmtNode<DeclStmt, StmtKind::Decl> {
  DeclStmt(const SourceLoc& l, std::string kw, ir::Type t, std::string n, const SourceLoc& nl,
           ExprPtr v)
      : StmtNode(l),
        keyword(std::move(kw)),
        type(t),
        name(std::move(n)),
        name_loc(nl),
        value(std::move(v)) {}
  std::string keyword;  // as written: "point", "lightfield", ...
  ir::Type type;
  std::string name;
  SourceLoc name_loc;
  ExprPtr value;
};

// `param NAME = value [in [min, max]]`.
struct ParamStmt final : StmtNode<ParamStmt, StmtKind::Param> {
  ParamStmt(const SourceLoc& l, std::string n, const SourceLoc& nl, ExprPtr v, ExprPtr lo,
            ExprPtr hi, const SourceLoc& rl)
      : StmtNode(l),
        name(std::move(n)),
        name_loc(nl),
        value(std::move(v)),
        min(std::move(lo)),
        max(std::move(hi)),
        range_loc(rl) {}
  std::string name;
  SourceLoc name_loc;
  ExprPtr value;
  ExprPtr min, max;     // both null without a range
  SourceLoc range_loc;  // `[min, max]`
};

// `glsl KIND NAME(PARAMS) { BODY }`, kept verbatim.
struct GlslStmt final : StmtNode<GlslStmt, StmtKind::Glsl> {
  GlslStmt(const SourceLoc& l, GlslFunction f) : StmtNode(l), function(std::move(f)) {}
  GlslFunction function;
};

// `render expr`.
struct RenderStmt final : StmtNode<RenderStmt, StmtKind::Render> {
  RenderStmt(const SourceLoc& l, ExprPtr e) : StmtNode(l), expr(std::move(e)) {}
  ExprPtr expr;
};

// `camera T`: every projection looks through its eye, screen and lens moved by T. `camera` is a
// keyword only at the start of a statement, so it stays free as a name.
struct CameraStmt final : StmtNode<CameraStmt, StmtKind::Camera> {
  CameraStmt(const SourceLoc& l, ExprPtr e, size_t b, size_t en)
      : StmtNode(l), expr(std::move(e)), begin(b), end(en) {}
  ExprPtr expr;
  size_t begin = 0, end = 0;  // the statement's bytes in the source
};

struct Program {
  std::vector<StmtPtr> statements;  // in source order; exactly one is a RenderStmt
};

// ---- Visiting and printing --------------------------------------------------------------------

// Recurses into every child by default. Passes that override some visit() overloads should
// write `using SyntaxVisitor::visit;` to keep the others callable.
class SyntaxVisitor {
 public:
  virtual ~SyntaxVisitor() = default;

  virtual void visit(const NumberExpr&) {}
  virtual void visit(const StringExpr&) {}
  virtual void visit(const NameExpr&) {}
  virtual void visit(const TupleExpr& e);
  virtual void visit(const NegExpr& e);
  virtual void visit(const BinaryExpr& e);
  virtual void visit(const CallExpr& e);
  virtual void visit(const SumExpr& e);

  virtual void visit(const DeclStmt& s);
  virtual void visit(const ParamStmt& s);
  virtual void visit(const GlslStmt&) {}
  virtual void visit(const RenderStmt& s);
  virtual void visit(const CameraStmt& s);

  void visit(const Program& p);
};

template <typename T, ExprKind K>
void ExprNode<T, K>::accept(SyntaxVisitor& v) const {
  v.visit(static_cast<const T&>(*this));
}

template <typename T, StmtKind K>
void StmtNode<T, K>::accept(SyntaxVisitor& v) const {
  v.visit(static_cast<const T&>(*this));
}

// The tree as s-expressions, operators as written: `(over (at L (* T1 T2)) B)`,
// `(call plane center: (tuple 0 0 -1) ...)`, `(sum i LENS BODY)`. For tests and debugging.
std::string print(const Expr& e);
// One line per statement: `(lightfield flower (call load "flower.lf"))`, `(render ...)`.
std::string print(const Program& p);

}  // namespace lf::lang
