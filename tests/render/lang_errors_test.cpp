// One test per diagnostic of the language front end (in the manner of Halide's test/error/):
// each asserts the whole message — file:line:col, the text, the source line and the caret.
#include "lang_testing.hpp"

namespace lf::test {
namespace {

// ---- lexer ------------------------------------------------------------------------------------

TEST(LangError, UnterminatedString) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\nrender A\n"),
            "t.lfs:1:21: error: unterminated string: expected a closing '\"' before the end of "
            "the line\n"
            "  lightfield A = load(\"a.lf\n"
            "                      ^~~~~");
}

TEST(LangError, ALongLineShowsAWindowAroundThePlace) {
  // 20000 `over`s on one line, then a stray character: the line is cut to 160 characters around
  // the place, "..." either side, the caret still under the '@'.
  std::string line = "render ";
  for (int k = 0; k < 20000; ++k) line += "A over ";
  const size_t at = line.size();
  line += "@ A";
  const std::string msg = scene_error("lightfield A = load(\"a.lf\")\n" + line + "\n");
  const std::string head =
      "t.lfs:2:" + std::to_string(at + 1) + ": error: unexpected character '@'\n  ...";
  EXPECT_EQ(msg.substr(0, head.size()), head) << msg.substr(0, 400);
  EXPECT_LT(msg.size(), 500u);
  const size_t shown = msg.find("\n  ...") + 3, caret_line = msg.rfind("\n  ") + 3;
  const size_t caret = msg.find('^', caret_line);
  ASSERT_NE(caret, std::string::npos) << msg;
  EXPECT_EQ(msg[shown + (caret - caret_line)], '@') << msg;
  // A line that fits is shown whole: no "...".
  EXPECT_EQ(scene_error("render A @").find("..."), std::string::npos);
}

TEST(LangError, UnknownEscapeInString) {
  EXPECT_EQ(scene_error("render load(\"a\\n.lf\")"),
            "t.lfs:1:15: error: unknown escape '\\n' in a string: only \\\" and \\\\ are allowed\n"
            "  render load(\"a\\n.lf\")\n"
            "                ^~");
}

TEST(LangError, StrayCharacter) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\") @\nrender A"),
            "t.lfs:1:29: error: unexpected character '@'\n"
            "  lightfield A = load(\"a.lf\") @\n"
            "                              ^");
}

TEST(LangError, StraySemicolonExplainsItself) {
  EXPECT_EQ(scene_error("render (1, 2; 3)"),
            "t.lfs:1:13: error: unexpected character ';' (the language has no ';': statements "
            "simply follow each other)\n"
            "  render (1, 2; 3)\n"
            "              ^");
}

TEST(LangError, MalformedNumber) {
  EXPECT_EQ(scene_error("render 2x"),
            "t.lfs:1:8: error: malformed number '2x'\n"
            "  render 2x\n"
            "         ^~");
}

TEST(LangError, NumberOutOfRange) {
  EXPECT_EQ(scene_error("render 1e999"),
            "t.lfs:1:8: error: number '1e999' is out of range\n"
            "  render 1e999\n"
            "         ^~~~~");
}

TEST(LangError, CaretLineKeepsTabs) {
  EXPECT_EQ(scene_error("\tlightfield\tL = lod(\"a.lf\")\nrender L"),
            "t.lfs:1:17: error: unknown function 'lod'; did you mean 'load'?\n"
            "  \tlightfield\tL = lod(\"a.lf\")\n"
            "  \t          \t    ^~~");
}

// ---- parser -----------------------------------------------------------------------------------

TEST(LangError, UnclosedCallNamesItsOpening) {
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\n"
                        "render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), up: "
                        "(0,1,0)\n"
                        "render L\n"),
            "t.lfs:3:1: error: expected ')' to close the call to 'plane' opened at 2:30, found "
            "'render'\n"
            "  render L\n"
            "  ^~~~~~");
}

