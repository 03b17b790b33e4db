// projection_view, probe_focus and focus_setting (lf/render.hpp): the first projection's eye
// and screen and the scene's camera, for lfedit view's camera controls, its eye and screen text,
// and its autofocus.
#include <algorithm>
#include <cmath>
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
                     std::vector<long long>& counts, ProjectionView& out,
                     const Node** project = nullptr) {
  if (n.op == Op::Project) {
    if (project) *project = &n;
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
    return find_projection(cx, n.body(), env, counts, out, project);
  }
  // Only fields and images hold projections.
  if (n.type != ir::Type::Image && n.type != ir::Type::LightField) return false;
  for (const auto& k : n.kids)
    if (k && find_projection(cx, *k, env, counts, out, project)) return true;
  return false;
}

// The cameras to ask: all of a small array, else about 5 x 5 spread over it.
std::vector<int> probe_cameras(const LightFieldInfo& info) {
  const int rs = std::max(1, (info.rows + 4) / 5), cs = std::max(1, (info.cols + 4) / 5);
  std::vector<int> out;
  for (int r = 0; r < info.rows; r += rs)
    for (int c = 0; c < info.cols; c += cs) out.push_back(r * info.cols + c);
  return out;
}

struct DepthCost {
  double cost = HUGE_VAL;  // HUGE_VAL: not enough opaque cameras see the point
  Vec3 point{0.0};
};

// How much the cameras disagree about the point at signed distance z from the camera plane
// along the ray (leaf frame): the colour variance over the cameras that see it opaque, summed
// over a 3x3 patch of texels around it.
DepthCost cost_at(const LightField& lf, const std::vector<int>& cams, const Ray& ray, double z) {
  const LightFieldInfo& info = lf.info();
  const Vec3 n = glm::normalize(info.uv.normal());
  const double side = glm::dot(info.st.origin - info.uv.origin, n) >= 0.0 ? 1.0 : -1.0;
  const double along = glm::dot(ray.dir, n);
  DepthCost out;
  if (std::abs(along) < 1e-12 * glm::length(ray.dir)) return out;
  const double t = (side * z - glm::dot(ray.origin - info.uv.origin, n)) / along;
  if (!(t > 0.0)) return out;
  out.point = ray.origin + t * ray.dir;
  const double da = 1.0 / info.width, db = 1.0 / info.height;
  double total = 0.0;
  int patches = 0;
  std::vector<Rgba> seen;
  for (int py = -1; py <= 1; ++py)
    for (int px = -1; px <= 1; ++px) {
      seen.clear();
      for (int k : cams) {
        const Vec3 cam = info.camera_position(k);
        const auto hit = intersect_plane(Ray{cam, out.point - cam}, info.st);
        if (!hit) continue;
        const double a = hit->a + px * da, b = hit->b + py * db;
        if (a < 0.0 || a > 1.0 || b < 0.0 || b > 1.0) continue;
        const Rgba c = lf.sample_view(k, a, b);
        if (c.a < 0.5f) continue;
        seen.push_back(Rgba(c.r / c.a, c.g / c.a, c.b / c.a, 1.0f));  // straight colour
      }
      if (seen.size() < 3 || seen.size() * 2 < cams.size()) continue;
      double mean[3] = {0, 0, 0};
      for (const Rgba& c : seen) mean[0] += c.r, mean[1] += c.g, mean[2] += c.b;
      for (double& m : mean) m /= double(seen.size());
      double var = 0.0;
      for (const Rgba& c : seen)
        var += (c.r - mean[0]) * (c.r - mean[0]) + (c.g - mean[1]) * (c.g - mean[1]) +
               (c.b - mean[2]) * (c.b - mean[2]);
      total += var / double(seen.size());
      ++patches;
    }
  if (patches >= 5) out.cost = total / patches;
  return out;
}

// Decodes views for the probe; frees those it decoded when it goes.
class ProbeViews {
 public:
  ProbeViews(LightField& lf, const std::vector<int>& views, Channels channels) : lf_(lf) {
    for (int v : views)
      if (!lf.view_loaded(v)) mine_.push_back(v);
    lf.load_views(mine_, channels);
  }
  ~ProbeViews() { lf_.unload_views(mine_); }
  ProbeViews(const ProbeViews&) = delete;
  ProbeViews& operator=(const ProbeViews&) = delete;

