#include "parser.hpp"

#include <deque>
#include <optional>

#include "checker.hpp"
#include "lexer.hpp"

namespace lf::lang {

namespace {

// Parser recursion and syntax tree height are bounded so that no scene, however odd, can overflow
// the stack of the parser or of a later recursive pass. Every recursive path of the grammar goes
// through a bracket, a call, a sum or a unary minus, and each of those counts one level.
constexpr int kMaxNesting = 200;
constexpr int kMaxHeight = 1000;

struct DeclKeyword {
  TokenKind kind;
  ir::Type type;
};

constexpr DeclKeyword kDeclKeywords[] = {
    {TokenKind::KwLightfield, ir::Type::LightField},
    {TokenKind::KwImage, ir::Type::Image},
    {TokenKind::KwPoint, ir::Type::Vec3},
    {TokenKind::KwVector, ir::Type::Vec3},
    {TokenKind::KwPlane, ir::Type::Plane},
    {TokenKind::KwLens, ir::Type::Lens},
    {TokenKind::KwTransform, ir::Type::Transform},
    {TokenKind::KwWarp, ir::Type::Warp},
    {TokenKind::KwNumber, ir::Type::Number},
};

std::optional<ir::Type> declared_type(TokenKind kind) {
  for (const auto& d : kDeclKeywords)
    if (d.kind == kind) return d.type;
  return std::nullopt;
}

bool starts_statement(TokenKind kind) {
  return declared_type(kind) || kind == TokenKind::KwParam || kind == TokenKind::KwGlsl ||
         kind == TokenKind::KwRender;
}

// `camera` starts a statement where a statement may start; elsewhere it is a name.
bool starts_statement(const Token& t) {
  return starts_statement(t.kind) || (t.kind == TokenKind::Identifier && t.spelling == "camera");
}

std::optional<BinaryOp> porter_duff_operator(TokenKind kind) {
  switch (kind) {
    case TokenKind::KwOver:
      return BinaryOp::Over;
    case TokenKind::KwIn:
      return BinaryOp::In;
    case TokenKind::KwOut:
      return BinaryOp::Out;
    case TokenKind::KwAtop:
      return BinaryOp::Atop;
    case TokenKind::KwXor:
      return BinaryOp::Xor;
    default:
      return std::nullopt;
  }
}

// Keywords that are also built-in function names: in an operand position and followed by '('
// they are calls (`plane(...)`, `warp(...)`, `over(A, B)`).
bool is_callable_keyword(TokenKind kind) {
  switch (kind) {
    case TokenKind::KwPlane:
    case TokenKind::KwTransform:
    case TokenKind::KwWarp:
    case TokenKind::KwOver:
    case TokenKind::KwIn:
    case TokenKind::KwOut:
    case TokenKind::KwAtop:
    case TokenKind::KwXor:
      return true;
    default:
      return false;
  }
}

// A call that seems to have taken the ')' of the call around it: the innermost call on the right
// edge of `e` (its last argument, a tuple's last element, an operator's right operand, a sum's
// body, and so on down) whose arguments go wrong from `arg` on, because there are more than the
// function takes or a positional one follows named ones. Had its ')' come before `arg`, the
// brackets would balance.
struct Swallower {
  const CallExpr* call = nullptr;
  size_t arg = 0;
  std::string why;
};

std::optional<Swallower> swallower(const Expr* e) {
  std::optional<Swallower> found;
  while (e) {
    if (const auto* c = e->as<CallExpr>()) {
      Swallower s{c, c->args.size(), ""};
      if (auto most = builtin_most_arguments(c->callee); most && c->args.size() > *most) {
        s.arg = *most;
        s.why = c->callee + "() takes at most " + std::to_string(*most) +
                (*most == 1 ? " argument" : " arguments");
      }
      bool named = false;
      for (size_t i = 0; i < s.arg; ++i) {
        if (!c->args[i].name.empty()) {
          named = true;
        } else if (named) {
          s.arg = i;
          s.why = "a positional argument cannot follow named ones";
        }
      }
      if (s.arg < c->args.size()) found = s;
      e = c->args.empty() ? nullptr : c->args.back().value.get();
    } else if (const auto* t = e->as<TupleExpr>()) {
      e = t->elements.back().get();
    } else if (const auto* b = e->as<BinaryExpr>()) {
      e = b->rhs.get();
    } else if (const auto* n = e->as<NegExpr>()) {
      e = n->operand.get();
    } else if (const auto* sum = e->as<SumExpr>()) {
      e = sum->body.get();
    } else {
      e = nullptr;
    }
  }
  return found;
}

class Parser {
 public:
  explicit Parser(const SourceText& source) : source_(source), lexer_(source) {}