TEST(LangError, UnclosedInnerCallIsNamedWhenItTookTheOuterClosingBracket) {
  // The ')' of plane( is missing: the last ')' closes plane, and project is left open at the
  // end. plane() cannot take a fourth argument, so plane is the call without its ')'.
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\n"
                        "render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), up: "
                        "(0,1,0), L)\n"),
            "t.lfs:2:25: error: the call to 'plane' opened at 2:30 is not closed: expected ')' "
            "before 'L' at 2:78 (plane() takes at most 3 arguments)\n"
            "  render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), up: (0,1,0), L)\n"
            "                          ^~~~~\n"
            "t.lfs:2:80: note: taking the last ')' for its own, 'plane' leaves the call to "
            "'project' opened at 2:15 without one at the end of the file\n"
            "  render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), up: (0,1,0), L)\n"
            "                                                                                 ^");
  // A positional argument after named ones, before the next statement.
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\n"
                        "render warp(L, transform(t: translate(0, 0, 1), L)\n"
                        "render L\n"),
            "t.lfs:2:16: error: the call to 'transform' opened at 2:25 is not closed: expected "
            "')' before 'L' at 2:49 (transform() takes at most 1 argument)\n"
            "  render warp(L, transform(t: translate(0, 0, 1), L)\n"
            "                 ^~~~~~~~~\n"
            "t.lfs:3:1: note: taking the last ')' for its own, 'transform' leaves the call to "
            "'warp' opened at 2:12 without one at 'render'\n"
            "  render L\n"
            "  ^~~~~~");
  // Every inner call well formed: the outer call is the one left open.
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\n"
                        "render project((0,0,0), plane((0,0,-1), (1,0,0), (0,1,0)), L\n"),
            "t.lfs:2:61: error: expected ')' to close the call to 'project' opened at 2:15, found "
            "the end of the file\n"
            "  render project((0,0,0), plane((0,0,-1), (1,0,0), (0,1,0)), L\n"
            "                                                              ^");
}

TEST(LangError, EndOfFileIsShownAfterTheLastToken) {
  EXPECT_EQ(scene_error("render project(\n\n"),
            "t.lfs:1:16: error: expected an expression after '(', found the end of the file\n"
            "  render project(\n"
            "                 ^");
}

TEST(LangError, EmptyScene) {
  EXPECT_EQ(scene_error(""),
            "t.lfs:1:1: error: the scene has no 'render' statement: add one, such as 'render "
            "project(L)'\n"
            "  \n"
            "  ^");
}

TEST(LangError, MissingOperand) {
  EXPECT_EQ(scene_error("render over"),
            "t.lfs:1:8: error: expected an expression after 'render', found 'over'\n"
            "  render over\n"
            "         ^~~~");
}

TEST(LangError, TwoExpressionsWithoutAnOperator) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\") lightfield B = A B\nrender A"),
            "t.lfs:1:46: error: expected an operator or the next statement, found 'B'\n"
            "  lightfield A = load(\"a.lf\") lightfield B = A B\n"
            "                                               ^");
}

TEST(LangError, MisspelledStatementKeyword) {
  EXPECT_EQ(scene_error("lightfeld L = load(\"a.lf\")\nrender L"),
            "t.lfs:1:1: error: expected a declaration or 'render', found 'lightfeld'; did you "
            "mean 'lightfield'?\n"
            "  lightfeld L = load(\"a.lf\")\n"
            "  ^~~~~~~~~");
}

TEST(LangError, UnbalancedGlslBraces) {
  EXPECT_EQ(scene_error("glsl warp w(Ray r) { if (true) { return r; }\nrender clear\n"),
            "t.lfs:1:20: error: unbalanced braces: the body of glsl function 'w' has no closing "
            "'}'\n"
            "  glsl warp w(Ray r) { if (true) { return r; }\n"
            "                     ^");
}

