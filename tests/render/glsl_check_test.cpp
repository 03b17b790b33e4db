// glslang checks of user GLSL (render/glsl_check.hpp): one test per diagnostic, each asserting
// the whole message — the scene's file:line:col, the text, the line and the caret — plus the
// pieces underneath (the #line convention, info log parsing, whole-shader checks).
#include "glsl_check.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lf/error.hpp"
#include "lf/scene.hpp"

namespace lf::glsl {
namespace {

// The front end keeps GLSL bodies with their places; these scenes have nothing else to check.
// parse_scene_text checks the functions as the scene loads.
Scene scene_of(const std::string& glsl_lines) {
  return parse_scene_text(glsl_lines + "render clear\n", "/mem/g.lfs");
}

// The diagnostic check_user_functions throws for `glsl_lines`; empty (and a failure) if none.
// Loading a scene checks its functions already (parse_scene_text calls check_user_functions),
// so the diagnostic comes from either step.
std::string glsl_error(const std::string& glsl_lines) {
  try {
    Scene scene = scene_of(glsl_lines);
    check_user_functions(scene);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a glsl error from:\n" << glsl_lines;
  return "";
}

// ---- the text that goes into a program --------------------------------------------------------

TEST(GlslSource, MangledNameIsPrefixed) {
  Scene scene = scene_of("glsl apply float(vec4 a, vec4 b) { return a; }\n");
  EXPECT_EQ(mangled_name(scene.glsl[0]), "user_float");
}

TEST(GlslSource, LineDirectivesPutNameAndBodyOnTheirSceneLines) {
  Scene scene = scene_of(
      "# a comment\n"
      "glsl warp w(Ray r)\n"
      "{\n"
      "  return r;\n"
      "}\n");
  EXPECT_EQ(user_function_source(scene.glsl[0]),
            "#line 2 1\n"
            "Ray user_w(Ray r)\n"
            "#line 3 1\n"
            "{\n"
            "  return r;\n"
            "}\n");
}

TEST(GlslSource, EachKindHasItsReturnType) {
  Scene scene = scene_of(
      "glsl apply a(vec4 x, vec4 y) { return x; }\n"
      "glsl blend b(vec4 c) { return c.a; }\n");
  EXPECT_EQ(user_function_source(scene.glsl[0]),
            "#line 1 1\nvec4 user_a(vec4 x, vec4 y)\n#line 1 1\n{ return x; }\n");
  EXPECT_EQ(user_function_source(scene.glsl[1]),
            "#line 2 1\nfloat user_b(vec4 c)\n#line 2 1\n{ return c.a; }\n");
}

TEST(GlslSource, PreludeDeclaresRay) {
  EXPECT_STREQ(kGlslPrelude, "struct Ray { vec3 origin; vec3 dir; };\n");
}

// ---- info logs --------------------------------------------------------------------------------

TEST(GlslInfoLog, ParsesSourceLineAndText) {
  std::vector<GlslMessage> m = parse_info_log(
      "ERROR: 1:12: 'foo' : no matching overloaded function found \n"
      "WARNING: 0:3: 'user_a__b' : identifiers containing consecutive underscores (\"__\") are "
      "reserved\n"
      "ERROR: 1:12: '' : compilation terminated \n"
      "ERROR: 2 compilation errors.  No code generated.\n"
      "\n");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_TRUE(m[0].error);
  EXPECT_EQ(m[0].source, 1);
  EXPECT_EQ(m[0].line, 12);
  EXPECT_EQ(m[0].text, "'foo' : no matching overloaded function found");
  EXPECT_FALSE(m[1].error);
  EXPECT_EQ(m[1].source, 0);
  EXPECT_EQ(m[1].line, 3);
  EXPECT_EQ(m[2].text, "'' : compilation terminated");
}

TEST(GlslInfoLog, LinkErrorsHaveNoPlaceAndContinueOnIndentedLines) {
  std::vector<GlslMessage> m = parse_info_log(
      "ERROR: Linking fragment stage: Recursion detected:\n"
      "    user_f(vf4;vf4; calling user_f(vf4;vf4;\n");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_TRUE(m[0].error);
  EXPECT_EQ(m[0].line, 0);
  EXPECT_EQ(m[0].text,
            "Linking fragment stage: Recursion detected: user_f(vf4;vf4; calling user_f(vf4;vf4;");
}

TEST(GlslInfoLog, EmptyLogHasNoMessages) { EXPECT_TRUE(parse_info_log("").empty()); }

// ---- whole shaders ----------------------------------------------------------------------------

TEST(GlslShader, TinyShaderCompiles) {
  EXPECT_TRUE(check_fragment_shader("#version 450 core\nvoid main() {}\n").empty());
}

TEST(GlslShader, ErrorNamesGeneratedSourceAndLine) {
  std::vector<GlslMessage> m = check_fragment_shader(
      "#version 450 core\n"
      "layout(location = 0) out vec4 color;\n"
      "void main() {\n"
      "  color = vec3(1.0);\n"
      "}\n");
  ASSERT_FALSE(m.empty());
  EXPECT_TRUE(m[0].error);
  EXPECT_EQ(m[0].source, kGeneratedSource);
  EXPECT_EQ(m[0].line, 4);
  // The text as glslang wrote it, spacing included (diagnostics tidy it, not the parser).
  EXPECT_EQ(m[0].text,
            "'assign' :  cannot convert from ' const 3-component vector of float' to "
            "'layout( location=0) out 4-component vector of float'");
}

TEST(GlslShader, LinkingCatchesMissingMain) {
  std::vector<GlslMessage> m = check_fragment_shader("#version 450 core\n");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].line, 0);
  EXPECT_EQ(m[0].text,
            "Linking fragment stage: Missing entry point: Each stage requires one entry point");
}

TEST(GlslShader, UserFunctionKeepsSceneLinesInAProgram) {
  // A program assembled the way the generator does it: errors inside the user function come
  // back as scene lines under source 1.
  Scene scene = scene_of(
      "\n"
      "glsl blend b(vec4 c) {\n"
      "  return c.a;\n"
      "}\n");
  scene.glsl[0].body = "\n  return c.k;\n";  // broken after loading, which would refuse it
  std::string program = std::string("#version 450 core\n") + kGlslPrelude +
                        user_function_source(scene.glsl[0]) + "#line 100 0\nvoid main() {}\n";
  std::vector<GlslMessage> m = check_fragment_shader(program);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m[0].source, kSceneSource);
  EXPECT_EQ(m[0].line, 3);
}

