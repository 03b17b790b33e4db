// The lexer and the parser: tokens, precedence, statement boundaries and GLSL capture, checked on
// the printed syntax tree.
#include <vector>

#include "lang_testing.hpp"
#include "lexer.hpp"

namespace lf::test {
namespace {

using lang::Lexer;
using lang::SourceText;
using lang::Token;
using lang::TokenKind;

std::vector<Token> tokens_of(const SourceText& source) {
  Lexer lexer(source);
  std::vector<Token> out;
  for (;;) {
    out.push_back(lexer.next());
    if (out.back().kind == TokenKind::End) return out;
  }
}

TEST(LangLexer, NumbersInEveryForm) {
  SourceText source("t.lfs", "1 2.0 .5 1e-6 3.2E+5 7.");
  std::vector<Token> t = tokens_of(source);
  ASSERT_EQ(t.size(), 7u);
  const double expected[] = {1, 2.0, 0.5, 1e-6, 3.2e5, 7.0};
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(t[i].kind, TokenKind::Number) << i;
    EXPECT_EQ(t[i].number, expected[i]) << i;
  }
  EXPECT_EQ(t[3].loc.column, 10);
  EXPECT_EQ(t[3].loc.length, 4);
}

TEST(LangLexer, StringsDecodeTheirTwoEscapes) {
  SourceText source("t.lfs", R"("a\"b\\c" "")");
  std::vector<Token> t = tokens_of(source);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].kind, TokenKind::String);
  EXPECT_EQ(t[0].value, "a\"b\\c");
  EXPECT_EQ(t[0].loc.length, 9);
  EXPECT_EQ(t[1].value, "");
}

TEST(LangLexer, KeywordsPunctuationAndComments) {
  SourceText source("t.lfs",
                    "lightfield x = a over b # a comment ( that is skipped\n"
                    "  ( ) [ ] , : + - * / { } at in sum");
  std::vector<TokenKind> kinds;
  for (const auto& t : tokens_of(source)) kinds.push_back(t.kind);
  const std::vector<TokenKind> expected = {
      TokenKind::KwLightfield, TokenKind::Identifier, TokenKind::Equals, TokenKind::Identifier,
      TokenKind::KwOver,       TokenKind::Identifier, TokenKind::LParen, TokenKind::RParen,
      TokenKind::LBracket,     TokenKind::RBracket,   TokenKind::Comma,  TokenKind::Colon,
      TokenKind::Plus,         TokenKind::Minus,      TokenKind::Star,   TokenKind::Slash,
      TokenKind::LBrace,       TokenKind::RBrace,     TokenKind::KwAt,   TokenKind::KwIn,
      TokenKind::KwSum,        TokenKind::End};
  EXPECT_EQ(kinds, expected);
}

TEST(LangLexer, ColumnsCountCharactersNotBytes) {
  SourceText source("t.lfs", "\"h\xC3\xA9llo\" x");  // "héllo" x
  std::vector<Token> t = tokens_of(source);
  EXPECT_EQ(t[0].loc.length, 7);
  EXPECT_EQ(t[1].loc.column, 9);
}

// ---- precedence -------------------------------------------------------------------------------

TEST(LangParser, AtBindsLooserThanStarAndTighterThanOver) {
  EXPECT_EQ(syntax_of_render("render L at T1 * T2 over B"), "(over (at L (* T1 T2)) B)");
}

TEST(LangParser, OverBindsLooserThanPlus) {
  EXPECT_EQ(syntax_of_render("render A over B + C"), "(over A (+ B C))");
}

TEST(LangParser, PorterDuffOperatorsAssociateToTheRight) {
  EXPECT_EQ(syntax_of_render("render A over B over C"), "(over A (over B C))");
  EXPECT_EQ(syntax_of_render("render A in B out C atop D xor E"),
            "(in A (out B (atop C (xor D E))))");
}

TEST(LangParser, AtAndArithmeticAssociateToTheLeft) {
  EXPECT_EQ(syntax_of_render("render L at T1 at T2"), "(at (at L T1) T2)");
  EXPECT_EQ(syntax_of_render("render a - b - c / d / e"), "(- (- a b) (/ (/ c d) e))");
}

TEST(LangParser, UnaryMinusBindsTightest) {
  EXPECT_EQ(syntax_of_render("render -a * b + - - c"), "(+ (* (- a) b) (- (- c)))");
}

TEST(LangParser, SumBodyExtendsAsFarRightAsItCan) {
  EXPECT_EQ(syntax_of_render("render sum(i in P) A over B"), "(sum i P (over A B))");
  EXPECT_EQ(syntax_of_render("render X over sum(i in P) A over B"),
            "(over X (sum i P (over A B)))");
  EXPECT_EQ(syntax_of_render("render (sum(i in P) A) over B"), "(over (sum i P A) B)");
}