TEST(LangError, UnbalancedGlslParameterList) {
  EXPECT_EQ(scene_error("glsl apply f(vec4 a { return a; }\nrender clear"),
            "t.lfs:1:13: error: unbalanced parentheses: the parameter list of glsl function 'f' "
            "has no closing ')'\n"
            "  glsl apply f(vec4 a { return a; }\n"
            "              ^");
}

TEST(LangError, UnterminatedGlslComment) {
  EXPECT_EQ(scene_error("glsl apply f(vec4 a) { /* return a; }\nrender clear"),
            "t.lfs:1:24: error: unterminated '/*' comment in GLSL code\n"
            "  glsl apply f(vec4 a) { /* return a; }\n"
            "                         ^~");
}

TEST(LangError, UnknownGlslKind) {
  EXPECT_EQ(scene_error("glsl mix f(vec4 a) { return a; }\nrender clear"),
            "t.lfs:1:6: error: expected 'apply', 'warp' or 'blend' after 'glsl', found 'mix'\n"
            "  glsl mix f(vec4 a) { return a; }\n"
            "       ^~~");
}

TEST(LangError, MissingRender) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\n"),
            "t.lfs:1:28: error: the scene has no 'render' statement: add one, such as 'render "
            "project(L)'\n"
            "  lightfield A = load(\"a.lf\")\n"
            "                             ^");
}

TEST(LangError, TwoRenders) {
  EXPECT_EQ(scene_error("render clear\nrender clear\n"),
            "t.lfs:2:1: error: a scene has one 'render' statement; this is a second one\n"
            "  render clear\n"
            "  ^~~~~~\n"
            "t.lfs:1:1: note: the first 'render' statement is here\n"
            "  render clear\n"
            "  ^~~~~~");
}

TEST(LangError, ParamRangeAfterwardsNothingElse) {
  EXPECT_EQ(scene_error("param x = 1 in [0, 2] 3\nrender clear"),
            "t.lfs:1:23: error: expected the next statement, found '3'\n"
            "  param x = 1 in [0, 2] 3\n"
            "                        ^");
}

TEST(LangError, NestedTooDeeply) {
  const std::string text = "render " + std::string(300, '(') + "1";
  std::string message = scene_error(text);
  EXPECT_EQ(message.substr(0, message.find('\n')),
            "t.lfs:1:208: error: the expression is nested too deeply (more than 200 levels)");
}

TEST(LangError, ChainTooLong) {
  std::string chain = "1";
  for (int i = 0; i < 1100; ++i) chain += " + 1";
  std::string message = scene_error("number n = " + chain + "\nrender clear");
  EXPECT_EQ(message.substr(0, message.find('\n')),
            "t.lfs:1:12: error: the expression is too deep (more than 1000 levels): split it into "
            "declarations");
}

// ---- names ------------------------------------------------------------------------------------

TEST(LangError, UndefinedNameSuggestsTheClosest) {
  EXPECT_EQ(scene_error("lightfield flower = load(\"f.lf\")\nrender project(flowr)\n"),
            "t.lfs:2:16: error: undefined name 'flowr'; did you mean 'flower'?\n"
            "  render project(flowr)\n"
            "                 ^~~~~");
}

TEST(LangError, UndefinedNameFarFromEveryName) {
  EXPECT_EQ(scene_error("lightfield flower = load(\"f.lf\")\nrender project(zebra)\n"),
            "t.lfs:2:16: error: undefined name 'zebra'\n"
            "  render project(zebra)\n"
            "                 ^~~~~");
}

TEST(LangError, UsedBeforeItsDeclaration) {
  EXPECT_EQ(scene_error("render project(later)\nlightfield later = load(\"a.lf\")\n"),
            "t.lfs:1:16: error: 'later' is used before its declaration\n"
            "  render project(later)\n"
            "                 ^~~~~\n"
            "t.lfs:2:12: note: 'later' is declared here\n"
            "  lightfield later = load(\"a.lf\")\n"
            "             ^~~~~");
}

