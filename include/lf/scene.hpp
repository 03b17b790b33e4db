// The compositing language (render/lang/LANGUAGE.md): loading a scene file, checking it, and
// setting its params. The typed IR the front end produces is private to the renderer
// (render/lang/ir.hpp).
//
// parse_scene() runs the lexer, the parser (a syntax tree with a visitor), name resolution,
// the type checker and constant folding, and returns a Scene whose `render` is a typed IR tree:
// every declaration is inlined (names resolve to shared subtrees), every call is resolved to an
// IR operator, and every subtree without params or lens variables is folded to a constant.
// Errors are lf::Error with a message in the form
//
//   scene.lfs:3:17: error: undefined name 'flowr'
//     lightfield f2 = flowr at translate(0.3, 0, 0)
//                     ^~~~~
//
// (file, line, column, the line itself, a caret under the place).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lf/geometry.hpp"

namespace lf {

struct SourceLoc {
  int line = 0;    // 1-based; 0 = no location
  int column = 0;  // 1-based, in characters
  int length = 1;  // characters to underline
};

namespace ir {
struct Node;  // the typed IR (render/lang/ir.hpp, private to the renderer)
using NodePtr = std::shared_ptr<const Node>;
}  // namespace ir

struct LightFieldDecl {
  std::string name;            // the first declaration name it was bound to, or "" if inline
  std::filesystem::path path;  // resolved against the scene file's folder
  SourceLoc loc;               // of the load(...) form
};

struct ParamDecl {
  std::string name;
  double value = 0.0;              // default, or the --set override
  std::optional<double> min, max;  // the optional `in [a, b]` range
  SourceLoc loc;
  // Made by lfedit, not written in the file (lfedit view's camera motion, add_view_motion): not
  // a slider, not settable with --set, not written back into the file's text.
  bool hidden = false;
};

struct GlslFunction {
  enum class Kind { Apply, Warp, Blend };
  Kind kind = Kind::Apply;
  std::string name;
  std::string params;  // the parameter list text between the parentheses
  std::string body;    // the text between the braces, verbatim
  SourceLoc loc;       // of the name
  SourceLoc body_loc;  // of the first character after '{' (for mapping glslang errors)
};

struct Scene {
  std::filesystem::path file;               // the scene file (or a name given for text)
  std::string source;                       // its full text, for diagnostics
  std::vector<LightFieldDecl> lightfields;  // one per distinct load() path, in first-use order
  std::vector<ParamDecl> params;
  std::vector<GlslFunction> glsl;
  ir::NodePtr render;  // Type Image or Clear (a LightField is projected through the
                       // canonical pinhole, noted in implicit_project)
  bool implicit_project = false;
  SourceLoc render_loc;
  // The `camera T` statement: every projection looks through its eye, screen and lens samples
  // moved by the transform T (render already has it applied: each projection's field F reads
  // as `F at T^-1`). Null where the scene has none.
  ir::NodePtr camera;
  SourceLoc camera_loc;  // of T
  // The statement's bytes in `source`, from `camera` to the end of T (both 0 where none), for
  // lfedit view to write the scene back with another camera.
  size_t camera_begin = 0, camera_end = 0;

  // Formats a diagnostic at `loc` in this scene (the form shown in the header comment).
  std::string diagnostic(const SourceLoc& loc, const std::string& message) const;
  int param_index(const std::string& name) const;  // -1 when absent
};

// Parses and checks a scene file. Throws lf::Error (a diagnostic) on the first error.
Scene parse_scene(const std::filesystem::path& file);
// The same for text; `file` names it in messages and its folder resolves relative paths.
Scene parse_scene_text(const std::string& text, const std::filesystem::path& file);

// Applies `--set NAME=VALUE`: unknown names and values outside the declared range are errors.
void set_param(Scene& scene, const std::string& name, double value);
// Parses "NAME=VALUE" and applies it.
void set_param_assignment(Scene& scene, const std::string& assignment);

// lfedit view's camera: a rigid motion V of every projection's eye, screen and lens samples,
// in the frame of the scene's own camera C (the scene renders as if its camera were C * V).
// Adds seven hidden params (the rotation's axis x, y, z and degrees, the translation x, y, z)
// and returns the index of the first; V starts as the identity. The params reach the GPU program
// as uniforms, so moving V recompiles nothing.
int add_view_motion(Scene& scene);
// Sets V: `motion`'s upper 3x3 must be a rotation (lf::Error otherwise), its last column the
// translation.
void set_view_motion(Scene& scene, int first_param, const Mat4& motion);
// The statement `camera translate(x, y, z) * rotate(axis: (x, y, z), degrees: d)` for a rigid
// motion (numbers with 9 significant digits; the parts that are the identity left out, and
// `camera translate(0, 0, 0)` for the identity).
std::string camera_statement(const Mat4& motion);

}  // namespace lf