TEST(LangParser, CallsTuplesAndNamedArguments) {
  EXPECT_EQ(syntax_of_render("render plane(center: (0, 0, -z), right: (0.175*z,0,0), up: u)"),
            "(call plane center: (tuple 0 0 (- z)) right: (tuple (* 0.175 z) 0 0) up: u)");
  EXPECT_EQ(syntax_of_render("render f()"), "(call f)");
}

TEST(LangParser, KeywordsThatNameFunctionsAreCallsBeforeAParenthesis) {
  EXPECT_EQ(syntax_of_render("render in(A, B) over xor(A, warp(A, transform(T)))"),
            "(over (call in A B) (call xor A (call warp A (call transform T))))");
  EXPECT_EQ(syntax_of_render("render A in (B)"), "(in A B)");
}

TEST(LangParser, InsideSumTheFirstInIsTheBinder) {
  EXPECT_EQ(syntax_of_render("render sum(i in A in B) C"), "(sum i (in A B) C)");
}

TEST(LangParser, CompositeFactorsParseAsWritten) {
  EXPECT_EQ(syntax_of_render("render composite(1, 1-alpha, A, B)"),
            "(call composite 1 (- 1 alpha) A B)");
}

// ---- statements -------------------------------------------------------------------------------

TEST(LangParser, ExpressionsSpanLinesAndStatementsStartAtKeywords) {
  const std::string text =
      "lightfield a = load(\"a.lf\") lightfield b = a\n"
      "  at translate(1, 0, 0)\n"
      "param k = 2 in [0, 3] number n = k\n"
      "   * 2\n"
      "render sum(i in points((0,0,0)))\n"
      "         project(i, p, a)\n"
      "         over project(i, p, b)\n";
  lang::SourceText source(kSceneName, text);
  EXPECT_EQ(lang::print(lang::parse_program(source)),
            "(lightfield a (call load \"a.lf\"))\n"
            "(lightfield b (at a (call translate 1 0 0)))\n"
            "(param k 2 [0 3])\n"
            "(number n (* k 2))\n"
            "(render (sum i (call points (tuple 0 0 0)) (over (call project i p a) (call project "
            "i p b))))\n");
}

TEST(LangParser, ParamDefaultStopsBeforeItsRange) {
  lang::SourceText source(kSceneName, "param depth = 2.0 in [0.5, 10.0]\nrender clear");
  EXPECT_EQ(lang::print(lang::parse_program(source)), "(param depth 2 [0.5 10])\n(render clear)\n");
}

TEST(LangParser, GlslParamsAndBodyAreCapturedVerbatim) {
  const std::string text =
      "glsl warp wobble(Ray r) { r.origin.x += 0.01 * sin(20.0 * r.origin.y); return r; }\n"
      "glsl apply f(vec4 a, vec4 b) {\n"
      "  // a } in a comment\n"
      "  /* and { here */ if (a.x > 0.0) { return a; }\n"
      "  return b; # not a scene comment\n"
      "}\n"
      "render clear\n";
  lang::SourceText source(kSceneName, text);
  lang::Program program = lang::parse_program(source);
  ASSERT_EQ(program.statements.size(), 3u);
  const auto* wobble = program.statements[0]->as<lang::GlslStmt>();
  ASSERT_NE(wobble, nullptr);
  EXPECT_EQ(wobble->function.kind, GlslFunction::Kind::Warp);
  EXPECT_EQ(wobble->function.name, "wobble");
  EXPECT_EQ(wobble->function.params, "Ray r");
  EXPECT_EQ(wobble->function.body, " r.origin.x += 0.01 * sin(20.0 * r.origin.y); return r; ");
  EXPECT_EQ(wobble->function.loc.line, 1);
  EXPECT_EQ(wobble->function.loc.column, 11);
  EXPECT_EQ(wobble->function.body_loc.line, 1);
  EXPECT_EQ(wobble->function.body_loc.column, 26);

  const auto* f = program.statements[1]->as<lang::GlslStmt>();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->function.kind, GlslFunction::Kind::Apply);
  EXPECT_EQ(f->function.params, "vec4 a, vec4 b");
  EXPECT_EQ(f->function.body,
            "\n  // a } in a comment\n  /* and { here */ if (a.x > 0.0) { return a; }\n"
            "  return b; # not a scene comment\n");
  EXPECT_EQ(f->function.body_loc.line, 2);
  EXPECT_EQ(f->function.body_loc.column, 31);
}

}  // namespace
}  // namespace lf::test
