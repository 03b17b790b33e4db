// Checking GLSL with glslang, without a GPU.
//
// Two users:
//  - the scene loader checks each `glsl apply|warp|blend` function of a scene on its own, so that
//    a mistake in a body is reported like every other scene error — file, line, column, the
//    line, a caret — before any GPU is touched;
//  - the tests of the GLSL generator compile every generated fragment program.
//
// Source-string numbers tell scene code from generated code: the text of a user function is
// preceded by `#line N 1`, so that glslang (and the GL driver) report lines inside it as the
// scene file's lines under source string 1, while generated code is source string 0. GLSL 4.50
// applies `#line L S` to the line after the directive, which then counts as line L.
#pragma once

#include <string>
#include <vector>

#include "ir.hpp"
#include "lf/scene.hpp"

namespace lf::glsl {

// Source-string numbers in `#line` directives and in glslang's messages.
inline constexpr int kGeneratedSource = 0;
inline constexpr int kSceneSource = 1;

// What every program declares before the user functions: the type a warp takes and returns.
extern const char* const kGlslPrelude;

// The GLSL name of a user function. Prefixed so that a scene name can never collide with a GLSL
// keyword, a built-in function or a name the generator emits.
std::string mangled_name(const GlslFunction& fn);

// The definition of `fn` as it goes into a program: "vec4 user_f(PARAMS)" (Ray for a warp,
// float for a blend) under `#line <fn.loc.line> 1`, then "{BODY}" under
// `#line <fn.body_loc.line> 1`, with PARAMS and BODY verbatim, ending in a line break. It must
// start a line of the program; the generator follows it with its own `#line N 0` to go back to
// counting generated lines.
std::string user_function_source(const GlslFunction& fn);

// One message of a glslang info log.
struct GlslMessage {
  bool error = true;  // false for warnings and notes
  int source = 0;     // the source-string number (kGeneratedSource or kSceneSource)
  int line = 0;       // 0 when the message has no place (link errors)
  std::string text;   // after "ERROR: S:L: ", e.g. "'foo' : undeclared identifier"
};

// Parses a glslang info log, e.g. "ERROR: 1:12: 'foo' : no matching overloaded function found".
// Indented lines continue the message before them (link errors list functions that way); the
// closing "N compilation errors.  No code generated." count is not a message.
std::vector<GlslMessage> parse_info_log(const std::string& log);

// Compiles and links a complete fragment shader (its own `#version 450 core` line) with glslang.
// Returns the errors (warnings are dropped), so empty means the shader is valid. Linking catches
// what a single compile does not: a missing main(), a declared function without a body, recursion.
// Safe to call from several threads.
std::vector<GlslMessage> check_fragment_shader(const std::string& source);

// Checks each user function of `scene` on its own, or only those whose indices into scene.glsl
// are in `used` (empty = all), in a harness that calls it as the generated program will:
//   apply: vec4 f(vec4, vec4)   warp: Ray f(Ray)   blend: float f(vec4)
// Throws lf::Error with a scene diagnostic on the first error:
//  - parameters that do not fit the kind: at the function's name, naming the required signature
//    ("a glsl apply function takes (vec4, vec4) and returns vec4");
//  - an error in the parameter list or the body: at the scene line glslang reports, and the place
//    on it of the token glslang names (else the line's first character), with glslang's message.
void check_user_functions(const Scene& scene, const std::vector<int>& used = {});

}  // namespace lf::glsl