  Program parse_program();

 private:
  // ---- tokens ----
  const Token& peek(size_t ahead = 0) {
    while (lookahead_.size() <= ahead) lookahead_.push_back(lexer_.next());
    return lookahead_[ahead];
  }
  bool at(TokenKind kind) { return peek().kind == kind; }
  Token take() {
    peek();
    last_ = std::move(lookahead_.front());
    lookahead_.pop_front();
    return last_;
  }
  // Takes a token of `kind`, or fails with "expected EXPECTED, found ..." at the next token.
  Token expect(TokenKind kind, const std::string& expected) {
    if (!at(kind)) fail_expected(expected);
    return take();
  }
  [[noreturn]] void fail_expected(const std::string& expected) {
    source_.error(place_of(peek()), "expected " + expected + ", found " + describe(peek()));
  }
  // Where a diagnostic about `token` points. The end of the file is shown just past the last
  // token, where the missing text would go, rather than on a blank last line.
  SourceLoc place_of(const Token& token) const {
    if (token.kind != TokenKind::End || last_.loc.line == 0) return token.loc;
    return SourceLoc{last_.loc.line, last_.loc.column + last_.loc.length, 1};
  }
  // After raw GLSL text, its closing bracket counts as the last token taken.
  void took_closer(const RawText& raw) {
    last_ = Token{};
    last_.kind = raw.close_kind;
    last_.spelling = source_.text().substr(raw.close_offset, 1);
    last_.loc = raw.close_loc;
    last_.offset = raw.close_offset;
  }
  // From the start of `first` to the end of the last token taken.
  SourceLoc span_from(const SourceLoc& first) const { return source_.span(first, last_.loc); }

  // ---- statements ----
  StmtPtr parse_statement();
  StmtPtr parse_decl();
  StmtPtr parse_param();
  StmtPtr parse_glsl();
  StmtPtr parse_render();
  StmtPtr parse_camera();
  void expect_statement_end(const std::string& expected);

  // ---- expressions, loosest first ----
  ExprPtr parse_expression();
  ExprPtr parse_at();
  ExprPtr parse_additive();
  ExprPtr parse_multiplicative();
  ExprPtr parse_unary();
  ExprPtr parse_primary();
  ExprPtr parse_call(const Token& callee);
  void unclosed_inner_call(const Expr* last_arg, const std::string& outer, const Token& open);
  ExprPtr parse_parenthesized();
  ExprPtr parse_sum();
  ExprPtr binary(ExprPtr lhs, const Token& op, BinaryOp kind, ExprPtr rhs);
  ExprPtr bounded(ExprPtr e);

  // Counts parser recursion through the expression grammar.
  struct NestingGuard {
    explicit NestingGuard(Parser& p) : parser(p) {
      if (++parser.nesting_ > kMaxNesting)
        parser.source_.error(parser.peek().loc, "the expression is nested too deeply (more than " +
                                                    std::to_string(kMaxNesting) + " levels)");
    }
    ~NestingGuard() { --parser.nesting_; }
    Parser& parser;
  };

