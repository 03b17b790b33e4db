#include "syntax.hpp"

#include <algorithm>
#include <sstream>

#include "diagnostics.hpp"

namespace lf::lang {

namespace {

int height_of(const std::vector<ExprPtr>& kids) {
  int h = 0;
  for (const auto& k : kids) h = std::max(h, k->height);
  return 1 + h;
}

}  // namespace

TupleExpr::TupleExpr(const SourceLoc& l, std::vector<ExprPtr> e)
    : ExprNode(l), elements(std::move(e)) {
  height = height_of(elements);
}

NegExpr::NegExpr(const SourceLoc& l, ExprPtr x) : ExprNode(l), operand(std::move(x)) {
  height = 1 + operand->height;
}

BinaryExpr::BinaryExpr(const SourceLoc& l, BinaryOp o, const SourceLoc& ol, ExprPtr a, ExprPtr b)
    : ExprNode(l), op(o), op_loc(ol), lhs(std::move(a)), rhs(std::move(b)) {
  height = 1 + std::max(lhs->height, rhs->height);
}

CallExpr::CallExpr(const SourceLoc& l, std::string c, const SourceLoc& cl, const SourceLoc& ol,
                   std::vector<CallArg> a)
    : ExprNode(l), callee(std::move(c)), callee_loc(cl), open_loc(ol), args(std::move(a)) {
  for (const auto& arg : args) height = std::max(height, 1 + arg.value->height);
}

SumExpr::SumExpr(const SourceLoc& l, std::string v, const SourceLoc& vl, ExprPtr ln, ExprPtr b)
    : ExprNode(l), var(std::move(v)), var_loc(vl), lens(std::move(ln)), body(std::move(b)) {
  height = 1 + std::max(lens->height, body->height);
}

const char* binary_op_spelling(BinaryOp op) {
  switch (op) {
    case BinaryOp::Add:
      return "+";
    case BinaryOp::Sub:
      return "-";
    case BinaryOp::Mul:
      return "*";
    case BinaryOp::Div:
      return "/";
    case BinaryOp::At:
      return "at";
    case BinaryOp::Over:
      return "over";
    case BinaryOp::In:
      return "in";
    case BinaryOp::Out:
      return "out";
    case BinaryOp::Atop:
      return "atop";
    case BinaryOp::Xor:
      return "xor";
  }
  return "?";
}

// ---- The default visitor: recurse into every child ----------------------------------------------

void SyntaxVisitor::visit(const TupleExpr& e) {
  for (const auto& x : e.elements) x->accept(*this);
}
void SyntaxVisitor::visit(const NegExpr& e) { e.operand->accept(*this); }
void SyntaxVisitor::visit(const BinaryExpr& e) {
  e.lhs->accept(*this);
  e.rhs->accept(*this);
}
void SyntaxVisitor::visit(const CallExpr& e) {
  for (const auto& a : e.args) a.value->accept(*this);
}
void SyntaxVisitor::visit(const SumExpr& e) {
  e.lens->accept(*this);
  e.body->accept(*this);
}
void SyntaxVisitor::visit(const DeclStmt& s) { s.value->accept(*this); }
void SyntaxVisitor::visit(const ParamStmt& s) {
  s.value->accept(*this);
  if (s.min) s.min->accept(*this);
  if (s.max) s.max->accept(*this);
}
void SyntaxVisitor::visit(const RenderStmt& s) { s.expr->accept(*this); }
void SyntaxVisitor::visit(const CameraStmt& s) { s.expr->accept(*this); }
void SyntaxVisitor::visit(const Program& p) {
  for (const auto& s : p.statements) s->accept(*this);
}

// ---- The printer --------------------------------------------------------------------------------

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

class SyntaxPrinter : public SyntaxVisitor {
 public:
  using SyntaxVisitor::visit;

  std::string str() const { return out_.str(); }

  void visit(const NumberExpr& e) override { out_ << format_number(e.value); }
  void visit(const StringExpr& e) override { out_ << quoted(e.value); }
  void visit(const NameExpr& e) override { out_ << e.name; }
  void visit(const TupleExpr& e) override {
    out_ << "(tuple";
    for (const auto& x : e.elements) kid(*x);
    out_ << ")";
  }
  void visit(const NegExpr& e) override {
    out_ << "(-";
    kid(*e.operand);
    out_ << ")";
  }
  void visit(const BinaryExpr& e) override {
    out_ << "(" << binary_op_spelling(e.op);
    kid(*e.lhs);
    kid(*e.rhs);
    out_ << ")";
  }
  void visit(const CallExpr& e) override {
    out_ << "(call " << e.callee;
    for (const auto& a : e.args) {
      if (!a.name.empty()) out_ << " " << a.name << ":";
      kid(*a.value);
    }
    out_ << ")";
  }
  void visit(const SumExpr& e) override {
    out_ << "(sum " << e.var;
    kid(*e.lens);
    kid(*e.body);
    out_ << ")";
  }
  void visit(const DeclStmt& s) override {
    out_ << "(" << s.keyword << " " << s.name;
    kid(*s.value);
    out_ << ")";
  }
  void visit(const ParamStmt& s) override {
    out_ << "(param " << s.name;
    kid(*s.value);
    if (s.min) {
      out_ << " [";
      s.min->accept(*this);
      kid(*s.max);
      out_ << "]";
    }
    out_ << ")";
  }
  void visit(const GlslStmt& s) override {
    static const char* const kinds[] = {"apply", "warp", "blend"};
    out_ << "(glsl " << kinds[int(s.function.kind)] << " " << s.function.name << " "
         << quoted(s.function.params) << " " << quoted(s.function.body) << ")";
  }
  void visit(const RenderStmt& s) override {
    out_ << "(render";
    kid(*s.expr);
    out_ << ")";
  }
  void visit(const CameraStmt& s) override {
    out_ << "(camera";
    kid(*s.expr);
    out_ << ")";
  }

 private:
  void kid(const Expr& e) {
    out_ << " ";
    e.accept(*this);
  }

  std::ostringstream out_;
};

}  // namespace

std::string print(const Expr& e) {
  SyntaxPrinter p;
  e.accept(p);
  return p.str();
}

std::string print(const Program& program) {
  std::string out;
  for (const auto& s : program.statements) {
    SyntaxPrinter p;
    s->accept(p);
    out += p.str() + "\n";
  }
  return out;
}

}  // namespace lf::lang