TEST(LangError, UsedInItsOwnDeclaration) {
  EXPECT_EQ(scene_error("lightfield a = a\nrender a"),
            "t.lfs:1:16: error: 'a' cannot be used in its own declaration\n"
            "  lightfield a = a\n"
            "                 ^");
}

TEST(LangError, Redeclaration) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\nlightfield A = load(\"b.lf\")\nrender A"),
            "t.lfs:2:12: error: redeclaration of 'A'\n"
            "  lightfield A = load(\"b.lf\")\n"
            "             ^\n"
            "t.lfs:1:12: note: 'A' was first declared here\n"
            "  lightfield A = load(\"a.lf\")\n"
            "             ^");
}

TEST(LangError, BuiltInNameCannotBeDeclared) {
  EXPECT_EQ(scene_error("lightfield clear = load(\"a.lf\")\nrender clear"),
            "t.lfs:1:12: error: 'clear' is a built-in name; choose another name\n"
            "  lightfield clear = load(\"a.lf\")\n"
            "             ^~~~~");
}

TEST(LangError, LensVariableCannotShadowADeclaration) {
  EXPECT_EQ(scene_error("lightfield i = load(\"l.lf\")\nrender sum(i in cameras(i)) clear"),
            "t.lfs:2:12: error: lens variable 'i' has the name of a declaration; choose another "
            "name\n"
            "  render sum(i in cameras(i)) clear\n"
            "             ^\n"
            "t.lfs:1:12: note: 'i' is declared here\n"
            "  lightfield i = load(\"l.lf\")\n"
            "             ^");
}

TEST(LangError, LensVariableCannotShadowAnEnclosingOne) {
  EXPECT_EQ(scene_error("render sum(i in points((0,0,0))) sum(i in points((0,0,0))) clear"),
            "t.lfs:1:38: error: lens variable 'i' is already bound by an enclosing sum; choose "
            "another name\n"
            "  render sum(i in points((0,0,0))) sum(i in points((0,0,0))) clear\n"
            "                                       ^\n"
            "t.lfs:1:12: note: the enclosing sum binds it here\n"
            "  render sum(i in points((0,0,0))) sum(i in points((0,0,0))) clear\n"
            "             ^");
}

TEST(LangError, UnknownFunctionSuggestsTheClosest) {
  EXPECT_EQ(scene_error("render lod(\"a.lf\")"),
            "t.lfs:1:8: error: unknown function 'lod'; did you mean 'load'?\n"
            "  render lod(\"a.lf\")\n"
            "         ^~~");
}

TEST(LangError, CallOfADeclaration) {
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\nrender L(2)"),
            "t.lfs:2:8: error: 'L' is a lightfield, not a function\n"
            "  render L(2)\n"
            "         ^");
}

TEST(LangError, CallOfAGlslFunction) {
  EXPECT_EQ(scene_error("glsl warp wobble(Ray r) { return r; }\nrender wobble(1)"),
            "t.lfs:2:8: error: 'wobble' is a glsl warp function: it is not called but passed by "
            "name, as in warp(L, wobble)\n"
            "  render wobble(1)\n"
            "         ^~~~~~");
}

TEST(LangError, FunctionWithoutACall) {
  EXPECT_EQ(scene_error("render load"),
            "t.lfs:1:8: error: 'load' is a function: call it, as in load(...)\n"
            "  render load\n"
            "         ^~~~");
}

TEST(LangError, AlphaOutsideComposite) {
  EXPECT_EQ(scene_error("render alpha"),
            "t.lfs:1:8: error: 'alpha' can only be a factor of composite(), as in composite(1, "
            "1-alpha, A, B)\n"
            "  render alpha\n"
            "         ^~~~~");
}

TEST(LangError, BuiltInApplyFunctionOutsideApply) {
  EXPECT_EQ(scene_error("render multiply"),
            "t.lfs:1:8: error: 'multiply' is a built-in apply function: it can only be the first "
            "argument of apply(), as in apply(multiply, A, B)\n"
            "  render multiply\n"
            "         ^~~~~~~~");
}