  const SourceText& source_;
  Lexer lexer_;
  std::deque<Token> lookahead_;
  Token last_;  // the last token taken
  int nesting_ = 0;
};

// ---- statements -------------------------------------------------------------------------------

Program Parser::parse_program() {
  Program program;
  const RenderStmt* render = nullptr;
  const CameraStmt* camera = nullptr;
  while (!at(TokenKind::End)) {
    StmtPtr s = parse_statement();
    if (const auto* c = s->as<CameraStmt>()) {
      if (camera)
        source_.error(c->loc, "a scene has at most one 'camera' statement; this is a second one",
                      camera->loc, "the first 'camera' statement is here");
      camera = c;
    }
    if (const auto* r = s->as<RenderStmt>()) {
      if (render)
        source_.error(r->loc, "a scene has one 'render' statement; this is a second one",
                      render->loc, "the first 'render' statement is here");
      render = r;
    }
    program.statements.push_back(std::move(s));
  }
  if (!render)
    source_.error(place_of(peek()),
                  "the scene has no 'render' statement: add one, such as 'render project(L)'");
  return program;
}

StmtPtr Parser::parse_statement() {
  const Token& t = peek();
  if (declared_type(t.kind)) return parse_decl();
  if (t.kind == TokenKind::KwParam) return parse_param();
  if (t.kind == TokenKind::KwGlsl) return parse_glsl();
  if (t.kind == TokenKind::KwRender) return parse_render();
  if (t.kind == TokenKind::Identifier && t.spelling == "camera") return parse_camera();

  std::string message = "expected a declaration or 'render', found " + describe(t);
  if (t.kind == TokenKind::Identifier) {
    static const std::vector<std::string> starters = {
        "lightfield", "image",  "point", "vector", "plane",  "lens",  "transform",
        "warp",       "number", "param", "glsl",   "render", "camera"};
    std::string guess = closest_name(t.spelling, starters);
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  }
  source_.error(t.loc, message);
}

void Parser::expect_statement_end(const std::string& expected) {
  if (!at(TokenKind::End) && !starts_statement(peek())) fail_expected(expected);
}

StmtPtr Parser::parse_decl() {
  Token keyword = take();
  ir::Type type = *declared_type(keyword.kind);
  Token name =
      expect(TokenKind::Identifier, "a name after '" + std::string(keyword.spelling) + "'");
  expect(TokenKind::Equals, "'=' after '" + std::string(name.spelling) + "'");
  ExprPtr value = parse_expression();
  expect_statement_end("an operator or the next statement");
  return std::make_unique<DeclStmt>(keyword.loc, std::string(keyword.spelling), type,
                                    std::string(name.spelling), name.loc, std::move(value));
}

StmtPtr Parser::parse_param() {
  Token keyword = take();
  Token name = expect(TokenKind::Identifier, "a name after 'param'");
  const std::string n(name.spelling);
  expect(TokenKind::Equals, "'=' after '" + n + "'");
  // The default stops before `in`, which here opens the range, not a Porter-Duff `in`.
  ExprPtr value = parse_additive();
  ExprPtr min, max;
  SourceLoc range_loc;
  if (at(TokenKind::KwIn)) {
    take();
    Token open = expect(TokenKind::LBracket, "'[' after 'in' to open the range of '" + n + "'");
    min = parse_expression();
    expect(TokenKind::Comma, "',' between the bounds of the range of '" + n + "'");
    max = parse_expression();
    expect(TokenKind::RBracket,
           "']' to close the range of '" + n + "' opened at " + where(open.loc));
    range_loc = span_from(open.loc);
  }
  expect_statement_end(min ? "the next statement"
                           : "an operator, 'in [min, max]' or the next statement");
  return std::make_unique<ParamStmt>(keyword.loc, n, name.loc, std::move(value), std::move(min),
                                     std::move(max), range_loc);
}

StmtPtr Parser::parse_glsl() {
  Token keyword = take();
  GlslFunction f;
  const bool word = at(TokenKind::Identifier);
  if (word && peek().spelling == "apply") {
    f.kind = GlslFunction::Kind::Apply;
  } else if (at(TokenKind::KwWarp)) {
    f.kind = GlslFunction::Kind::Warp;
  } else if (word && peek().spelling == "blend") {
    f.kind = GlslFunction::Kind::Blend;
  } else {
    fail_expected("'apply', 'warp' or 'blend' after 'glsl'");
  }
  Token kind = take();
  Token name = expect(TokenKind::Identifier,
                      "a function name after 'glsl " + std::string(kind.spelling) + "'");
  f.name = std::string(name.spelling);
  f.loc = name.loc;
  const std::string what = "glsl function '" + f.name + "'";

  // The parameter list and the body are GLSL, not scene tokens: hand the lexer back the place
  // just after each opening bracket and let it copy the text up to the balancing one.
  Token open = expect(TokenKind::LParen, "'(' to open the parameter list of " + what);
  lexer_.seek_past(open);
  lookahead_.clear();
  RawText params;
  if (!lexer_.read_balanced('(', ')', &params))
    source_.error(open.loc,
                  "unbalanced parentheses: the parameter list of " + what + " has no closing ')'");
  f.params = std::string(params.text);
  took_closer(params);

  Token brace = expect(TokenKind::LBrace, "'{' to open the body of " + what);
  lexer_.seek_past(brace);
  lookahead_.clear();
  RawText body;
  if (!lexer_.read_balanced('{', '}', &body))
    source_.error(brace.loc, "unbalanced braces: the body of " + what + " has no closing '}'");
  f.body = std::string(body.text);
  f.body_loc = body.loc;
  took_closer(body);

  expect_statement_end("the next statement after the body of " + what);
  return std::make_unique<GlslStmt>(keyword.loc, std::move(f));
}

StmtPtr Parser::parse_render() {
  Token keyword = take();
  ExprPtr e = parse_expression();
  expect_statement_end("an operator or the next statement");
  return std::make_unique<RenderStmt>(keyword.loc, std::move(e));
}

StmtPtr Parser::parse_camera() {
  Token keyword = take();
  ExprPtr e = parse_expression();
  const size_t end = last_.offset + last_.spelling.size();
  expect_statement_end("an operator or the next statement");
  return std::make_unique<CameraStmt>(keyword.loc, std::move(e), keyword.offset, end);
}

// ---- expressions ------------------------------------------------------------------------------

ExprPtr Parser::bounded(ExprPtr e) {
  if (e->height > kMaxHeight)
    source_.error(e->loc, "the expression is too deep (more than " + std::to_string(kMaxHeight) +
                              " levels): split it into declarations");
  return e;
}

ExprPtr Parser::binary(ExprPtr lhs, const Token& op, BinaryOp kind, ExprPtr rhs) {
  SourceLoc loc = span_from(lhs->loc);
  return bounded(std::make_unique<BinaryExpr>(loc, kind, op.loc, std::move(lhs), std::move(rhs)));
}

ExprPtr Parser::parse_expression() {
  // The named Porter-Duff operators associate to the right: gather the chain, then fold it from
  // its right end (a loop, so a long chain does not recurse).
  std::vector<ExprPtr> operands;
  std::vector<std::pair<Token, BinaryOp>> ops;
  operands.push_back(parse_at());
  while (auto op = porter_duff_operator(peek().kind)) {
    ops.emplace_back(take(), *op);
    operands.push_back(parse_at());
  }
  ExprPtr result = std::move(operands.back());
  for (size_t i = ops.size(); i-- > 0;)
    result = binary(std::move(operands[i]), ops[i].first, ops[i].second, std::move(result));
  return result;
}

ExprPtr Parser::parse_at() {
  ExprPtr lhs = parse_additive();
  while (at(TokenKind::KwAt)) {
    Token op = take();
    lhs = binary(std::move(lhs), op, BinaryOp::At, parse_additive());
  }
  return lhs;
}

ExprPtr Parser::parse_additive() {
  ExprPtr lhs = parse_multiplicative();
  while (at(TokenKind::Plus) || at(TokenKind::Minus)) {
    Token op = take();
    BinaryOp kind = op.kind == TokenKind::Plus ? BinaryOp::Add : BinaryOp::Sub;
    lhs = binary(std::move(lhs), op, kind, parse_multiplicative());
  }
  return lhs;
}

ExprPtr Parser::parse_multiplicative() {
  ExprPtr lhs = parse_unary();
  while (at(TokenKind::Star) || at(TokenKind::Slash)) {
    Token op = take();
    BinaryOp kind = op.kind == TokenKind::Star ? BinaryOp::Mul : BinaryOp::Div;
    lhs = binary(std::move(lhs), op, kind, parse_unary());
  }
  return lhs;
}

ExprPtr Parser::parse_unary() {
  if (!at(TokenKind::Minus)) return parse_primary();
  NestingGuard guard(*this);
  Token minus = take();
  ExprPtr operand = parse_unary();
  return bounded(std::make_unique<NegExpr>(span_from(minus.loc), std::move(operand)));
}

ExprPtr Parser::parse_primary() {
  const Token& t = peek();
  switch (t.kind) {
    case TokenKind::Number: {
      Token n = take();
      return std::make_unique<NumberExpr>(n.loc, n.number);
    }
    case TokenKind::String: {
      Token s = take();
      return std::make_unique<StringExpr>(s.loc, s.value);
    }
    case TokenKind::Identifier: {
      Token name = take();
      if (at(TokenKind::LParen)) return parse_call(name);
      return std::make_unique<NameExpr>(name.loc, std::string(name.spelling));
    }
    case TokenKind::LParen:
      return parse_parenthesized();
    case TokenKind::KwSum:
      return parse_sum();
    default:
      if (is_callable_keyword(t.kind) && peek(1).kind == TokenKind::LParen) {
        Token name = take();
        return parse_call(name);
      }
      fail_expected("an expression after '" + std::string(last_.spelling) + "'");
  }
}

ExprPtr Parser::parse_call(const Token& callee) {
  NestingGuard guard(*this);
  const std::string name(callee.spelling);
  Token open = take();  // '('
  std::vector<CallArg> args;
  if (at(TokenKind::RParen)) {
    take();
  } else {
    for (;;) {
      CallArg arg;
      if (at(TokenKind::Identifier) && peek(1).kind == TokenKind::Colon) {
        Token n = take();
        take();  // ':'
        arg.name = std::string(n.spelling);
        arg.name_loc = n.loc;
      }
      arg.value = parse_expression();
      args.push_back(std::move(arg));
      if (at(TokenKind::Comma)) {
        take();
        continue;
      }
      if (!at(TokenKind::RParen) && (at(TokenKind::End) || starts_statement(peek())))
        unclosed_inner_call(args.back().value.get(), name, open);
      expect(TokenKind::RParen,
             "')' to close the call to '" + name + "' opened at " + where(open.loc));
      break;
    }
  }
  return bounded(std::make_unique<CallExpr>(span_from(callee.loc), name, callee.loc, open.loc,
                                            std::move(args)));
}

// The statement ends with the call to `outer` still open. When a call inside it took outer's ')'
// (see Swallower), that inner call is the one left open: report it, and outer in a note.
void Parser::unclosed_inner_call(const Expr* last_arg, const std::string& outer,
                                 const Token& open) {
  const std::optional<Swallower> s = swallower(last_arg);
  if (!s) return;
  const CallArg& arg = s->call->args[s->arg];
  const SourceLoc arg_loc = arg.name.empty() ? arg.value->loc : arg.name_loc;
  const std::string_view text = source_.text_at(
      arg.name.empty() ? arg.value->loc : source_.span(arg.name_loc, arg.value->loc));
  const std::string what = count_chars(text) <= 24 ? quote(text) : "its argument";
  source_.error(s->call->callee_loc,
                "the call to '" + s->call->callee + "' opened at " + where(s->call->open_loc) +
                    " is not closed: expected ')' before " + what + " at " + where(arg_loc) + " (" +
                    s->why + ")",
                place_of(peek()),
                "taking the last ')' for its own, '" + s->call->callee + "' leaves the call to '" +
                    outer + "' opened at " + where(open.loc) + " without one at " +
                    describe(peek()));
}

ExprPtr Parser::parse_parenthesized() {
  NestingGuard guard(*this);
  Token open = take();  // '('
  ExprPtr first = parse_expression();
  if (!at(TokenKind::Comma)) {
    expect(TokenKind::RParen, "')' to close the '(' at " + where(open.loc));
    return first;  // brackets only group: the inner form keeps its own location
  }
  std::vector<ExprPtr> elements;
  elements.push_back(std::move(first));
  while (at(TokenKind::Comma)) {
    take();
    elements.push_back(parse_expression());
  }
  expect(TokenKind::RParen, "')' to close the tuple opened at " + where(open.loc));
  return bounded(std::make_unique<TupleExpr>(span_from(open.loc), std::move(elements)));
}

ExprPtr Parser::parse_sum() {
  NestingGuard guard(*this);
  Token keyword = take();
  Token open = expect(TokenKind::LParen, "'(' after 'sum'");
  Token var = expect(TokenKind::Identifier, "the name of the lens variable after 'sum('");
  const std::string name(var.spelling);
  expect(TokenKind::KwIn, "'in' after the lens variable '" + name + "'");
  ExprPtr lens = parse_expression();
  expect(TokenKind::RParen, "')' to close 'sum(' opened at " + where(open.loc));
  // The body is a whole expression: it extends as far to the right as it can.
  ExprPtr body = parse_expression();
  return bounded(std::make_unique<SumExpr>(span_from(keyword.loc), name, var.loc, std::move(lens),
                                           std::move(body)));
}

}  // namespace

Program parse_program(const SourceText& source) { return Parser(source).parse_program(); }

}  // namespace lf::lang