// ---- functions that are fine ------------------------------------------------------------------

TEST(GlslCheck, FineApply) {
  EXPECT_NO_THROW(check_user_functions(
      scene_of("glsl apply screen2(vec4 a, vec4 b) { return a + b - a * b; }\n")));
}

TEST(GlslCheck, FineWarp) {
  EXPECT_NO_THROW(check_user_functions(scene_of(
      "glsl warp wobble(Ray r) { r.origin.x += 0.01 * sin(20.0 * r.origin.y); return r; }\n")));
}

TEST(GlslCheck, FineBlend) {
  EXPECT_NO_THROW(check_user_functions(scene_of("glsl blend half(vec4 c) { return 0.5; }\n")));
}

TEST(GlslCheck, OnlyTheUsedFunctionsAreChecked) {
  // A scene that loads, whose first function is then broken in memory (loading would refuse it).
  Scene scene = scene_of(
      "glsl blend broken(vec4 c) { return 1.0; }\n"
      "glsl blend fine(vec4 c) { return c.a; }\n");
  scene.glsl[0].body = " return nope; ";
  EXPECT_NO_THROW(check_user_functions(scene, {1}));
  EXPECT_THROW(check_user_functions(scene, {0}), Error);
}

// ---- diagnostics ------------------------------------------------------------------------------

TEST(GlslError, MissingSemicolon) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) { vec4 c = a + b return c; }\n"),
            "/mem/g.lfs:1:47: error: in glsl apply 'f': syntax error, unexpected RETURN, "
            "expecting COMMA or SEMICOLON\n"
            "  glsl apply f(vec4 a, vec4 b) { vec4 c = a + b return c; }\n"
            "                                                ^~~~~~");
}

TEST(GlslError, Vec3AssignedToVec4) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) { vec4 c = a.xyz; return c; }\n"),
            "/mem/g.lfs:1:39: error: in glsl apply 'f': '=' : cannot convert from 'temp "
            "3-component vector of float' to 'temp 4-component vector of float'\n"
            "  glsl apply f(vec4 a, vec4 b) { vec4 c = a.xyz; return c; }\n"
            "                                        ^");
}

TEST(GlslError, Vec4AssignedToFloat) {
  EXPECT_EQ(glsl_error("glsl blend h(vec4 c) { float x = c; return x; }\n"),
            "/mem/g.lfs:1:32: error: in glsl blend 'h': '=' : cannot convert from 'in "
            "4-component vector of float' to 'temp float'\n"
            "  glsl blend h(vec4 c) { float x = c; return x; }\n"
            "                                 ^");
}

TEST(GlslError, WrongReturnTypeNamesTheKindsType) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) { return 1.0; }\n"),
            "/mem/g.lfs:1:32: error: in glsl apply 'f': 'return' : cannot convert return value "
            "to function return type (a glsl apply function returns vec4)\n"
            "  glsl apply f(vec4 a, vec4 b) { return 1.0; }\n"
            "                                 ^~~~~~");
}

TEST(GlslError, ApplyWithOneParameter) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a) { return a; }\n"),
            "/mem/g.lfs:1:12: error: glsl apply 'f' takes (vec4 a), but a glsl apply function "
            "takes (vec4, vec4) and returns vec4\n"
            "  glsl apply f(vec4 a) { return a; }\n"
            "             ^");
}

