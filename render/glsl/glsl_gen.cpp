// GLSL generation (see glsl_gen.hpp).
#include "glsl_gen.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <sstream>

#include "field_program.hpp"
#include "glsl_check.hpp"
#include "lf/error.hpp"

namespace lf::gpu {

using ir::Node;
using ir::Op;

std::string glsl_float(double v) {
  if (!std::isfinite(v)) internal_error(__FILE__, __LINE__, "non-finite constant in GLSL");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", double(float(v)));
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

namespace {

std::string vec3_literal(const Vec3& v) {
  return "vec3(" + glsl_float(v.x) + ", " + glsl_float(v.y) + ", " + glsl_float(v.z) + ")";
}

// Helper functions, emitted only when a scene uses them.
const std::map<std::string, std::string>& helper_library() {
  static const std::map<std::string, std::string> lib = {
      {"lf_xform",
       "Ray lf_xform(mat4 m, Ray r) { return Ray((m * vec4(r.origin, 1.0)).xyz, mat3(m) * r.dir); "
       "}\n"},
      {"lf_translate",
       "mat4 lf_translate(vec3 t) { mat4 m = mat4(1.0); m[3] = vec4(t, 1.0); return m; }\n"},
      {"lf_scale", "mat4 lf_scale(float s) { mat4 m = mat4(s); m[3][3] = 1.0; return m; }\n"},
      {"lf_rotate",
       "mat4 lf_rotate(vec3 axis, float degrees) {\n"
       "  vec3 a = normalize(axis);\n"
       "  float c = cos(radians(degrees)), s = sin(radians(degrees));\n"
       "  mat3 k = mat3(0.0, a.z, -a.y, -a.z, 0.0, a.x, a.y, -a.x, 0.0);\n"
       "  return mat4(c * mat3(1.0) + s * k + (1.0 - c) * outerProduct(a, a));\n"
       "}\n"},
      {"lf_plane_points",
       "// Where the line of r meets the planes (uo, ur, uu) and (so, sr, su).\n"
       "bool lf_plane_points(Ray r, vec3 uo, vec3 ur, vec3 uu, vec3 so, vec3 sr, vec3 su,\n"
       "                     out vec3 pu, out vec3 ps) {\n"
       "  vec3 nu = cross(ur, uu), ns = cross(sr, su);\n"
       "  float du = dot(nu, r.dir), ds = dot(ns, r.dir), len = length(r.dir);\n"
       "  if (!(abs(du) > 1e-7 * length(nu) * len) || !(abs(ds) > 1e-7 * length(ns) * len)) {\n"
       "    pu = vec3(0.0);\n"
       "    ps = vec3(0.0);\n"
       "    return false;\n"
       "  }\n"
       "  pu = r.origin + dot(nu, uo - r.origin) / du * r.dir;\n"
       "  ps = r.origin + dot(ns, so - r.origin) / ds * r.dir;\n"
       "  return true;\n"
       "}\n"},
      {"lf_twist",
       "// The paper's F_twist: each plane point turns about the axis by rate * its height.\n"
       "Ray lf_twist(Ray r, inout bool ok, vec3 axis, vec3 origin, float rate, mat4 to_frame,\n"
       "             vec3 uo, vec3 ur, vec3 uu, vec3 so, vec3 sr, vec3 su) {\n"
       "  vec3 pu, ps;\n"
       "  mat3 l = mat3(to_frame);\n"
       "  if (!lf_plane_points(r, (to_frame * vec4(uo, 1.0)).xyz, l * ur, l * uu,\n"
       "                       (to_frame * vec4(so, 1.0)).xyz, l * sr, l * su, pu, ps)) {\n"
       "    ok = false;\n"
       "    return r;\n"
       "  }\n"
       "  vec3 a = normalize(axis);\n"
       "  vec3 turned[2];\n"
       "  vec3 p[2] = vec3[2](pu, ps);\n"
       "  for (int i = 0; i < 2; ++i) {\n"
       "    vec3 v = p[i] - origin;\n"
       "    float ang = rate * dot(v, a), c = cos(ang), s = sin(ang);\n"
       "    turned[i] = origin + v * c + cross(a, v) * s + a * (dot(a, v) * (1.0 - c));\n"
       "  }\n"
       "  vec3 d = turned[1] - turned[0];\n"
       "  if (!(dot(d, d) > 0.0)) ok = false;\n"
       "  return Ray(turned[0], d);\n"
       "}\n"},
      {"lf_blend_mix",
       "// The paper's F_look: two warped rays mixed through their plane points, F1 weighted by\n"
       "// d2 / (d1 + d2), d the distance from w1 and w2 to the ray.\n"
       "Ray lf_blend_mix(Ray r, Ray r1, bool ok1, Ray r2, bool ok2, vec3 w1, vec3 w2, inout bool "
       "ok,\n"
       "                 mat4 to_frame, vec3 uo, vec3 ur, vec3 uu, vec3 so, vec3 sr, vec3 su) {\n"
       "  if (!ok1 && !ok2) { ok = false; return r; }\n"
       "  if (!ok1 || !ok2) return ok1 ? r1 : r2;\n"
       "  float len = length(r.dir);\n"
       "  float d1 = length(cross(w1 - r.origin, r.dir)) / len;\n"
       "  float d2 = length(cross(w2 - r.origin, r.dir)) / len;\n"
       "  float w = d1 + d2 > 0.0 ? d2 / (d1 + d2) : 0.5;\n"
       "  mat3 l = mat3(to_frame);\n"
       "  vec3 UO = (to_frame * vec4(uo, 1.0)).xyz, SO = (to_frame * vec4(so, 1.0)).xyz;\n"
       "  vec3 pu1, ps1, pu2, ps2;\n"
       "  if (!lf_plane_points(r1, UO, l * ur, l * uu, SO, l * sr, l * su, pu1, ps1) ||\n"
       "      !lf_plane_points(r2, UO, l * ur, l * uu, SO, l * sr, l * su, pu2, ps2)) {\n"
       "    ok = false;\n"
       "    return r;\n"
       "  }\n"
       "  vec3 pu = mix(pu2, pu1, w), ps = mix(ps2, ps1, w);\n"
       "  if (!(dot(ps - pu, ps - pu) > 0.0)) ok = false;\n"
       "  return Ray(pu, ps - pu);\n"
       "}\n"},
      {"lf_to_light",
       "// to_light(): the shadow ray from where r meets the receiver's ST plane (so, sr, su, "
       "moved\n"
       "// by m) toward the light.\n"
       "Ray lf_to_light(Ray r, inout bool ok, vec3 light, mat4 m, vec3 so, vec3 sr, vec3 su) {\n"
       "  vec3 o = (m * vec4(so, 1.0)).xyz, n = cross(mat3(m) * sr, mat3(m) * su);\n"
       "  float dn = dot(n, r.dir);\n"
       "  if (!(abs(dn) > 1e-7 * length(n) * length(r.dir))) { ok = false; return r; }\n"
       "  vec3 x = r.origin + dot(n, o - r.origin) / dn * r.dir;\n"
       "  vec3 d = light - x;\n"
       "  if (!(dot(d, d) > 0.0)) ok = false;\n"
       "  return Ray(x, d);\n"
       "}\n"},
      {"pd_over", "vec4 pd_over(vec4 a, vec4 b) { return a + b * (1.0 - a.a); }\n"},
      {"pd_dest_over", "vec4 pd_dest_over(vec4 a, vec4 b) { return a * (1.0 - b.a) + b; }\n"},
      {"pd_in", "vec4 pd_in(vec4 a, vec4 b) { return a * b.a; }\n"},
      {"pd_dest_in", "vec4 pd_dest_in(vec4 a, vec4 b) { return b * a.a; }\n"},
      {"pd_out", "vec4 pd_out(vec4 a, vec4 b) { return a * (1.0 - b.a); }\n"},
      {"pd_dest_out", "vec4 pd_dest_out(vec4 a, vec4 b) { return b * (1.0 - a.a); }\n"},
      {"pd_atop", "vec4 pd_atop(vec4 a, vec4 b) { return a * b.a + b * (1.0 - a.a); }\n"},
      {"pd_dest_atop", "vec4 pd_dest_atop(vec4 a, vec4 b) { return a * (1.0 - b.a) + b * a.a; }\n"},
      {"pd_xor", "vec4 pd_xor(vec4 a, vec4 b) { return a * (1.0 - b.a) + b * (1.0 - a.a); }\n"},
  };
  return lib;
}

// The order in which helpers must appear (a helper before those that call it).
const std::vector<std::string>& helper_order() {
  static const std::vector<std::string> order = {
      "lf_xform",     "lf_translate", "lf_scale", "lf_rotate",    "lf_plane_points", "lf_twist",
      "lf_blend_mix", "lf_to_light",  "pd_over",  "pd_dest_over", "pd_in",           "pd_dest_in",
      "pd_out",       "pd_dest_out",  "pd_atop",  "pd_dest_atop", "pd_xor"};
  return order;
}

// A ray operation on the way to a leaf, as GLSL expressions.
struct ChainOp {
  enum class Kind { Affine, Twist, Blend, Glsl, Lut, ToLight };
  Kind kind = Kind::Affine;
  std::string light, receiver;      // ToLight: the light, and the receiver's placement (mat4)
  std::string m;                    // Affine: the mat4 applied to the ray
  std::string axis, origin, rate;   // Twist
  std::shared_ptr<ChainOp> f1, f2;  // Blend
  std::string w1, w2;
  std::string glsl;                 // Glsl: the mangled function name; Lut: lf_lut<k>
  const Node* transform = nullptr;  // Affine: the IR of the transform, and whether inverted
  bool inverted = false;
  bool lens_dependent = false;  // the op changes with the lens sample
};

class Generator {
 public:
  Generator(const Scene& scene, const std::vector<LightFieldBinding>& lfs,
            const std::vector<int>& shapes, const std::vector<TableBinding>& tables)
      : scene_(scene), lfs_(lfs), shapes_(shapes), tables_(tables) {}

  GeneratedProgram run(const Node& root) {
    if (root.op == Op::Sum) out_.root_sum = &root;
    main_ << "void main() {\n";
    main_ << "  vec2 ndc = gl_FragCoord.xy / u_size * 2.0 - 1.0;\n";
    std::string c = image(root, 1);
    main_ << "  frag = " << c << ";\n}\n";

    std::ostringstream s;
    s << "#version 450 core\n";
    s << "// Generated by lfedit from " << scene_.file.filename().string() << ".\n";
    s << glsl::kGlslPrelude;
    s << "out vec4 frag;\n";
    s << "uniform vec2 u_size;  // output size in pixels\n";
    for (size_t i = 0; i < params_.size(); ++i)
      if (params_[i])
        s << "uniform float u_param" << i << ";  // " << scene_.params[i].name << "\n";
    for (size_t k = 0; k < out_.sums.size(); ++k) {
      s << "layout(std430, binding = " << k << ") readonly buffer Lens" << k << " { vec4 lens" << k
        << "[]; };  // xyz: point, w: weight\n";
      s << "uniform int u_lens" << k << "_begin;\nuniform int u_lens" << k << "_end;\n";
    }
    if (!out_.fast_leaves.empty())
      s << "struct Taps { ivec4 slot; vec4 w; };  // unused: weight 0; slot.x -2: eye off the UV "
           "plane\n";
    for (size_t f = 0; f < out_.fast_leaves.size(); ++f)
      s << "layout(std430, binding = " << out_.fast_leaves[f].binding << ") readonly buffer Fast"
        << f << " { Taps fast" << f << "[]; };\n";
    for (size_t i = 0; i < lfs_.size(); ++i)
      if (sampled_.count(int(i)))
        s << "layout(binding = " << lfs_[i].unit << ") uniform sampler2DArray u_lf" << i << ";\n";
    for (int k : luts_used_)
      s << "layout(binding = " << tables_[size_t(k)].unit << ") uniform sampler2DArray u_lut" << k
        << ";\n";
    for (const auto& name : helper_order())
      if (helpers_.count(name)) s << helper_library().at(name);
    for (int k : luts_used_) s << lut_function(k);
    for (int i : sampled_) s << sampler_function(i);
    for (int i : fast_sampled_) s << st_sampler_function(i, false);
    for (int i : fast_one_sampled_) s << st_sampler_function(i, true);
    for (int g : glsl_used_) {
      s << glsl::user_function_source(scene_.glsl[size_t(g)]);
      s << "#line " << (count_lines(s.str()) + 2) << " " << glsl::kGeneratedSource << "\n";
    }
    s << main_.str();
    out_.source = s.str();
    out_.glsl_used.assign(glsl_used_.begin(), glsl_used_.end());
    return std::move(out_);
  }

 private:
  static int count_lines(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
  }

  std::string temp(const char* prefix) { return prefix + std::to_string(counter_++); }
  void line(int depth, const std::string& text) {
    main_ << std::string(size_t(2 * depth), ' ') << text << "\n";
  }
  [[noreturn]] void fail(const SourceLoc& loc, const std::string& message) {
    throw Error(scene_.diagnostic(loc, message));
  }

  // --- numbers, vectors, transforms: pure expressions ---
  std::string num(const Node& n) {
    switch (n.op) {
      case Op::Constant:
        return n.type == ir::Type::Vec3 ? vec3_literal(n.vec) : glsl_float(n.number);
      case Op::Param:
        if (params_.size() < scene_.params.size()) params_.resize(scene_.params.size(), false);
        params_[size_t(n.param_index())] = true;
        return "u_param" + std::to_string(n.param_index());
      case Op::LensVar:
        return "lv" + std::to_string(n.lens_depth());
      case Op::Neg:
        return "(-" + num(n.operand()) + ")";
      case Op::Add:
        return "(" + num(n.lhs()) + " + " + num(n.rhs()) + ")";
      case Op::Sub:
        return "(" + num(n.lhs()) + " - " + num(n.rhs()) + ")";
      case Op::Mul:
        return "(" + num(n.lhs()) + " * " + num(n.rhs()) + ")";
      case Op::Div:
        return "(" + num(n.lhs()) + " / " + num(n.rhs()) + ")";
      case Op::MakeVec3:
        return "vec3(" + num(n.x()) + ", " + num(n.y()) + ", " + num(n.z()) + ")";
      default:
        internal_error(__FILE__, __LINE__, std::string("not a number: ") + ir::op_name(n.op));
    }
  }

  std::string transform(const Node& n) {
    switch (n.op) {
      case Op::Translate:
        helpers_.insert("lf_translate");
        return "lf_translate(" + num(n.offset()) + ")";
      case Op::Rotate:
        helpers_.insert("lf_rotate");
        return "lf_rotate(" + num(n.axis()) + ", " + num(n.degrees()) + ")";
      case Op::Scale:
        helpers_.insert("lf_scale");
        return "lf_scale(" + num(n.factor()) + ")";
      case Op::Compose:
        return "(" + transform(n.outer()) + " * " + transform(n.inner()) + ")";
      default:
        internal_error(__FILE__, __LINE__, std::string("not a transform: ") + ir::op_name(n.op));
    }
  }

  ChainOp warp_op(const Node& f) {
    ChainOp op;
    switch (f.op) {
      case Op::WarpTransform:
        op.kind = ChainOp::Kind::Affine;
        op.m = transform(f.transform());
        op.transform = &f.transform();
        break;
      case Op::WarpTwist:
        op.kind = ChainOp::Kind::Twist;
        op.axis = num(f.axis());
        op.origin = num(f.origin());
        op.rate = "radians(" + num(f.degrees_per_metre()) + ")";
        helpers_.insert("lf_twist");
        helpers_.insert("lf_plane_points");
        break;
      case Op::WarpBlend:
        op.kind = ChainOp::Kind::Blend;
        op.f1 = std::make_shared<ChainOp>(warp_op(f.f1()));
        op.f2 = std::make_shared<ChainOp>(warp_op(f.f2()));
        op.w1 = num(f.w1());
        op.w2 = num(f.w2());
        helpers_.insert("lf_blend_mix");
        helpers_.insert("lf_plane_points");
        break;
      case Op::WarpLut: {
        op.kind = ChainOp::Kind::Lut;
        int k = -1;
        for (size_t i = 0; i < tables_.size(); ++i)
          if (tables_[i].path == f.lut_path()) k = int(i);
        LF_CHECK(k >= 0 && tables_[size_t(k)].table, "lut() without its table binding");
        luts_used_.insert(k);
        op.glsl = "lf_lut" + std::to_string(k);
        break;
      }
      case Op::WarpToLight: {
        op.kind = ChainOp::Kind::ToLight;
        op.light = num(f.light());
        // The receiver's placement: each At, outermost first, applied after those inside it.
        const Node* n = &f.receiver();
        std::string m = "mat4(1.0)";
        while (n->op == Op::At) {
          m = m + " * " + transform(n->transform());
          n = &n->field();
        }
        const int i = n->lightfield_index();
        LF_CHECK(i >= 0 && i < int(lfs_.size()) && lfs_[size_t(i)].info,
                 "to_light() receiver without its manifest");
        const Rect& st = lfs_[size_t(i)].info->st;
        op.receiver = m + ", " + vec3_literal(st.origin) + ", " + vec3_literal(st.right) + ", " +
                      vec3_literal(st.up);
        helpers_.insert("lf_to_light");
        break;
      }
      case Op::WarpGlsl:
        op.kind = ChainOp::Kind::Glsl;
        op.glsl = glsl::mangled_name(scene_.glsl[size_t(f.glsl_index())]);
        glsl_used_.insert(f.glsl_index());
        break;
      default:
        if (const char* refusal = ir::op_facts(f).gpu_refusal) fail(f.loc, refusal);
        internal_error(__FILE__, __LINE__, std::string("not a warp: ") + ir::op_name(f.op));
    }
    op.lens_dependent = detail::depends_on_lens(f);
    out_.operators.insert(ir::operator_name(f));
    return op;
  }

  // --- images: statements into main, returning the vec4 variable ---
  std::string image(const Node& n, int depth) {
    switch (n.op) {
      case Op::ClearField:
        return "vec4(0.0)";
      case Op::Project: {
        out_.operators.insert(ir::operator_name(n));
        std::string eye = temp("e"), ray = temp("r");
        const Node& screen = n.screen();
        eye_node_ = &n.eye();
        line(depth, "vec3 " + eye + " = " + num(n.eye()) + ";");
        line(depth, "Ray " + ray + " = Ray(" + eye + ", " + num(screen.center()) + " + ndc.x * " +
                        num(screen.right()) + " + ndc.y * " + num(screen.up()) + " - " + eye +
                        ");");
        // The field with its warps pushed to the leaves (the pass the CPU's compile_field uses).
        lowered_.push_back(ir::push_warps_to_leaves(n.field_ptr()));
        std::string result = field(*lowered_.back(), ray, depth);
        eye_node_ = nullptr;
        return result;
      }
      case Op::Sum: {
        out_.operators.insert(ir::operator_name(n));
        if (detail::depends_on_lens(n.lens()))
          fail(n.lens().loc,
               "the GPU backend needs lenses that do not depend on an enclosing sum's variable");
        int k = int(out_.sums.size());
        out_.sums.push_back(&n);
        std::string acc = temp("acc"), s = temp("s");
        line(depth, "vec4 " + acc + " = vec4(0.0);");
        line(depth, "for (int " + s + " = u_lens" + std::to_string(k) + "_begin; " + s +
                        " < u_lens" + std::to_string(k) + "_end; ++" + s + ") {");
        line(depth + 1, "vec3 lv" + std::to_string(n.depth()) + " = lens" + std::to_string(k) +
                            "[" + s + "].xyz;");
        sums_open_.push_back({k, n.depth(), s});
        std::string body = image(n.body(), depth + 1);
        sums_open_.pop_back();
        line(depth + 1, acc + " += lens" + std::to_string(k) + "[" + s + "].w * " + body + ";");
        line(depth, "}");
        return acc;
      }
      case Op::PorterDuffOp:
      case Op::Multiply:
      case Op::Apply:
      case Op::Composite: {
        std::string a = image(n.a(), depth), b = image(n.b(), depth);
        return combine(n, a, b, depth);
      }
      default:
        internal_error(__FILE__, __LINE__, std::string("not an image: ") + ir::op_name(n.op));
    }
  }

  std::string factor(const Node& f, const std::string& other) {
    switch (f.op) {
      case Op::BlendZero:
        return "0.0";
      case Op::BlendOne:
        return "1.0";
      case Op::BlendAlpha:
        return other + ".a";
      case Op::BlendOneMinusAlpha:
        return "(1.0 - " + other + ".a)";
      case Op::BlendGlsl: {
        glsl_used_.insert(f.glsl_index());
        return glsl::mangled_name(scene_.glsl[size_t(f.glsl_index())]) + "(" + other + ")";
      }
      default:
        internal_error(__FILE__, __LINE__, "composite factor");
    }
  }

  std::string combine(const Node& n, const std::string& a, const std::string& b, int depth) {
    std::string expr;
    switch (n.op) {
      case Op::PorterDuffOp: {
        out_.operators.insert(ir::operator_name(n));
        switch (n.pd) {
          case ir::PorterDuff::Clear:
            expr = "vec4(0.0)";
            break;
          case ir::PorterDuff::Copy:
            expr = a;
            break;
          case ir::PorterDuff::Dest:
            expr = b;
            break;
          case ir::PorterDuff::Plus:
            expr = a + " + " + b;
            break;
          default: {
            std::string fn = std::string("pd_") + ir::porter_duff_name(n.pd);
            helpers_.insert(fn);
            expr = fn + "(" + a + ", " + b + ")";
          }
        }
        break;
      }
      case Op::Composite:
        out_.operators.insert(ir::operator_name(n));
        expr = a + " * " + factor(n.factor_a(), b) + " + " + b + " * " + factor(n.factor_b(), a);
        break;
      case Op::Multiply:
        out_.operators.insert(ir::operator_name(n));
        expr = a + " * " + b;
        break;
      case Op::Apply:
        out_.operators.insert(ir::operator_name(n));
        switch (n.apply_fn) {
          case ir::ApplyFn::Multiply:
            expr = a + " * " + b;
            break;
          case ir::ApplyFn::Screen:
            expr = a + " + " + b + " - " + a + " * " + b;
            break;
          case ir::ApplyFn::Add:
            expr = a + " + " + b;
            break;
          case ir::ApplyFn::Min:
            expr = "min(" + a + ", " + b + ")";
            break;
          case ir::ApplyFn::Max:
            expr = "max(" + a + ", " + b + ")";
            break;
          case ir::ApplyFn::Glsl:
            glsl_used_.insert(n.glsl_index());
            expr =
                glsl::mangled_name(scene_.glsl[size_t(n.glsl_index())]) + "(" + a + ", " + b + ")";
            break;
        }
        break;
      default:
        internal_error(__FILE__, __LINE__, "combine");
    }
    std::string t = temp("t");
    line(depth, "vec4 " + t + " = " + expr + ";");
    return t;
  }

  // --- fields, lowered by ir::push_warps_to_leaves: combiners over ray chains ---
  std::string field(const Node& n, const std::string& ray, int depth) {
    if (n.is_combiner()) {
      std::string a = field(n.a(), ray, depth), b = field(n.b(), ray, depth);
      return combine(n, a, b, depth);
    }
    const ir::RayChain c = ir::ray_chain(n);
    std::vector<ChainOp> chain;
    for (const Node* step : c.steps) {
      out_.operators.insert(ir::operator_name(*step));
      if (step->op == Op::At) {
        ChainOp op;
        op.m = "inverse(" + transform(step->transform()) + ")";
        op.transform = &step->transform();
        op.inverted = true;
        op.lens_dependent = detail::depends_on_lens(step->transform());
        chain.push_back(op);
      } else {
        chain.push_back(warp_op(step->warp()));
      }
    }
    if (c.leaf->op == Op::ClearField) return "vec4(0.0)";
    return leaf(*c.leaf, ray, chain, c.rigid(), depth);
  }

  // Applies one chain op to ray variable r (validity ok). `to_frame` maps the leaf's frame into
  // the frame where the op applies (the inverse of the affine ops between it and the leaf).
  void apply_op(const ChainOp& op, const std::string& r, const std::string& ok,
                const std::string& to_frame, const std::string& planes, int depth) {
    switch (op.kind) {
      case ChainOp::Kind::Affine:
        helpers_.insert("lf_xform");
        line(depth, r + " = lf_xform(" + op.m + ", " + r + ");");
        break;
      case ChainOp::Kind::Twist:
        line(depth, r + " = lf_twist(" + r + ", " + ok + ", " + op.axis + ", " + op.origin + ", " +
                        op.rate + ", " + to_frame + ", " + planes + ");");
        break;
      case ChainOp::Kind::Glsl:
        line(depth, r + " = " + op.glsl + "(" + r + ");");
        break;
      case ChainOp::Kind::Lut:
        line(depth, r + " = " + op.glsl + "(" + r + ", " + ok + ");");
        break;
      case ChainOp::Kind::ToLight:
        line(depth,
             r + " = lf_to_light(" + r + ", " + ok + ", " + op.light + ", " + op.receiver + ");");
        break;
      case ChainOp::Kind::Blend: {
        std::string r1 = temp("r"), r2 = temp("r"), ok1 = temp("ok"), ok2 = temp("ok");
        line(depth, "Ray " + r1 + " = " + r + ", " + r2 + " = " + r + ";");
        line(depth, "bool " + ok1 + " = true, " + ok2 + " = true;");
        apply_op(*op.f1, r1, ok1, to_frame, planes, depth);
        apply_op(*op.f2, r2, ok2, to_frame, planes, depth);
        line(depth, r + " = lf_blend_mix(" + r + ", " + r1 + ", " + ok1 + ", " + r2 + ", " + ok2 +
                        ", " + op.w1 + ", " + op.w2 + ", " + ok + ", " + to_frame + ", " + planes +
                        ");");
        break;
      }
    }
  }

  std::string leaf(const Node& n, const std::string& ray, const std::vector<ChainOp>& chain,
                   bool rigid, int depth) {
    const int i = n.lightfield_index();
    LF_CHECK(i >= 0 && i < int(lfs_.size()), "leaf without a light field");
    // A light field no ray of the frame can meet (pruning found no view of it to read, such as
    // one behind a camera that looks away) has no texture: it reads clear.
    if (!lfs_[size_t(i)].lf) return "vec4(0.0)";
    sampled_.insert(i);
    const LightFieldInfo& info = lfs_[size_t(i)].lf->info();
    std::string result = temp("t");
    if (chain.empty()) {
      if (!fast_leaf(n, ray, chain, depth, result))
        line(depth, "vec4 " + result + " = lf_sample" + std::to_string(i) + "(" + ray + ");");
      return result;
    }
    std::string r = temp("r"), ok = temp("ok");
    line(depth, "Ray " + r + " = " + ray + ";");
    line(depth, "bool " + ok + " = true;");
    helpers_.insert("lf_xform");
    if (rigid) {
      std::string m = chain[0].m;
      for (size_t k = 1; k < chain.size(); ++k) m = chain[k].m + " * " + m;
      line(depth, r + " = lf_xform(" + m + ", " + r + ");");
      if (fast_leaf(n, r, chain, depth, result)) return result;
    } else {
      const std::string planes = vec3_literal(info.uv.origin) + ", " + vec3_literal(info.uv.right) +
                                 ", " + vec3_literal(info.uv.up) + ", " +
                                 vec3_literal(info.st.origin) + ", " + vec3_literal(info.st.right) +
                                 ", " + vec3_literal(info.st.up);
      for (size_t k = 0; k < chain.size(); ++k) {
        // The affine ops after k map frame k to the leaf; their inverse brings the leaf's planes
        // into frame k.
        std::string after = "mat4(1.0)";
        for (size_t j = k + 1; j < chain.size(); ++j)
          if (chain[j].kind == ChainOp::Kind::Affine) after = chain[j].m + " * " + after;
        apply_op(chain[k], r, ok, "inverse(" + after + ")", planes, depth);
      }
    }
    line(depth, "vec4 " + result + " = " + ok + " ? lf_sample" + std::to_string(i) + "(" + r +
                    ") : vec4(0.0);");
    return result;
  }

  // Reads leaf n through the fast path (see FastLeaf) into a new variable t, or returns false
  // when it does not apply: the leaf must sit in a sum, behind affine ops that do not change with
  // the sample, and the eye may depend on the innermost sum's variable only. `ray` is already in
  // the leaf's frame.
  bool fast_leaf(const Node& n, const std::string& ray, const std::vector<ChainOp>& chain,
                 int depth, const std::string& t) {
    if (sums_open_.empty() || !eye_node_) return false;
    for (const auto& op : chain)
      if (op.kind != ChainOp::Kind::Affine || op.lens_dependent || !op.transform) return false;
    const OpenSum& sum = sums_open_.back();
    struct Vars : ir::Visitor {
      std::set<int> depths;
      void visit(const Node& k) override {
        if (k.op == Op::LensVar) depths.insert(k.lens_depth());
        ir::Visitor::visit(k);
      }
    } vars;
    vars.visit(*eye_node_);
    for (int d : vars.depths)
      if (d != sum.depth) return false;
    FastLeaf f;
    f.sum = sum.k;
    f.depth = sum.depth;
    f.eye = eye_node_;
    for (const auto& op : chain) f.chain.push_back({op.transform, op.inverted});
    f.lightfield = n.lightfield_index();
    const int id = int(out_.fast_leaves.size());
    f.binding = fast_leaf_binding(id);
    out_.fast_leaves.push_back(f);
    std::string q = temp("q");
    const std::string i = std::to_string(n.lightfield_index());
    line(depth, "Taps " + q + " = fast" + std::to_string(id) + "[" + sum.loop + "];");
    const int shape = size_t(id) < shapes_.size() ? shapes_[size_t(id)] : kFastAny;
    if (shape == kFastOneTap) {
      fast_one_sampled_.insert(n.lightfield_index());
      line(depth, "vec4 " + t + " = lf_sample_st1_" + i + "(" + ray + ", " + q + ");");
    } else if (shape == kFastFourTaps) {
      fast_sampled_.insert(n.lightfield_index());
      line(depth, "vec4 " + t + " = lf_sample_st" + i + "(" + ray + ", " + q + ");");
    } else {
      fast_sampled_.insert(n.lightfield_index());
      line(depth, "vec4 " + t + ";");
      line(depth, "if (" + q + ".slot.x == -2) " + t + " = lf_sample" + i + "(" + ray + ");");
      line(depth, "else " + t + " = lf_sample_st" + i + "(" + ray + ", " + q + ");");
    }
    return true;
  }

  // --- the per-light-field sampling function ---
  static bool regular(const std::vector<double>& p, double* step) {
    if (p.size() < 2) {
      *step = 1.0;
      return true;
    }
    *step = p[1] - p[0];
    for (size_t i = 1; i < p.size(); ++i)
      if (std::abs((p[i] - p[i - 1]) - *step) > 1e-9) return false;
    return true;
  }

  // GLSL that sets i0, i1, f for the camera axis positions `p` (increasing along `x`).
  static std::string axis_code(const std::string& x, const std::vector<double>& p,
                               const std::string& i0, const std::string& i1, const std::string& f) {
    std::ostringstream s;
    const int n = int(p.size());
    s << "  int " << i0 << " = 0, " << i1 << " = 0;\n  float " << f << " = 0.0;\n";
    if (n == 1) return s.str();
    double step;
    if (regular(p, &step)) {
      s << "  {\n    float g = (" << x << " - " << glsl_float(p[0]) << ") * "
        << glsl_float(1.0 / step) << ";\n";
      s << "    if (g >= " << (n - 1) << ".0) { " << i0 << " = " << i1 << " = " << (n - 1)
        << "; }\n";
      s << "    else if (g > 0.0) { " << i0 << " = int(floor(g)); " << i1 << " = " << i0 << " + 1; "
        << f << " = g - float(" << i0 << "); }\n  }\n";
    } else {
      s << "  {\n    const float p[" << n << "] = float[" << n << "](";
      for (int k = 0; k < n; ++k) s << (k ? ", " : "") << glsl_float(p[size_t(k)]);
      s << ");\n";
      s << "    if (" << x << " >= p[" << (n - 1) << "]) { " << i0 << " = " << i1 << " = "
        << (n - 1) << "; }\n";
      s << "    else if (" << x << " > p[0]) {\n      int k = 1;\n      while (k < " << (n - 1)
        << " && " << x << " >= p[k]) ++k;\n";
      s << "      " << i0 << " = k - 1; " << i1 << " = k; " << f << " = (" << x
        << " - p[k - 1]) / (p[k] - p[k - 1]);\n    }\n  }\n";
    }
    // Snap as the CPU does (weights within float precision of 0 or 1), so a ray through a camera
    // reads that camera alone.
    s << "  if (" << f << " < 1e-4) { " << i1 << " = " << i0 << "; " << f << " = 0.0; }\n";
    s << "  else if (" << f << " > 1.0 - 1e-4) { " << i0 << " = " << i1 << "; " << f
      << " = 0.0; }\n";
    return s.str();
  }

  // GLSL that intersects ray r with a rectangle, setting (a, b), or returning clear.
  static std::string plane_code(const Rect& rect, const std::string& a, const std::string& b) {
    const Vec3 n = rect.normal();
    // a = dot(p - origin, ga), b = dot(p - origin, gb) for p on the plane.
    const DualBasis dual = dual_basis(rect);
    const Vec3 ga = dual.right, gb = dual.up;
    // Straight-line code: a miss clears `inside` instead of returning, because a SIMD rasterizer
    // runs every lane through both sides of a branch that its lanes disagree on anyway.
    std::ostringstream s;
    s << "  {\n    const vec3 n = " << vec3_literal(n) << ";\n";
    s << "    float d = dot(n, r.dir);\n";
    s << "    bool hit = abs(d) > " << glsl_float(1e-7 * glm::length(n)) << " * length(r.dir);\n";
    s << "    vec3 p = r.origin + dot(n, " << vec3_literal(rect.origin)
      << " - r.origin) / (hit ? d : 1.0) * r.dir - " << vec3_literal(rect.origin) << ";\n";
    s << "    " << a << " = dot(p, " << vec3_literal(ga) << ");\n";
    s << "    " << b << " = dot(p, " << vec3_literal(gb) << ");\n";
    s << "    inside = inside && hit && " << a << " >= -1e-6 && " << a << " <= 1.000001 && " << b
      << " >= -1e-6 && " << b << " <= 1.000001;\n  }\n";
    return s.str();
  }

  // One bilinear texture tap at texel coordinates xy (top row first) of the view in `slot`
  // (lf_slot_tap), or of view `view` (lf_tap). textureLod: there are no mipmaps, and taps in
  // loops and branches need no derivatives (which cost a software rasterizer dearly). Where each
  // slot's view lies is lf::address_of_slot's answer: where that answer is "layer = slot, the
  // same corner in every layer" (one view per layer) the tap says so, with no table to read
  // (per-lane table reads cost llvmpipe some 10% of a refocus); otherwise it reads the answers
  // from a table of each slot's view corner in texels and layer.
  static std::string tap_functions(int i, const TextureLayout& L) {
    std::ostringstream s;
    int slots = 0;  // the uploaded views
    for (int slot : L.slot_of_view) slots += slot >= 0;
    std::vector<TextureAddress> address;
    for (int slot = 0; slot < slots; ++slot) address.push_back(address_of_slot(L, slot));
    bool layer_per_slot = true;
    for (const TextureAddress& a : address) {
      layer_per_slot &=
          a.layer == a.slot && a.view.x == address[0].view.x && a.view.y == address[0].view.y;
    }
    const std::string size =
        "vec2(" + glsl_float(L.layer_width) + ", " + glsl_float(L.layer_height) + ")";
    if (layer_per_slot) {
      const bool at_origin = address.empty() || (address[0].view.x == 0 && address[0].view.y == 0);
      const std::string corner = at_origin ? std::string()
                                           : "vec2(" + glsl_float(address[0].view.x) + ", " +
                                                 glsl_float(address[0].view.y) + ") + ";
      s << "vec4 lf_slot_tap" << i << "(int slot, vec2 xy) {\n";
      s << "  return textureLod(u_lf" << i << ", vec3((" << corner << "xy + 0.5) / " << size
        << ", float(slot)), 0.0);\n";
      s << "}\n";
    } else {
      s << "const vec3 lf_slot_origin" << i << "[" << slots << "] = vec3[" << slots << "](";
      for (const TextureAddress& a : address) {
        s << (a.slot ? ", " : "") << "vec3(" << glsl_float(a.view.x) << ", " << glsl_float(a.view.y)
          << ", " << glsl_float(a.layer) << ")";
      }
      s << ");\n";
      s << "vec4 lf_slot_tap" << i << "(int slot, vec2 xy) {\n";
      s << "  vec3 origin = lf_slot_origin" << i << "[slot];\n";
      s << "  return textureLod(u_lf" << i << ", vec3((origin.xy + xy + 0.5) / " << size
        << ", origin.z), 0.0);\n";
      s << "}\n";
    }
    s << "vec4 lf_tap" << i << "(int view, vec2 xy) {\n";
    bool identity = true;
    for (size_t k = 0; k < L.slot_of_view.size(); ++k) identity &= L.slot_of_view[k] == int(k);
    if (identity) {
      s << "  return lf_slot_tap" << i << "(view, xy);  // every view uploaded, in order\n";
    } else {
      // Slot of each view (-1: not uploaded, never reached when pruning is right).
      s << "  const int slots[" << L.slot_of_view.size() << "] = int[" << L.slot_of_view.size()
        << "](";
      for (size_t k = 0; k < L.slot_of_view.size(); ++k) s << (k ? ", " : "") << L.slot_of_view[k];
      s << ");\n  int slot = slots[view];\n  return slot < 0 ? vec4(0.0) : lf_slot_tap" << i
        << "(slot, xy);\n";
    }
    s << "}\n";
    return s.str();
  }

  // Texel coordinates inside a view from ST coordinates (sa, sb), top row first, clamped to the
  // edge texel centres, snapped to a texel centre within float precision.
  static std::string xy_code(const LightFieldInfo& info) {
    std::ostringstream s;
    s << "  vec2 xy = clamp(vec2(sa * " << glsl_float(info.width) << ", (1.0 - sb) * "
      << glsl_float(info.height) << ") - 0.5, vec2(0.0), vec2(" << glsl_float(info.width - 1)
      << ", " << glsl_float(info.height - 1) << "));\n";
    s << "  vec2 rnd = round(xy);\n  xy = mix(xy, rnd, lessThan(abs(xy - rnd), vec2(1e-3)));\n";
    return s.str();
  }

  // The fast path's sampler: the cameras and weights come from the table (q), so only the ST
  // plane is intersected. A ray parallel to the UV plane still reads clear.
  std::string st_sampler_function(int i, bool one_tap) {
    const LightFieldInfo& info = lfs_[size_t(i)].lf->info();
    const Vec3 n = info.uv.normal();
    std::ostringstream s;
    s << "vec4 lf_sample_st" << (one_tap ? "1_" : "") << i << "(Ray r, Taps q) {\n";
    s << "  bool inside = abs(dot(" << vec3_literal(n) << ", r.dir)) > "
      << glsl_float(1e-7 * glm::length(n)) << " * length(r.dir);\n";
    s << "  float sa, sb;\n";
    s << plane_code(info.st, "sa", "sb");
    s << xy_code(info);
    // The table repeats the first camera with weight 0 in unused entries: one tap at a camera
    // (the branch is the same for every pixel of a sample), four between cameras.
    s << "  vec4 acc = q.w.x * lf_slot_tap" << i << "(q.slot.x, xy);\n";
    if (!one_tap) s << "  if (q.w.y + q.w.z + q.w.w > 0.0)\n";
    if (!one_tap)
      s << "    acc += q.w.y * lf_slot_tap" << i << "(q.slot.y, xy) + q.w.z * lf_slot_tap" << i
        << "(q.slot.z, xy) + q.w.w * lf_slot_tap" << i << "(q.slot.w, xy);\n";
    s << "  return inside ? acc : vec4(0.0);\n}\n";
    return s.str();
  }

  std::string sampler_function(int i) {
    const LightFieldBinding& bind = lfs_[size_t(i)];
    const LightFieldInfo& info = bind.lf->info();
    const TextureLayout& L = bind.layout;
    std::vector<double> col_a, row_neg_b;
    for (int c = 0; c < info.cols; ++c) col_a.push_back(info.views[size_t(c)].a);
    for (int r = 0; r < info.rows; ++r) row_neg_b.push_back(-info.views[size_t(r) * info.cols].b);
    std::ostringstream s;
    s << "// "
      << (scene_.lightfields[size_t(i)].name.empty() ? "light field"
                                                     : scene_.lightfields[size_t(i)].name)
      << ": " << info.rows << "x" << info.cols << " views of " << info.width << "x" << info.height
      << ", " << L.layers << " layers of " << L.tiles_x << "x" << L.tiles_y << " tiles\n";
    s << tap_functions(i, L);
    s << "vec4 lf_sample" << i << "(Ray r) {\n";
    s << "  float ua, ub, sa, sb;\n  bool inside = true;\n";
    s << plane_code(info.uv, "ua", "ub");
    s << plane_code(info.st, "sa", "sb");
    s << axis_code("ua", col_a, "c0", "c1", "fc");
    s << axis_code("(-ub)", row_neg_b, "r0", "r1", "fr");
    s << xy_code(info);
    // The four bilinear taps over the cameras; a snapped weight of 0 skips its tap, so a ray
    // through a camera reads one texture tap, between cameras four.
    const std::string tap = "lf_tap" + std::to_string(i);
    s << "  vec4 acc = " << tap << "(r0 * " << info.cols
      << " + c0, xy) * ((1.0 - fr) * (1.0 - fc));\n";
    s << "  if (fc > 0.0) acc += " << tap << "(r0 * " << info.cols
      << " + c1, xy) * ((1.0 - fr) * fc);\n";
    s << "  if (fr > 0.0) {\n";
    s << "    acc += " << tap << "(r1 * " << info.cols << " + c0, xy) * (fr * (1.0 - fc));\n";
    s << "    if (fc > 0.0) acc += " << tap << "(r1 * " << info.cols << " + c1, xy) * (fr * fc);\n";
    s << "  }\n";
    s << "  return inside ? acc : vec4(0.0);\n}\n";
    return s.str();
  }

  // lut(): table k's lookup (lf::sample_ray_table in GLSL): the ray in the table's frame, its
  // cell (version 2: from its slopes and warped impact point in its own frame), the 16 nodes
  // around it read with texelFetch, blended and cut at the silhouette by the signed distance
  // (version 1: only those that hit blended).
  std::string lut_function(int k) {
    const TableBinding& b = tables_[size_t(k)];
    const RayTable& t = *b.table;
    auto ivec4_of = [](int a, int b2, int c, int d) {
      return "ivec4(" + std::to_string(a) + ", " + std::to_string(b2) + ", " + std::to_string(c) +
             ", " + std::to_string(d) + ")";
    };
    std::ostringstream s;
    s << "// lut(\"" << b.path << "\"): " << t.nx << "x" << t.ny << " positions, " << t.nsx << "x"
      << t.nsy << " slopes.\n";
    s << "Ray lf_lut" << k << "(Ray r, inout bool ok) {\n";
    s << "  const vec3 C = " << vec3_literal(t.center) << ";\n";
    s << "  const mat3 F = mat3(" << vec3_literal(t.axis_x) << ", " << vec3_literal(t.axis_y)
      << ", " << vec3_literal(t.axis_z) << ");\n";
    s << "  const ivec4 N = " << ivec4_of(t.nx, t.ny, t.nsx, t.nsy) << ";\n";
    s << "  vec3 o = (r.origin - C) * F, d = r.dir * F;  // in the table frame\n";
    s << "  if (!(d.z < 0.0)) { ok = false; return r; }\n";
    const bool v1 = t.version < 2;
    if (v1) {
      s << "  vec2 sl = d.xy / -d.z, p = o.xy + sl * o.z;  // plane A's crossing (version 1)\n";
    } else {
      // Version 2: the line's own frame and its warped impact point.
      s << "  vec3 u = normalize(d);\n";
      s << "  vec2 sl = u.xy / -u.z;\n";
      s << "  vec3 e1 = normalize(vec3(1.0, 0.0, 0.0) - u.x * u), e2 = cross(u, e1);\n";
      s << "  vec3 h = o - dot(o, u) * u;\n";
      s << "  float b = length(h);\n";
      s << "  const float R = " << glsl_float(t.sphere.radius) << ";\n";
      s << "  float q = b < R ? R * 0.63661977 * asin(b / R) : b;\n";
      s << "  vec2 p = b > 0.0 ? vec2(dot(h, e1), dot(h, e2)) * (q / b) : vec2(0.0);\n";
    }
    s << "  vec4 g = (vec4(p / " << glsl_float(t.half_width) << ", sl / " << glsl_float(t.max_slope)
      << ") + 1.0) * 0.5 * vec4(N - 1);\n";
    s << "  if (!(all(greaterThanEqual(g, vec4(-1e-6) * vec4(N - 1))) &&\n"
      << "        all(lessThanEqual(g, vec4(1.0 + 1e-6) * vec4(N - 1))))) {\n";
    s << "    ok = false;\n    return r;\n  }\n";
    s << "  g = clamp(g, vec4(0.0), vec4(N - 1));\n";
    s << "  ivec4 lo = min(ivec4(g), N - 2);\n";
    s << "  vec4 f = g - vec4(lo);\n";
    s << "  float hit = 0.0, inside = 0.0;\n  vec3 point = vec3(0.0), dir = vec3(0.0);\n";
    s << "  for (int c = 0; c < 16; ++c) {\n";
    s << "    ivec4 b = ivec4(c & 1, (c >> 1) & 1, (c >> 2) & 1, (c >> 3) & 1);\n";
    s << "    vec4 wv = mix(1.0 - f, f, vec4(b));\n";
    s << "    float w = wv.x * wv.y * wv.z * wv.w;\n";
    s << "    ivec4 n = lo + b;\n";
    s << "    ivec3 at = ivec3(2 * n.z, n.y * N.w + n.w, n.x);\n";
    s << "    vec4 a = texelFetch(u_lut" << k << ", at, 0);\n";
    s << "    if (" << (v1 ? "a.w == 0.0 || " : "") << "w == 0.0) continue;\n";
    s << "    vec4 e = texelFetch(u_lut" << k << ", at + ivec3(1, 0, 0), 0);\n";
    s << "    hit += w;\n";
    s << "    inside += w * e.w;\n";
    s << "    point += w * a.xyz;\n";
    s << "    dir += w * e.xyz;\n";
    s << "  }\n";
    s << "  float len = length(dir);\n";
    s << "  if (!(" << (v1 ? "hit >= 0.5" : "inside > 0.0 && hit > 0.0")
      << ") || !(len > 1e-6 * hit)) { ok = false; return r; }\n";
    if (v1) {
      s << "  return Ray(C + F * (point / hit), F * (dir / len));\n";
    } else {
      s << "  point /= hit;\n  dir /= len;\n";
      s << "  mat3 L = mat3(e1, e2, u);  // the line's frame to the table's\n";
      s << "  return Ray(C + F * (h + L * point), F * normalize(L * dir));\n";
    }
    s << "}\n";
    return s.str();
  }

  const Scene& scene_;
  const std::vector<LightFieldBinding>& lfs_;
  GeneratedProgram out_;
  std::ostringstream main_;
  std::set<std::string> helpers_;
  std::set<int> sampled_;
  std::set<int> glsl_used_;
  std::vector<bool> params_;
  int counter_ = 0;
  struct OpenSum {
    int k;             // index into out_.sums
    int depth;         // its lens variable's depth
    std::string loop;  // its loop variable
  };
  std::vector<OpenSum> sums_open_;
  const Node* eye_node_ = nullptr;
  std::vector<ir::NodePtr> lowered_;  // the lowered fields, alive while the program is made
  std::set<int> fast_sampled_, fast_one_sampled_;
  const std::vector<int>& shapes_;
  const std::vector<TableBinding>& tables_;
  std::set<int> luts_used_;
};

}  // namespace

GeneratedProgram generate_program(const Scene& scene, const ir::Node& root,
                                  const std::vector<LightFieldBinding>& lightfields,
                                  const std::vector<int>& fast_shapes,
                                  const std::vector<TableBinding>& tables) {
  Generator g(scene, lightfields, fast_shapes, tables);
  return g.run(root);
}

std::string normalize_temporaries(const std::string& source) {
  static const std::regex temp(R"(\b(t|r|e|ok|acc|s|q)([0-9]+)\b)");
  std::map<std::string, std::string> names;
  std::map<std::string, int> counts;
  std::string out;
  auto begin = std::sregex_iterator(source.begin(), source.end(), temp);
  size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out.append(source, last, size_t(m.position()) - last);
    std::string key = m.str();
    auto found = names.find(key);
    if (found == names.end()) {
      std::string prefix = m[1].str();
      found = names.emplace(key, prefix + "_" + std::to_string(counts[prefix]++)).first;
    }
    out += found->second;
    last = size_t(m.position() + m.length());
  }
  out.append(source, last, std::string::npos);
  return out;
}

}  // namespace lf::gpu
