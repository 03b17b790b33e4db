// projection_view (lf/render.hpp): the first projection's eye and screen, and the scene's
// camera, for lfedit view's camera controls and its eye and screen text.
#include <string>
#include <vector>

#include "field_program.hpp"
#include "ir.hpp"
#include "lf/render.hpp"

namespace lf {

namespace {

using ir::Node;
using ir::Op;

// Depth first through the bound tree: the first Project, with the env binding each enclosing
// sum's lens variable to the weighted centre of its lens.
bool find_projection(const detail::EvalContext& cx, const Node& n, detail::Env& env,
                     std::vector<long long>& counts, ProjectionView& out) {
  if (n.op == Op::Project) {
    out.found = true;
    out.eye = detail::eval_vec(cx, n.eye(), env);
    const Node& screen = n.screen();
    out.screen_center = detail::eval_vec(cx, screen.center(), env);
    out.screen_right = detail::eval_vec(cx, screen.right(), env);
    out.screen_up = detail::eval_vec(cx, screen.up(), env);
    if (n.eye().op == Op::LensVar) {
      out.eye_is_lens = true;
      out.lens_samples = counts[size_t(n.eye().lens_depth())];
    }
    return true;
  }
  if (n.op == Op::Sum) {
    const auto samples = detail::eval_lens(cx, n.lens(), env);
    Vec3 centre(0.0);
    double total = 0.0;
    for (const auto& s : samples) centre += s.weight * s.point, total += s.weight;
    if (total > 0.0) centre /= total;
    env.lens.resize(size_t(n.depth()) + 1, Vec3(0.0));
    counts.resize(size_t(n.depth()) + 1, 1);
    env.lens[size_t(n.depth())] = centre;
    counts[size_t(n.depth())] = (long long)samples.size();
    return find_projection(cx, n.body(), env, counts, out);
  }
  // Only fields and images hold projections.
  if (n.type != ir::Type::Image && n.type != ir::Type::LightField) return false;
  for (const auto& k : n.kids)
    if (k && find_projection(cx, *k, env, counts, out)) return true;
  return false;
}

}  // namespace

ProjectionView projection_view(const Scene& scene, const SceneNeeds& needs) {
  ProjectionView out;
  const detail::EvalContext cx{&scene, &needs, true};
  if (scene.camera)
    out.camera = detail::eval_transform(cx, *bind_params(scene, scene.camera), detail::Env{});
  if (!scene.render) return out;
  const ir::NodePtr bound = bind_params(scene, scene.render);
  detail::Env env;
  std::vector<long long> counts;
  find_projection(cx, *bound, env, counts, out);
  return out;
}

}  // namespace lf