TEST(LangError, GlslApplyFunctionOutsideApply) {
  EXPECT_EQ(scene_error("glsl apply g(vec4 a, vec4 b) { return a; }\nrender g"),
            "t.lfs:2:8: error: 'g' is a glsl apply function: it can only be the first argument "
            "of apply(), as in apply(g, A, B)\n"
            "  render g\n"
            "         ^");
}

// ---- types ------------------------------------------------------------------------------------

TEST(LangError, LightfieldWithImage) {
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\nrender L over project(L)"),
            "t.lfs:2:10: error: cannot combine a lightfield and an image: project the light "
            "field first\n"
            "  render L over project(L)\n"
            "           ^~~~");
}

TEST(LangError, NumberOverLightfield) {
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\nrender project(2 over L)"),
            "t.lfs:2:18: error: operator 'over' cannot take number and lightfield\n"
            "  render project(2 over L)\n"
            "                   ^~~~");
}

TEST(LangError, LightfieldTimesNumber) {
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\nrender L * 2"),
            "t.lfs:2:10: error: operator '*' cannot take lightfield and number\n"
            "  render L * 2\n"
            "           ^");
}

TEST(LangError, AtNeedsATransform) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\nrender A at 2"),
            "t.lfs:2:10: error: operator 'at' cannot take lightfield and number\n"
            "  render A at 2\n"
            "           ^~");
}

TEST(LangError, LightfieldDeclaredAsPlane) {
  EXPECT_EQ(scene_error("plane p = load(\"x.lf\")\nrender clear"),
            "t.lfs:1:11: error: 'p' is declared as a plane, but its value is a lightfield\n"
            "  plane p = load(\"x.lf\")\n"
            "            ^~~~~~~~~~~~");
}

TEST(LangError, LightfieldDeclaredAsImage) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\nimage i = A\nrender i"),
            "t.lfs:2:11: error: 'i' is declared as an image, but its value is a lightfield: "
            "project it first, with project(...)\n"
            "  image i = A\n"
            "            ^");
}

TEST(LangError, TupleOfTwo) {
  EXPECT_EQ(scene_error("point p = (1, 2)\nrender clear"),
            "t.lfs:1:11: error: a point or vector has 3 coordinates (x, y, z); this tuple has 2\n"
            "  point p = (1, 2)\n"
            "            ^~~~~~");
}

TEST(LangError, StringOutsideAPath) {
  EXPECT_EQ(scene_error("render \"x\""),
            "t.lfs:1:8: error: a string can only be the path given to load() or lut()\n"
            "  render \"x\"\n"
            "         ^~~");
}

TEST(LangError, DivisionByZero) {
  EXPECT_EQ(scene_error("number n = 1 / (2 - 2)\nrender clear"),
            "t.lfs:1:14: error: division by zero\n"
            "  number n = 1 / (2 - 2)\n"
            "               ^");
}

TEST(LangError, RenderOfANumber) {
  EXPECT_EQ(scene_error("render 1 + 2"),
            "t.lfs:1:8: error: the render expression must be an image or a light field, found a "
            "number\n"
            "  render 1 + 2\n"
            "         ^~~~~");
}

TEST(LangError, SumBodyNotAnImage) {
  EXPECT_EQ(
      scene_error("lightfield A = load(\"a.lf\")\nrender sum(i in cameras(A))\n   A over\n   A"),
      "t.lfs:3:4: error: the body of sum() must be an image, found a lightfield: project "
      "it through the lens point, as in project(i, screen, L)\n"
      "     A over\n"
      "     ^~~~~~");
}

TEST(LangError, SumOverANumber) {
  EXPECT_EQ(scene_error("render sum(i in 2) clear"),
            "t.lfs:1:17: error: the lens of sum() must be a lens (cameras(), disk() or "
            "points()), found a number\n"
            "  render sum(i in 2) clear\n"
            "                  ^");
}