 private:
  LightField& lf_;
  std::vector<int> mine_;
};

// The screen's distance from the eye along its normal, for the params' current values.
double screen_depth(const Scene& scene, const SceneNeeds& needs) {
  const ProjectionView v = projection_view(scene, needs);
  const Vec3 n = glm::cross(v.screen_right, v.screen_up);
  const double len = glm::length(n);
  return len > 0.0 ? std::abs(glm::dot(v.screen_center - v.eye, n / len)) : 0.0;
}

}  // namespace

FocusProbe probe_focus(const Scene& scene, const SceneNeeds& needs, int x, int y, int width,
                       int height) {
  FocusProbe out;
  const detail::EvalContext cx{&scene, &needs, true};
  const ir::NodePtr bound = bind_params(scene, scene.render);
  detail::Env env;
  std::vector<long long> counts;
  ProjectionView view;
  const Node* project = nullptr;
  if (!find_projection(cx, *bound, env, counts, view, &project) || !project) {
    out.why = "the scene shows no projection";
    return out;
  }
  const Ray ray = detail::pixel_ray(
      view.eye, Rect::from_center(view.screen_center, view.screen_right, view.screen_up), x, y,
      width, height);
  const Vec3 normal = glm::normalize(glm::cross(view.screen_right, view.screen_up));
  const detail::FieldProgram field = detail::compile_field(cx, project->field(), env);
  bool some_leaf = false, textureless = false;
  for (const auto& node : field.nodes) {
    if (node.kind != detail::FieldNode::Kind::Leaf || !node.rigid || !node.lf) continue;
    const auto& need = needs.lightfields[size_t(node.lightfield_index)];
    if (!need.lf) continue;
    some_leaf = true;
    const LightFieldInfo& info = need.lf->info();
    const std::vector<int> cams = probe_cameras(info);
    ProbeViews decoded(*need.lf, cams, need.channels);
    const Ray leaf_ray = transform_ray(node.to_leaf, ray);
    const double planes =
        std::abs(glm::dot(info.st.origin - info.uv.origin, glm::normalize(info.uv.normal())));
    if (!(planes > 0.0)) continue;
    constexpr int kDepths = 256;
    const double near_inv = 1.0 / (0.1 * planes), far_inv = 1.0 / (100.0 * planes);
    std::vector<DepthCost> costs(kDepths);
    std::vector<double> inv(kDepths);
    for (int k = 0; k < kDepths; ++k) {
      inv[size_t(k)] = near_inv + (far_inv - near_inv) * k / (kDepths - 1);
      costs[size_t(k)] = cost_at(*need.lf, cams, leaf_ray, 1.0 / inv[size_t(k)]);
    }
    std::vector<double> finite;
    int best = -1;
    for (int k = 0; k < kDepths; ++k) {
      if (!std::isfinite(costs[size_t(k)].cost)) continue;
      finite.push_back(costs[size_t(k)].cost);
      if (best < 0 || costs[size_t(k)].cost < costs[size_t(best)].cost) best = k;
    }
    if (finite.size() < 3) continue;  // this light field is clear or out of sight there
    std::nth_element(finite.begin(), finite.begin() + ptrdiff_t(finite.size() / 2), finite.end());
    const double median = finite[finite.size() / 2];
    const double least = costs[size_t(best)].cost;
    if (!(median > 1e-9 + 2.0 * least)) {
      textureless = true;
      continue;
    }
    // A parabola through the least and its two neighbours, in inverse depth.
    double inv_best = inv[size_t(best)];
    if (best > 0 && best + 1 < kDepths && std::isfinite(costs[size_t(best - 1)].cost) &&
        std::isfinite(costs[size_t(best + 1)].cost)) {
      const double c0 = costs[size_t(best - 1)].cost, c1 = least, c2 = costs[size_t(best + 1)].cost;
      const double curve = c0 - 2.0 * c1 + c2;
      if (curve > 0.0) {
        const double shift = std::clamp(0.5 * (c0 - c2) / curve, -0.5, 0.5);
        inv_best += shift * (inv[1] - inv[0]);
      }
    }
    const DepthCost at = cost_at(*need.lf, cams, leaf_ray, 1.0 / inv_best);
    const Vec3 leaf_point = std::isfinite(at.cost) ? at.point : costs[size_t(best)].point;
    out.point = transform_point(glm::inverse(node.to_leaf), leaf_point);
    out.depth = std::abs(glm::dot(out.point - view.eye, normal));
    out.contrast = least > 0.0 ? median / least : HUGE_VAL;
    out.lightfield = node.lightfield_index;
    out.found = std::isfinite(out.depth) && out.depth > 0.0;
    if (out.found) return out;
  }
  out.why = !some_leaf    ? "the pixel sees no light field through rigid transforms"
            : textureless ? "the views look alike at every depth there (no texture to focus on)"
                          : "the pixel sees no opaque surface of a light field";
  return out;
}

