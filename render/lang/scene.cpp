// The front end's entry points (lf/scene.hpp): parse and check a scene, diagnostics, params.
#include "lf/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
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
  std::string names;
  for (const auto& p : scene.params)
    if (!p.hidden) names += (names.empty() ? "" : ", ") + p.name;
  if (names.empty()) return "the scene declares no params";
  return "the scene's params are " + names;
}

}  // namespace

void set_param(Scene& scene, const std::string& name, double value) {
  // These errors come from the command line or a slider, not from the scene text: unknown names
  // have no place to show; a bad value points at the param's declaration and its range.
  int index = scene.param_index(name);
  if (index < 0 || scene.params[size_t(index)].hidden) {
    std::vector<std::string> names;
    for (const auto& p : scene.params)
      if (!p.hidden) names.push_back(p.name);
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

// ---- lfedit view's camera motion ----------------------------------------------------------------

namespace {

constexpr const char* kViewMotionParams[7] = {"view.axis_x",  "view.axis_y",   "view.axis_z",
                                              "view.degrees", "view.offset_x", "view.offset_y",
                                              "view.offset_z"};

// A rotation's unit axis and angle in degrees (the axis (0, 1, 0) for no rotation), from the
// quaternion of the rotation, which stays accurate near 0 and 180 degrees.
void axis_angle(const Mat4& m, Vec3* axis, double* degrees) {
  const glm::dmat3 r(m);
  const double trace = r[0][0] + r[1][1] + r[2][2];
  // The largest of 4w^2, 4x^2, 4y^2, 4z^2 gives the best-conditioned start (glm's column-major
  // r[col][row]).
  double w, x, y, z;
  if (trace > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    w = 0.25 * s;
    x = (r[1][2] - r[2][1]) / s;
    y = (r[2][0] - r[0][2]) / s;
    z = (r[0][1] - r[1][0]) / s;
  } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]);
    w = (r[1][2] - r[2][1]) / s;
    x = 0.25 * s;
    y = (r[1][0] + r[0][1]) / s;
    z = (r[2][0] + r[0][2]) / s;
  } else if (r[1][1] > r[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]);
    w = (r[2][0] - r[0][2]) / s;
    x = (r[1][0] + r[0][1]) / s;
    y = 0.25 * s;
    z = (r[2][1] + r[1][2]) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]);
    w = (r[0][1] - r[1][0]) / s;
    x = (r[2][0] + r[0][2]) / s;
    y = (r[2][1] + r[1][2]) / s;
    z = 0.25 * s;
  }
  if (w < 0.0) w = -w, x = -x, y = -y, z = -z;
  const double sin_half = std::sqrt(x * x + y * y + z * z);
  if (!(sin_half > 1e-15)) {
    *axis = Vec3(0.0, 1.0, 0.0);
    *degrees = 0.0;
    return;
  }
  *axis = Vec3(x, y, z) / sin_half;
  *degrees = 2.0 * std::atan2(sin_half, w) * 180.0 / M_PI;
}

void check_rigid(const Mat4& m) {
  const glm::dmat3 r(m);
  const glm::dmat3 gram = glm::transpose(r) * r;
  double off = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) off = std::max(off, std::abs(gram[i][j] - (i == j ? 1.0 : 0.0)));
  bool finite = true;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) finite = finite && std::isfinite(m[i][j]);
  if (!finite || off > 1e-6 || glm::determinant(r) < 0.0 || m[0][3] != 0.0 || m[1][3] != 0.0 ||
      m[2][3] != 0.0 || m[3][3] != 1.0)
    throw Error("the camera motion is not a rotation and a translation");
}

// "0.25" with 9 significant digits, "-0" as "0".
std::string short_number(double v) {
  if (std::abs(v) < 5e-13) v = 0.0;
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

}  // namespace

int add_view_motion(Scene& scene) {
  LF_CHECK(scene.render, "add_view_motion of a scene without a render expression");
  const int first = int(scene.params.size());
  const double start[7] = {0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  std::vector<ir::NodePtr> p;
  for (int k = 0; k < 7; ++k) {
    ParamDecl d;
    d.name = kViewMotionParams[k];
    d.value = start[k];
    d.hidden = true;
    d.loc = scene.render_loc;
    scene.params.push_back(d);
    p.push_back(ir::make_param(first + k, d.name, scene.render_loc));
  }
  const SourceLoc& loc = scene.render_loc;
  auto vec = [&](int k) {
    return ir::make(ir::Op::MakeVec3, ir::Type::Vec3, loc,
                    {p[size_t(k)], p[size_t(k + 1)], p[size_t(k + 2)]});
  };
  // V = translate(offset) * rotate(axis, degrees); the world moves by V^-1.
  const ir::NodePtr v =
      ir::make(ir::Op::Compose, ir::Type::Transform, loc,
               {ir::make(ir::Op::Translate, ir::Type::Transform, loc, {vec(4)}),
                ir::make(ir::Op::Rotate, ir::Type::Transform, loc, {vec(0), p[3]})});
  scene.render = ir::move_camera(scene.render, ir::inverse_transform(v));
  return first;
}

void set_view_motion(Scene& scene, int first_param, const Mat4& motion) {
  LF_CHECK(first_param >= 0 && first_param + 7 <= int(scene.params.size()) &&
               scene.params[size_t(first_param)].name == kViewMotionParams[0],
           "set_view_motion: not the params add_view_motion made");
  check_rigid(motion);
  Vec3 axis;
  double degrees = 0.0;
  axis_angle(motion, &axis, &degrees);
  const double values[7] = {axis.x,       axis.y,       axis.z,      degrees,
                            motion[3][0], motion[3][1], motion[3][2]};
  for (int k = 0; k < 7; ++k) scene.params[size_t(first_param + k)].value = values[k];
}

std::string camera_statement(const Mat4& motion) {
  check_rigid(motion);
  Vec3 axis;
  double degrees = 0.0;
  axis_angle(motion, &axis, &degrees);
  const Vec3 t(motion[3]);
  const bool moved =
      short_number(t.x) != "0" || short_number(t.y) != "0" || short_number(t.z) != "0";
  const bool turned = short_number(degrees) != "0";
  std::string out = "camera ";
  if (moved || !turned)
    out += "translate(" + short_number(t.x) + ", " + short_number(t.y) + ", " + short_number(t.z) +
           ")";
  if (moved && turned) out += " * ";
  if (turned)
    out += "rotate(axis: (" + short_number(axis.x) + ", " + short_number(axis.y) + ", " +
           short_number(axis.z) + "), degrees: " + short_number(degrees) + ")";
  return out;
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