TEST(LangError, ProjectOfAnImage) {
  EXPECT_EQ(scene_error("lightfield L = load(\"l.lf\")\nrender project(project(L))"),
            "t.lfs:2:16: error: argument 'a' of project() must be a lightfield, found an image "
            "(it is projected already)\n"
            "  render project(project(L))\n"
            "                 ^~~~~~~~~~");
}

// ---- calls ------------------------------------------------------------------------------------

TEST(LangError, MissingNamedArgument) {
  EXPECT_EQ(scene_error("render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0)), clear)"),
            "t.lfs:1:25: error: plane() is missing argument 'up'\n"
            "  render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0)), clear)\n"
            "                          ^~~~~");
}

TEST(LangError, UnknownNamedArgument) {
  EXPECT_EQ(scene_error("render project((0,0,0), plane(center: (0,0,-1), rigth: (1,0,0), up: "
                        "(0,1,0)), clear)"),
            "t.lfs:1:49: error: plane() has no argument 'rigth'; did you mean 'right'?\n"
            "  render project((0,0,0), plane(center: (0,0,-1), rigth: (1,0,0), up: (0,1,0)), "
            "clear)\n"
            "                                                  ^~~~~");
}

TEST(LangError, UnknownNamedArgumentListsTheKnownOnes) {
  EXPECT_EQ(scene_error("render rotate(angle: 3, axis: (0,1,0))"),
            "t.lfs:1:15: error: rotate() has no argument 'angle' (its arguments are axis, "
            "degrees)\n"
            "  render rotate(angle: 3, axis: (0,1,0))\n"
            "                ^~~~~");
}

TEST(LangError, DuplicateNamedArgument) {
  EXPECT_EQ(scene_error("render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), center: "
                        "(0,1,0)), clear)"),
            "t.lfs:1:65: error: argument 'center' of plane() is given twice\n"
            "  render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), center: (0,1,0)), "
            "clear)\n"
            "                                                                  ^~~~~~\n"
            "t.lfs:1:31: note: it is first given here\n"
            "  render project((0,0,0), plane(center: (0,0,-1), right: (1,0,0), center: (0,1,0)), "
            "clear)\n"
            "                                ^~~~~~");
}

TEST(LangError, PositionalAfterNamed) {
  EXPECT_EQ(scene_error("render plane(center: (0,0,0), (1,0,0), (0,1,0))"),
            "t.lfs:1:31: error: positional argument after a named one in the call to plane(): "
            "name it too, or move it first\n"
            "  render plane(center: (0,0,0), (1,0,0), (0,1,0))\n"
            "                                ^~~~~~~");
}

TEST(LangError, WrongArgumentCount) {
  EXPECT_EQ(scene_error("render project((0,0,0), plane((0,0,-1), (1,0,0)), clear)"),
            "t.lfs:1:25: error: plane() takes 3 arguments (center, right, up), found 2\n"
            "  render project((0,0,0), plane((0,0,-1), (1,0,0)), clear)\n"
            "                          ^~~~~");
}

TEST(LangError, WrongArgumentCountOfAnOverloadedFunction) {
  EXPECT_EQ(scene_error("render translate(1, 2)"),
            "t.lfs:1:8: error: translate() takes 1 argument (offset) or 3 arguments (x, y, z), "
            "found 2\n"
            "  render translate(1, 2)\n"
            "         ^~~~~~~~~");
}

TEST(LangError, NamedArgumentsToPoints) {
  EXPECT_EQ(scene_error("render points(p: (0,0,0))"),
            "t.lfs:1:15: error: points() takes only positional arguments, found 'p:'\n"
            "  render points(p: (0,0,0))\n"
            "                ^");
}

TEST(LangError, BadCompositeFactor) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\nrender project(composite(0.5, 1, A, A))"),
            "t.lfs:2:26: error: argument 'fa' of composite() must be 0, 1, alpha, 1-alpha or a "
            "glsl blend function, found '0.5'\n"
            "  render project(composite(0.5, 1, A, A))\n"
            "                           ^~~");
}