FocusSetting focus_setting(const Scene& scene, const SceneNeeds& needs, double depth) {
  FocusSetting out;
  Scene trial = scene;
  auto depth_at = [&](int p, double v) {
    trial.params[size_t(p)].value = v;
    return screen_depth(trial, needs);
  };
  double best_effect = 0.0;
  for (size_t p = 0; p < scene.params.size(); ++p) {
    const ParamDecl& d = scene.params[p];
    if (d.hidden || !d.min || !d.max || !(*d.max > *d.min)) continue;
    double effect = 0.0;
    try {
      effect = std::abs(depth_at(int(p), *d.max) - depth_at(int(p), *d.min));
    } catch (const Error&) {
      effect = 0.0;  // a value that breaks the scene (a degenerate plane) does not focus it
    }
    trial.params[p].value = d.value;
    if (effect > best_effect * (1.0 + 1e-12) && effect > 1e-12) {
      best_effect = effect;
      out.param = int(p);
    }
  }
  if (out.param < 0) {
    out.why = "no param with a range moves the screen (the plane in focus)";
    return out;
  }
  const ParamDecl& d = scene.params[size_t(out.param)];
  constexpr int kSteps = 64;
  std::vector<double> values(kSteps + 1), miss(kSteps + 1);
  for (int k = 0; k <= kSteps; ++k) {
    values[size_t(k)] = *d.min + (*d.max - *d.min) * k / kSteps;
    try {
      miss[size_t(k)] = depth_at(out.param, values[size_t(k)]) - depth;
    } catch (const Error&) {
      miss[size_t(k)] = NAN;
    }
  }
  // The bracket nearest the current value where the screen passes the depth.
  int bracket = -1;
  for (int k = 0; k < kSteps; ++k) {
    const double a = miss[size_t(k)], b = miss[size_t(k + 1)];
    if (!(std::isfinite(a) && std::isfinite(b)) || (a > 0.0) == (b > 0.0)) continue;
    if (bracket < 0 ||
        std::abs(values[size_t(k)] - d.value) < std::abs(values[size_t(bracket)] - d.value))
      bracket = k;
  }
  if (bracket < 0) {
    int nearest = -1;
    for (int k = 0; k <= kSteps; ++k)
      if (std::isfinite(miss[size_t(k)]) &&
          (nearest < 0 || std::abs(miss[size_t(k)]) < std::abs(miss[size_t(nearest)])))
        nearest = k;
    if (nearest < 0) {
      out.param = -1;
      out.why = "the focus param '" + d.name + "' breaks the scene over its whole range";
      return out;
    }
    out.value = values[size_t(nearest)];
    out.clamped = true;
    return out;
  }
  double lo = values[size_t(bracket)], hi = values[size_t(bracket + 1)];
  double miss_lo = miss[size_t(bracket)];
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double m = depth_at(out.param, mid) - depth;
    if ((m > 0.0) == (miss_lo > 0.0))
      lo = mid, miss_lo = m;
    else
      hi = mid;
  }
  out.value = std::clamp(0.5 * (lo + hi), *d.min, *d.max);
  return out;
}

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
