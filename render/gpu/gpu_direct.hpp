// The direct path: a refocus or a pinhole whose eyes sit on the light field's camera plane, drawn
// as the shift-and-sum a user would write — one texture tap per camera per sample per pixel and
// nothing else.
//
// When every eye of a frame sits on the UV plane, each ray of a sample meets that plane at the
// eye, so the cameras it blends and their weights are the same for the whole image, and where
// the ray meets the ST plane is a projective map of the pixel. A sample at a camera is then one
// warped view; a sample between cameras is up to four, weighted bilinearly. The CPU works out,
// per frame, the list of taps — (view, weight, the 3x3 map from the pixel's ndc to the view's
// texture coordinates) — and a fixed fragment program reads them from a uniform block in a loop
// with no branch and no plane intersection: the row of a tap is two dot products (three and a
// divide where the screen is tilted against the ST plane) and one bilinear tap.
//
// It applies to a render expression `sum(i in LENS) project(EYE, SCREEN, FIELD)` or
// `project(EYE, SCREEN, FIELD)` whose FIELD is one light field behind rigid transforms (`at`,
// `warp(…, transform(…))`; any of them may move with the lens variable or params). The taps are
// recomputed from the current params every frame; a frame where some eye is off the UV plane
// (or the field needs a view that was not uploaded) returns no taps and is drawn by the general
// program instead.
#pragma once

#include <optional>
#include <vector>

#include "field_program.hpp"
#include "ir.hpp"
#include "lf/lightfield.hpp"
#include "lf/texture_layout.hpp"

namespace lf::gpu {

// The render expression's shape, found once.
struct DirectPlan {
  const ir::Node* sum = nullptr;      // the root sum, or null for a lone projection
  const ir::Node* project = nullptr;  // the projection
  int lightfield = -1;                // the light field it reads (index into Scene::lightfields)
};

// The plan for `root`, or nothing where the direct path does not apply.
std::optional<DirectPlan> plan_direct(const detail::EvalContext& cx, const ir::Node& root);

// One texture tap: (s, t, w) = rows * (ndc.x, ndc.y, 1), and the view is read at texture
// coordinates (s / w, t / w) of its own rectangle (s along its width, t down its height, both 0
// to 1); outside the rectangle by more than 1e-6 the tap reads clear.
struct DirectTap {
  double s[3] = {0, 0, 0}, t[3] = {0, 0, 0}, w[3] = {0, 0, 1};
  int view = -1;
  double weight = 0.0;  // the lens sample's weight times the camera's bilinear weight
};

struct DirectFrame {
  std::vector<DirectTap> taps;  // in lens order, a sample's cameras together
  bool affine = true;           // every tap's w row is (0, 0, 1): no divide needed
};

// The taps of a frame for the current params (ndc covers the screen whatever the output size);
// nothing where some eye is off the UV plane or a tap's view is not in `layout` (slot -1).
std::optional<DirectFrame> direct_taps(const detail::EvalContext& cx, const DirectPlan& plan,
                                       const LightField& lf, const TextureLayout& layout);

// The fragment program that draws taps [begin, end) of `frame`, unrolled with every number a
// constant: on llvmpipe a loop over a uniform block of taps costs some 1.8x the taps themselves
// (measured, 81 taps at 512²), constants let the compiler fold all but the taps. A frame is drawn
// as chunks of at most kDirectMaxTaps taps (compile time grows faster than the tap count), added
// by blending. The light field's array texture is on unit `unit`.
inline constexpr int kDirectMaxTaps = 128;
std::string direct_program_source(const DirectFrame& frame, size_t begin, size_t end,
                                  const TextureLayout& layout, int unit);

// Whether every uploaded view of `layout` fills its own layer at its origin.
bool one_view_per_layer(const TextureLayout& layout);

}  // namespace lf::gpu