TEST(GlslError, WarpTakingVec4) {
  // The body is wrong for a warp too (c.origin); the signature is what the user must fix.
  EXPECT_EQ(glsl_error("param k = 1\n"
                       "glsl warp shift(vec4 c) { c.origin.x += 1.0; return c; }\n"),
            "/mem/g.lfs:2:11: error: glsl warp 'shift' takes (vec4 c), but a glsl warp function "
            "takes (Ray) and returns Ray\n"
            "  glsl warp shift(vec4 c) { c.origin.x += 1.0; return c; }\n"
            "            ^~~~~");
}

TEST(GlslError, BlendWithNoParameters) {
  EXPECT_EQ(glsl_error("glsl blend h() { return 0.5; }\n"),
            "/mem/g.lfs:1:12: error: glsl blend 'h' takes (), but a glsl blend function takes "
            "(vec4) and returns float\n"
            "  glsl blend h() { return 0.5; }\n"
            "             ^");
}

TEST(GlslError, UnknownTypeInParameters) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, colour b) { return a; }\n"),
            "/mem/g.lfs:1:13: error: in glsl apply 'f': syntax error, unexpected IDENTIFIER\n"
            "  glsl apply f(vec4 a, colour b) { return a; }\n"
            "              ^~~~~~~~~~~~~~~~~~");
}

TEST(GlslError, UndefinedFunction) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) { return blur(a, b); }\n"),
            "/mem/g.lfs:1:39: error: in glsl apply 'f': 'blur' : no matching overloaded "
            "function found\n"
            "  glsl apply f(vec4 a, vec4 b) { return blur(a, b); }\n"
            "                                        ^~~~");
}

TEST(GlslError, UndefinedVariable) {
  EXPECT_EQ(glsl_error("glsl blend h(vec4 c) { return c.a * gain; }\n"),
            "/mem/g.lfs:1:37: error: in glsl blend 'h': 'gain' : undeclared identifier\n"
            "  glsl blend h(vec4 c) { return c.a * gain; }\n"
            "                                      ^~~~");
}

TEST(GlslError, TokenIsSearchedAfterTheBodyStart) {
  // 'a' also stands in the parameter list, on the same line; the error is the body's.
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) { vec4 a = b; return a; }\n"),
            "/mem/g.lfs:1:37: error: in glsl apply 'f': 'a' : redefinition\n"
            "  glsl apply f(vec4 a, vec4 b) { vec4 a = b; return a; }\n"
            "                                      ^");
}

TEST(GlslError, ErrorOnTheThirdBodyLine) {
  EXPECT_EQ(glsl_error("param k = 1\n"
                       "\n"
                       "glsl warp w(Ray r) {\n"
                       "  vec3 o = r.origin;\n"
                       "  o.y += 0.5;\n"
                       "  r.origin = o * scale;\n"
                       "  return r;\n"
                       "}\n"),
            "/mem/g.lfs:6:18: error: in glsl warp 'w': 'scale' : undeclared identifier\n"
            "    r.origin = o * scale;\n"
            "                   ^~~~~");
}

TEST(GlslError, SyntaxErrorWithoutASpellingPointsAtTheLine) {
  // A missing ';' at a line's end is found at the next token, here a name: glslang names only
  // its class (IDENTIFIER), so the line's first character is shown.
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) {\n"
                       "  vec4 c = a * b\n"
                       "  c.a = 1.0;\n"
                       "  return c;\n"
                       "}\n"),
            "/mem/g.lfs:3:3: error: in glsl apply 'f': syntax error, unexpected IDENTIFIER, "
            "expecting COMMA or SEMICOLON\n"
            "    c.a = 1.0;\n"
            "    ^");
}

TEST(GlslError, AssignmentIsFoundWhereItStandsAlone) {
  // glslang calls the operator 'assign'; the '=' shown is not the first half of '=='.
  EXPECT_EQ(glsl_error("glsl blend h(vec4 c) { if (c.a == 1.0) c = c.rgb; return c.a; }\n"),
            "/mem/g.lfs:1:42: error: in glsl blend 'h': 'assign' : cannot convert from 'temp "
            "3-component vector of float' to 'in 4-component vector of float'\n"
            "  glsl blend h(vec4 c) { if (c.a == 1.0) c = c.rgb; return c.a; }\n"
            "                                           ^");
}

TEST(GlslError, MissingReturnIsShownAtTheName) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) {\n"
                       "  vec4 c = a * b;\n"
                       "}\n"),
            "/mem/g.lfs:1:12: error: in glsl apply 'f': function does not return a value: f (a "
            "glsl apply function returns vec4)\n"
            "  glsl apply f(vec4 a, vec4 b) {\n"
            "             ^");
}

TEST(GlslError, RecursionIsShownAtTheName) {
  EXPECT_EQ(glsl_error("glsl apply f(vec4 a, vec4 b) { return user_f(a, b); }\n"),
            "/mem/g.lfs:1:12: error: in glsl apply 'f': Linking fragment stage: Recursion "
            "detected: f(vf4;vf4; calling f(vf4;vf4;\n"
            "  glsl apply f(vec4 a, vec4 b) { return user_f(a, b); }\n"
            "             ^");
}

}  // namespace
}  // namespace lf::glsl
