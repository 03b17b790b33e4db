// The front end's entry points (lf/scene.hpp): parse and check a scene, diagnostics, params.
#include "lf/scene.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "checker.hpp"
#include "diagnostics.hpp"
#include "glsl_check.hpp"
#include "ir.hpp"
#include "lf/error.hpp"
#include "parser.hpp"

namespace lf {

std::string Scene::diagnostic(const SourceLoc& loc, const std::string& message) const {
  return lang::SourceText(file, source).format(loc, "error", message);
}

int Scene::param_index(const std::string& name) const {
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].name == name) return int(i);
  return -1;
}

Scene parse_scene_text(const std::string& text, const std::filesystem::path& file) {
  Scene scene;
  scene.file = file;
  scene.source = text;
  // The SourceText views scene.source, which stays put until parse_scene_text returns.
  lang::SourceText source(scene.file, scene.source);
  lang::Program program = lang::parse_program(source);
  lang::check_program(program, source, scene);
  // GLSL bodies are checked with glslang as the scene loads, each on its own, so a
  // mistake in one is reported at its scene line and column whatever backend will render.
  glsl::check_user_functions(scene);
  return scene;
}

Scene parse_scene(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": error: cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(file.string() + ": error: cannot read the scene file");
  return parse_scene_text(text.str(), file);
}

namespace {

// "[0.5, 10]"; an open side shows as -inf or inf.
std::string range_text(const ParamDecl& p) {
  return lang::format_range(p.min.value_or(-HUGE_VAL), p.max.value_or(HUGE_VAL));
}

// "depth, z", or a note that there are none.
std::string param_list(const Scene& scene) {
  if (scene.params.empty()) return "the scene declares no params";
  std::string names;
  for (const auto& p : scene.params) names += (names.empty() ? "" : ", ") + p.name;
  return "the scene's params are " + names;
}

}  // namespace

void set_param(Scene& scene, const std::string& name, double value) {
  // These errors come from the command line or a slider, not from the scene text: unknown names
  // have no place to show; a bad value points at the param's declaration and its range.
  int index = scene.param_index(name);
  if (index < 0) {
    std::vector<std::string> names;
    for (const auto& p : scene.params) names.push_back(p.name);
    std::string message =
        "cannot set '" + name + "': there is no param of that name (" + param_list(scene) + ")";
    std::string guess = lang::closest_name(name, names);
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    throw Error(scene.diagnostic(SourceLoc{0, 0, 0}, message));
  }
  ParamDecl& p = scene.params[size_t(index)];
  const std::string shown = lang::format_number(value);
  if (!std::isfinite(value))
    throw Error(scene.diagnostic(
        p.loc, "cannot set param '" + name + "' to " + shown + ": it must be a finite number"));
  if ((p.min && value < *p.min) || (p.max && value > *p.max))
    throw Error(scene.diagnostic(p.loc, "cannot set param '" + name + "' to " + shown +
                                            ": it is outside its range " + range_text(p)));
  p.value = value;
}

void set_param_assignment(Scene& scene, const std::string& assignment) {
  const auto malformed = [&](const std::string& why) {
    throw Error(scene.diagnostic(SourceLoc{0, 0, 0},
                                 "cannot set '" + assignment + "': expected NAME=VALUE, " + why));
  };
  size_t eq = assignment.find('=');
  if (eq == std::string::npos) malformed("found no '='");
  const std::string name = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (name.empty()) malformed("found no name before the '='");
  if (text.empty()) malformed("found no value after the '='");
  // from_chars takes no leading '+' and no spaces; it does take "inf" and "nan", which
  // set_param rejects as not finite.
  double value = 0.0;
  const char* first = text.data() + (text[0] == '+' ? 1 : 0);
  const char* last = text.data() + text.size();
  auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || end != last) malformed("and '" + text + "' is not a number");
  set_param(scene, name, value);
}

namespace {

// Rewrites a tree with every Param replaced by its value, refolding on the way up. Subtrees
// without params are returned as they are, and shared subtrees stay shared (ir::Mutator).
class ParamBinder : public ir::Mutator {
 public:
  explicit ParamBinder(const Scene& scene) : scene_(scene), source_(scene.file, scene.source) {}

 protected:
  ir::NodePtr visit(const ir::NodePtr& node) override {
    if (node->op == ir::Op::Param) {
      const int i = node->param_index();
      LF_CHECK(i >= 0 && i < int(scene_.params.size()), "param index");
      return ir::constant(scene_.params[size_t(i)].value, node->loc);
    }
    ir::NodePtr rebuilt = mutate_kids(node);
    return rebuilt == node ? node : ir::fold(rebuilt, source_);
  }

 private:
  const Scene& scene_;
  lang::SourceText source_;
};

}  // namespace

ir::NodePtr bind_params(const Scene& scene, const ir::NodePtr& node) {
  if (!node) return node;
  return ParamBinder(scene).mutate(node);
}

}  // namespace lf