TEST(LangError, BadApplyFunction) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\nrender project(apply(blend, A, A))"),
            "t.lfs:2:22: error: argument 'f' of apply() must be multiply, screen, add, min, max "
            "or a glsl apply function, found 'blend'\n"
            "  render project(apply(blend, A, A))\n"
            "                       ^~~~~");
}

TEST(LangError, GlslFunctionOfTheWrongKind) {
  EXPECT_EQ(scene_error("glsl blend half(vec4 c) { return 0.5; }\nlightfield A = load(\"a.lf\")\n"
                        "render project(warp(A, half))"),
            "t.lfs:3:24: error: argument 'f' of warp() must be a warp, found 'half', a glsl "
            "blend function\n"
            "  render project(warp(A, half))\n"
            "                         ^~~~");
}

TEST(LangError, CamerasOfAComposite) {
  EXPECT_EQ(scene_error("lightfield A = load(\"a.lf\")\n"
                        "render sum(i in cameras(A over A)) project(i, plane((0,0,-1),(1,0,0),"
                        "(0,1,0)), A)"),
            "t.lfs:2:25: error: cameras() needs a loaded light field or an instance of one (L at "
            "T), found the result of 'over'\n"
            "  render sum(i in cameras(A over A)) project(i, plane((0,0,-1),(1,0,0),(0,1,0)), A)\n"
            "                          ^~~~~~~~");
}

TEST(LangError, DiskSamplesMustBeConstant) {
  EXPECT_EQ(scene_error("param n = 4\nrender sum(i in disk(center: (0,0,0), right: (1,0,0), up: "
                        "(0,1,0), samples: n)) clear"),
            "t.lfs:2:77: error: argument 'samples' of disk() must be a constant, but it depends "
            "on param 'n'\n"
            "  render sum(i in disk(center: (0,0,0), right: (1,0,0), up: (0,1,0), samples: n)) "
            "clear\n"
            "                                                                              ^");
}

TEST(LangError, DiskSamplesMustBeAWholeNumber) {
  EXPECT_EQ(scene_error("render sum(i in disk(center: (0,0,0), right: (1,0,0), up: (0,1,0), "
                        "samples: 2.5)) clear"),
            "t.lfs:1:77: error: argument 'samples' of disk() must be a whole number from 1 to "
            "65536, found 2.5\n"
            "  render sum(i in disk(center: (0,0,0), right: (1,0,0), up: (0,1,0), samples: 2.5)) "
            "clear\n"
            "                                                                              ^~~");
}

TEST(LangError, EmptyLoadPath) {
  EXPECT_EQ(scene_error("render load(\"\")"),
            "t.lfs:1:13: error: argument 'path' of load() must not be empty\n"
            "  render load(\"\")\n"
            "              ^~");
}

TEST(LangError, LoadOfANumber) {
  EXPECT_EQ(scene_error("render load(2)"),
            "t.lfs:1:13: error: argument 'path' of load() must be a string, found a number\n"
            "  render load(2)\n"
            "              ^");
}

TEST(LangError, ZeroRotationAxis) {
  EXPECT_EQ(scene_error("render rotate(axis: (0,0,0), degrees: 3)"),
            "t.lfs:1:21: error: argument 'axis' of rotate() must not be the zero vector\n"
            "  render rotate(axis: (0,0,0), degrees: 3)\n"
            "                      ^~~~~~~");
}

// ---- params -----------------------------------------------------------------------------------

TEST(LangError, ParamDefaultOutOfRange) {
  EXPECT_EQ(scene_error("param depth = 20 in [0.5, 10]\nrender clear"),
            "t.lfs:1:15: error: the default 20 of param 'depth' is outside its range [0.5, 10]\n"
            "  param depth = 20 in [0.5, 10]\n"
            "                ^~");
}

