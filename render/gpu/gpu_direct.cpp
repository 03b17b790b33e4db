// The direct path (see gpu_direct.hpp): its plan, its taps and its fragment program.
#include "gpu_direct.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "glsl_gen.hpp"
#include "lf/error.hpp"

namespace lf::gpu {

using ir::Node;
using ir::Op;

namespace {

// The lens variables a projection may use: the root sum's (depth `depth`), or none.
detail::Env env_for(const DirectPlan& plan, const Vec3& point) {
  detail::Env env;
  if (plan.sum) env.lens.assign(size_t(plan.sum->depth()) + 1, point);
  return env;
}

// The field's one leaf with its rigid chain as one matrix, or nothing.
std::optional<detail::FieldNode> rigid_leaf(const detail::EvalContext& cx, const Node& field,
                                            const detail::Env& env) {
  detail::FieldProgram p = detail::compile_field(cx, field, env);
  if (p.nodes.size() != 1) return std::nullopt;
  const detail::FieldNode& n = p.nodes[0];
  if (n.kind != detail::FieldNode::Kind::Leaf || !n.rigid || !n.lf) return std::nullopt;
  return n;
}

}  // namespace

std::optional<DirectPlan> plan_direct(const detail::EvalContext& cx, const Node& root) {
  DirectPlan plan;
  const Node* n = &root;
  if (n->op == Op::Sum) {
    if (detail::depends_on_lens(n->lens())) return std::nullopt;
    plan.sum = n;
    n = &n->body();
  }
  if (n->op != Op::Project) return std::nullopt;
  plan.project = n;
  // The shape of the field does not change with params or lens samples (only its matrices do), so
  // one compilation with any lens point decides.
  const auto leaf = rigid_leaf(cx, n->field(), env_for(plan, Vec3(0.0)));
  if (!leaf) return std::nullopt;
  plan.lightfield = leaf->lightfield_index;
  return plan;
}

std::optional<DirectFrame> direct_taps(const detail::EvalContext& cx, const DirectPlan& plan,
                                       const LightField& lf, const TextureLayout& layout) {
  std::vector<detail::LensSample> samples;
  if (plan.sum)
    samples = detail::eval_lens(cx, plan.sum->lens(), detail::Env{});
  else
    samples.push_back({Vec3(0.0), 1.0});
  const LightFieldInfo& info = lf.info();
  const Rect& uv = info.uv;
  const Rect& st = info.st;
  const Vec3 nu = glm::normalize(uv.normal());
  const Vec3 ns = st.normal();
  // a = ga . (p - origin), b = gb . (p - origin) on the ST plane.
  const DualBasis dual = dual_basis(st);
  const Vec3 ga = dual.right, gb = dual.up;

  DirectFrame frame;
  for (const auto& sample : samples) {
    const detail::Env env = env_for(plan, sample.point);
    const auto leaf = rigid_leaf(cx, plan.project->field(), env);
    if (!leaf || leaf->lightfield_index != plan.lightfield) return std::nullopt;
    const Mat4& m = leaf->to_leaf;
    const Vec3 eye = transform_point(m, detail::eval_vec(cx, plan.project->eye(), env));
    const Rect screen = transform_rect(m, detail::eval_plane(cx, plan.project->screen(), env));
    // On the UV plane, as the general program's fast leaves decide it.
    const double extent =
        std::max({glm::length(uv.right), glm::length(uv.up), glm::length(eye - uv.origin), 1.0});
    if (!(std::abs(glm::dot(eye - uv.origin, nu)) <= 1e-9 * extent)) return std::nullopt;
    const auto hit = intersect_plane(Ray{eye, nu}, uv);
    int views[4];
    float cw[4];
    const int n = hit ? lf.uv_taps(hit->a, hit->b, views, cw) : 0;
    if (n == 0) continue;  // the eye is outside the UV rectangle: the sample reads clear

    // The ray of ndc (x, y) has direction d = d0 + x dr + y du; it meets the ST plane where
    // a = (qa ns + k ga) . d / ns . d, with k = ns . (origin - eye) and qa = ga . (eye - origin);
    // likewise b. The view's t runs down from its top: t = 1 - b.
    const Vec3 hr = 0.5 * screen.right, hu = 0.5 * screen.up;
    const Vec3 d0 = screen.origin + hr + hu - eye;
    const double k = glm::dot(ns, st.origin - eye);
    const Vec3 va = glm::dot(ga, eye - st.origin) * ns + k * ga;
    const Vec3 vb = glm::dot(gb, eye - st.origin) * ns + k * gb;
    DirectTap tap;
    const double w[3] = {glm::dot(ns, hr), glm::dot(ns, hu), glm::dot(ns, d0)};
    const double a[3] = {glm::dot(va, hr), glm::dot(va, hu), glm::dot(va, d0)};
    const double b[3] = {glm::dot(vb, hr), glm::dot(vb, hu), glm::dot(vb, d0)};
    if (!(std::abs(w[2]) > 0.0) || !std::isfinite(w[2])) return std::nullopt;
    const bool affine = std::abs(w[0]) + std::abs(w[1]) <= 1e-9 * std::abs(w[2]);
    // Scaled so that w is (0, 0, 1) when affine; a projective map is the same up to scale.
    const double scale = 1.0 / w[2];
    for (int c = 0; c < 3; ++c) {
      tap.s[c] = a[c] * scale;
      tap.t[c] = (w[c] - b[c]) * scale;
      tap.w[c] = affine ? (c == 2 ? 1.0 : 0.0) : w[c] * scale;
    }
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(tap.s[c]) || !std::isfinite(tap.t[c]) || !std::isfinite(tap.w[c]))
        return std::nullopt;
    frame.affine &= affine;
    for (int c = 0; c < n; ++c) {
      if (!(cw[c] > 0.0f)) continue;
      if (views[c] < 0 || size_t(views[c]) >= layout.slot_of_view.size() ||
          layout.slot_of_view[size_t(views[c])] < 0)
        return std::nullopt;  // pruning keeps these; if not, the general path decides
      tap.view = views[c];
      tap.weight = sample.weight * double(cw[c]);
      frame.taps.push_back(tap);
    }
  }
  return frame;
}

