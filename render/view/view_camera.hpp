// lfedit view's camera controls: orbit, pan and dolly with the mouse, steps of the eye over the
// camera plane with the arrow keys. The state is a rigid motion V of the scene's first
// projection (its eye, screen and lens together) in the frame of the scene's own camera, which
// the viewer hands to set_view_motion (lf/scene.hpp); the pivot is the point the view orbits
// about and dollies toward, at first the centre of the projection's screen.
#pragma once

#include "lf/geometry.hpp"
#include "lf/render.hpp"

namespace lf::view {

// Every view of each light field read: once the user moves the camera, any view may come into
// sight, and uploading them all once beats a new upload at every step.
void widen_to_all_views(SceneNeeds& needs);
// The light fields a scene has open, by path, for analyze_scene to take as they are.
LightFieldMap opened(const Scene& scene, const SceneNeeds& needs);

// How long a frame may take while the user drags, by default (lfedit view --frame-budget).
inline constexpr double kFrameBudgetMs = 50.0;

// Progressive refinement: the lens samples each sum draws while the user drags. As many as the
// still frame's cost per sample (still_ms over still_samples, its samples a pixel) fits into
// budget_ms, shared among the sums a pixel meets (samples_at_8, the samples a pixel at 8 a sum,
// over 8), between 1 and 8; 8 before any still frame was timed.
int drag_lens_limit(double still_ms, long long still_samples, long long samples_at_8,
                    double budget_ms = kFrameBudgetMs);
// The next drag frame's count after a frame at `limit` took frame_ms: down in proportion where it
// ran over budget_ms by a tenth, up by one where it took under 70% of it; between 1 and 8.
int next_drag_lens_limit(int limit, double frame_ms, double budget_ms = kFrameBudgetMs);

class ViewCamera {
 public:
  // `base`: the first projection as the scene places it (before any camera); `step`: the length
  // of an arrow key's step, `image_width` x `image_height` the rendered image's size in pixels
  // (for the pan: the screen spans the image whatever its aspect), `orbit_span` the degrees a
  // drag across the whole image turns the view.
  void reset(const ProjectionView& base, double step, int image_width, int image_height,
             double orbit_span = 60.0);
  // The base projection changed (the scene was edited or a param moved its screen): the motion
  // is kept, and the pivot follows the screen's centre where the user has not moved the view.
  void rebase(const ProjectionView& base);

  // A drag of (dx, dy) pixels (x right, y down): the view turns about the pivot, orbit_span
  // over the image's width, about the base screen's up axis for dx and the current right axis
  // for dy.
  void orbit(double dx, double dy);
  // A drag of (dx, dy) pixels: eye, screen and pivot move parallel to the screen so that a point
  // at the pivot's depth follows the mouse.
  void pan(double dx, double dy);
  // The wheel: each notch takes the eye 10% of the way to the pivot (negative notches back).
  void dolly(double notches);
  // Arrow keys: the eye (and screen) a step along the base screen's right (sx) and up (sy).
  void step(int sx, int sy);
  // Home: back to where the scene puts the view.
  void home();

  const Mat4& motion() const { return motion_; }
  bool moved() const { return moved_; }
  const Vec3& pivot() const { return pivot_; }
  // The current eye, screen centre and screen axes (base frame).
  Vec3 eye() const { return transform_point(motion_, base_.eye); }
  Vec3 right() const { return transform_dir(motion_, base_.screen_right); }
  Vec3 up() const { return transform_dir(motion_, base_.screen_up); }
  Vec3 screen_center() const { return transform_point(motion_, base_.screen_center); }

 private:
  void apply(const Mat4& world);  // motion_ = world * motion_

  ProjectionView base_;
  Mat4 motion_{1.0};
  Vec3 pivot_{0.0, 0.0, -1.0};
  double step_ = 0.01;
  double orbit_span_ = 60.0;
  int width_ = 512, height_ = 512;
  bool moved_ = false;
};

}  // namespace lf::view