TEST(LangError, ParamRangeEmpty) {
  EXPECT_EQ(scene_error("param depth = 2 in [10, 0.5]\nrender clear"),
            "t.lfs:1:20: error: the range [10, 0.5] of param 'depth' is empty: its lower bound "
            "is above its upper bound\n"
            "  param depth = 2 in [10, 0.5]\n"
            "                     ^~~~~~~~~");
}

TEST(LangError, ParamDefaultNotConstant) {
  EXPECT_EQ(scene_error("param a = 1\nparam b = a * 2\nrender clear"),
            "t.lfs:2:11: error: the default of param 'b' must be a constant, but it depends on "
            "param 'a'\n"
            "  param b = a * 2\n"
            "            ^~~~~");
}

// ---- --set ------------------------------------------------------------------------------------

const char* const kParams = "param depth = 2.0 in [0.5, 10.0]\nparam z = 1\nrender clear\n";

TEST(LangError, SetUnknownParam) {
  Scene s = scene_of(kParams);
  EXPECT_EQ(error_of([&] { set_param(s, "dpth", 3); }),
            "t.lfs: error: cannot set 'dpth': there is no param of that name (the scene's params "
            "are depth, z); did you mean 'depth'?");
}

TEST(LangError, SetParamOutOfRange) {
  Scene s = scene_of(kParams);
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "depth=20"); }),
            "t.lfs:1:7: error: cannot set param 'depth' to 20: it is outside its range [0.5, 10]\n"
            "  param depth = 2.0 in [0.5, 10.0]\n"
            "        ^~~~~");
  EXPECT_EQ(s.params[0].value, 2.0);  // unchanged
}

TEST(LangError, SetParamNotFinite) {
  Scene s = scene_of(kParams);
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "z=inf"); }),
            "t.lfs:2:7: error: cannot set param 'z' to inf: it must be a finite number\n"
            "  param z = 1\n"
            "        ^");
}

TEST(LangError, SetMalformedAssignments) {
  Scene s = scene_of(kParams);
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "depth"); }),
            "t.lfs: error: cannot set 'depth': expected NAME=VALUE, found no '='");
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "depth=abc"); }),
            "t.lfs: error: cannot set 'depth=abc': expected NAME=VALUE, and 'abc' is not a "
            "number");
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "=3"); }),
            "t.lfs: error: cannot set '=3': expected NAME=VALUE, found no name before the '='");
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "depth="); }),
            "t.lfs: error: cannot set 'depth=': expected NAME=VALUE, found no value after the "
            "'='");
  EXPECT_EQ(error_of([&] { set_param_assignment(s, "depth=3x"); }),
            "t.lfs: error: cannot set 'depth=3x': expected NAME=VALUE, and '3x' is not a number");
}

TEST(LangError, SetAcceptsWellFormedValues) {
  Scene s = scene_of(kParams);
  set_param_assignment(s, "depth=3");
  EXPECT_EQ(s.params[0].value, 3.0);
  set_param_assignment(s, "depth=+0.5");
  EXPECT_EQ(s.params[0].value, 0.5);
  set_param_assignment(s, "z=-1e-3");
  EXPECT_EQ(s.params[1].value, -1e-3);
  set_param(s, "depth", 10.0);
  EXPECT_EQ(s.params[s.param_index("depth")].value, 10.0);
  EXPECT_EQ(s.param_index("nope"), -1);
}

// ---- Scene::diagnostic, as other passes use it -------------------------------------------------

TEST(LangError, DiagnosticAtANodeOfTheScene) {
  Scene s = scene_of("lightfield A = load(\"a.lf\")\nrender A");
  EXPECT_EQ(s.diagnostic(s.lightfields[0].loc, "cannot open 'a.lf'"),
            "t.lfs:1:16: error: cannot open 'a.lf'\n"
            "  lightfield A = load(\"a.lf\")\n"
            "                 ^~~~~~~~~~~~");
  EXPECT_EQ(s.diagnostic(SourceLoc{}, "no place"), "t.lfs: error: no place");
}

}  // namespace
}  // namespace lf::test
