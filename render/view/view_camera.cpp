#include "view_camera.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace lf::view {

namespace {

Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  const double n = glm::length(v);
  return n > 0.0 && std::isfinite(n) ? v / n : fallback;
}

}  // namespace

void widen_to_all_views(SceneNeeds& needs) {
  for (auto& need : needs.lightfields) {
    if (!need.lf || !need.views_read) continue;
    need.views.resize(size_t(need.lf->info().view_count()));
    for (size_t v = 0; v < need.views.size(); ++v) need.views[v] = int(v);
  }
}

LightFieldMap opened(const Scene& scene, const SceneNeeds& needs) {
  LightFieldMap map;
  for (size_t i = 0; i < needs.lightfields.size() && i < scene.lightfields.size(); ++i)
    if (needs.lightfields[i].lf) map[scene.lightfields[i].path] = needs.lightfields[i].lf;
  return map;
}

int drag_lens_limit(double still_ms, long long still_samples, long long samples_at_8,
                    double budget_ms) {
  if (!(still_ms > 0.0) || still_samples < 1 || samples_at_8 < 1) return 8;
  const double per_sample = still_ms / double(still_samples);
  const double sums = std::max(1.0, double(samples_at_8) / 8.0);
  const double fits = std::floor(budget_ms / per_sample / sums);
  return int(std::clamp(fits, 1.0, 8.0));
}

int next_drag_lens_limit(int limit, double frame_ms, double budget_ms) {
  limit = std::clamp(limit, 1, 8);
  if (!(frame_ms > 0.0) || !std::isfinite(frame_ms)) return limit;
  if (frame_ms > 1.1 * budget_ms)
    return std::clamp(int(std::floor(limit * budget_ms / frame_ms)), 1, limit - (limit > 1));
  if (frame_ms < 0.7 * budget_ms) return std::min(8, limit + 1);
  return limit;
}

void ViewCamera::reset(const ProjectionView& base, double step, int image_width, int image_height,
                       double orbit_span) {
  base_ = base;
  orbit_span_ = orbit_span > 0.0 && std::isfinite(orbit_span) ? orbit_span : 60.0;
  step_ = step > 0.0 && std::isfinite(step) ? step : 0.01;
  width_ = std::max(1, image_width);
  height_ = std::max(1, image_height);
  home();
}

void ViewCamera::rebase(const ProjectionView& base) {
  base_ = base;
  if (!moved_) pivot_ = base_.screen_center;
}

void ViewCamera::home() {
  motion_ = Mat4(1.0);
  pivot_ = base_.screen_center;
  moved_ = false;
}

void ViewCamera::apply(const Mat4& world) {
  motion_ = world * motion_;
  // Keep the rotation a rotation: re-orthonormalise after many small turns.
  glm::dmat3 r(motion_);
  Vec3 x = unit_or(r[0], Vec3(1, 0, 0));
  Vec3 y = unit_or(r[1] - glm::dot(r[1], x) * x, Vec3(0, 1, 0));
  Vec3 z = glm::cross(x, y);
  motion_[0] = glm::dvec4(x, 0.0);
  motion_[1] = glm::dvec4(y, 0.0);
  motion_[2] = glm::dvec4(z, 0.0);
  moved_ = true;
}

void ViewCamera::orbit(double dx, double dy) {
  const double per_pixel = glm::radians(orbit_span_) / width_;
  const Vec3 up_axis = unit_or(base_.screen_up, Vec3(0, 1, 0));
  const Vec3 right_axis = unit_or(right(), Vec3(1, 0, 0));
  Mat4 turn = glm::rotate(Mat4(1.0), -dx * per_pixel, up_axis);
  turn = glm::rotate(Mat4(1.0), -dy * per_pixel, right_axis) * turn;
  apply(glm::translate(Mat4(1.0), pivot_) * turn * glm::translate(Mat4(1.0), -pivot_));
}

void ViewCamera::pan(double dx, double dy) {
  // World units a pixel at the pivot's depth: the screen's width over the image's, scaled from
  // the screen's distance to the pivot's, both along the view direction.
  const Vec3 e = eye(), c = screen_center();
  const Vec3 normal = unit_or(glm::cross(right(), up()), Vec3(0, 0, 1));
  const double screen_depth = std::abs(glm::dot(c - e, normal));
  const double pivot_depth = std::abs(glm::dot(pivot_ - e, normal));
  if (!(screen_depth > 0.0)) return;
  const double scale = pivot_depth / screen_depth;
  const double per_x = 2.0 * glm::length(right()) / width_ * scale;
  const double per_y = 2.0 * glm::length(up()) / height_ * scale;
  const Vec3 r = unit_or(right(), Vec3(1, 0, 0)), u = unit_or(up(), Vec3(0, 1, 0));
  // The content follows the mouse: the camera moves the other way.
  const Vec3 delta = -dx * per_x * r + dy * per_y * u;
  apply(glm::translate(Mat4(1.0), delta));
  pivot_ += delta;
}

void ViewCamera::dolly(double notches) {
  const double keep = std::pow(0.9, notches);  // of the distance to the pivot
  if (!std::isfinite(keep)) return;
  apply(glm::translate(Mat4(1.0), (1.0 - keep) * (pivot_ - eye())));
}

void ViewCamera::step(int sx, int sy) {
  const Vec3 r = unit_or(base_.screen_right, Vec3(1, 0, 0));
  const Vec3 u = unit_or(base_.screen_up, Vec3(0, 1, 0));
  const Vec3 delta = step_ * (double(sx) * r + double(sy) * u);
  apply(glm::translate(Mat4(1.0), delta));
  pivot_ += delta;
}

}  // namespace lf::view