bool one_view_per_layer(const TextureLayout& layout) {
  if (layout.layer_width != layout.view_width || layout.layer_height != layout.view_height)
    return false;
  for (int slot : layout.slot_of_view) {
    if (slot < 0) continue;
    const TextureAddress a = address_of_slot(layout, slot);
    if (a.layer != slot || a.view.x != 0 || a.view.y != 0) return false;
  }
  return true;
}

std::string direct_program_source(const DirectFrame& frame, size_t begin, size_t end,
                                  const TextureLayout& L, int unit) {
  const bool per_layer = one_view_per_layer(L);
  auto dot3 = [](const double* r) {
    return "dot(vec3(" + glsl_float(r[0]) + ", " + glsl_float(r[1]) + ", " + glsl_float(r[2]) +
           "), p)";
  };
  std::ostringstream s;
  s << "#version 450 core\n";
  s << "// lfedit's direct path: taps " << begin << " to " << end << " of " << frame.taps.size()
    << ", one bilinear tap per camera per lens sample.\n";
  s << "out vec4 frag;\n";
  s << "uniform vec2 u_size;\n";
  s << "layout(binding = " << unit << ") uniform sampler2DArray u_lf;\n";
  // Outside its view's rectangle (beyond 1e-6) a tap reads clear, as LightField::sample does.
  s << "float lf_inside(vec2 st) {\n";
  s << "  return all(greaterThanEqual(st, vec2(-1e-6))) && all(lessThanEqual(st, vec2(1.000001)))"
       " ? 1.0 : 0.0;\n}\n";
  s << "void main() {\n";
  s << "  vec3 p = vec3(gl_FragCoord.xy / u_size * 2.0 - 1.0, 1.0);\n";
  s << "  vec2 st;\n";
  s << "  vec4 acc = vec4(0.0);\n";
  const std::string view =
      "vec2(" + glsl_float(L.view_width) + ", " + glsl_float(L.view_height) + ")";
  const std::string layer =
      "vec2(" + glsl_float(L.layer_width) + ", " + glsl_float(L.layer_height) + ")";
  for (size_t k = begin; k < end; ++k) {
    const DirectTap& t = frame.taps[k];
    const TextureAddress a = address_of_view(L, t.view);
    s << "  st = vec2(" << dot3(t.s) << ", " << dot3(t.t) << ")";
    if (!frame.affine) s << " / " << dot3(t.w);
    s << ";\n";
    // One view a layer: GL_CLAMP_TO_EDGE clamps to the edge texels as LightField::sample_view
    // does; tiles clamp to their own view's edge texels.
    const std::string tc = per_layer ? std::string("st")
                                     : "(vec2(" + glsl_float(a.view.x) + ", " +
                                           glsl_float(a.view.y) + ") + clamp(st * " + view +
                                           ", vec2(0.5), " + view + " - 0.5)) / " + layer;
    s << "  acc += (" << glsl_float(t.weight) << " * lf_inside(st)) * textureLod(u_lf, vec3(" << tc
      << ", " << glsl_float(a.layer) << "), 0.0);\n";
  }
  s << "  frag = acc;\n";
  s << "}\n";
  return s.str();
}

}  // namespace lf::gpu
