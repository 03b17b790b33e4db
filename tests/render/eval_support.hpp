// Helpers for the evaluator tests: small light fields in memory and scene rendering over them.
#pragma once

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"

namespace lf::test {

// A light field of rows x cols cameras, 2 cm apart on z = 0, ST plane z = -1 with half extent
// 0.5, views of w x h texels given by texel(view, x, y) (premultiplied linear), stored as float
// so that tests see no 8-bit rounding.
inline std::shared_ptr<LightField> make_lightfield(int rows, int cols, int w, int h,
                                                   const std::function<Rgba(int, int, int)>& texel,
                                                   AlphaMode alpha = AlphaMode::Premultiplied) {
  CaptureOptions c;
  c.rows = rows;
  c.cols = cols;
  c.width = w;
  c.height = h;
  c.spacing = 0.02;
  c.st_depth = 1.0;
  c.st_half_width = c.st_half_height = 0.5;
  c.color_space = ColorSpace::Linear;
  // The geometry of a synthetic capture; its texels replaced by ours.
  SynthScene empty;
  Capture cap = render_capture(empty, c);
  for (int v = 0; v < rows * cols; ++v)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) cap.views[size_t(v)].at(x, y) = texel(v, x, y);
  cap.info.alpha = alpha;
  cap.info.color_space = ColorSpace::Linear;
  return LightField::from_views(cap.info, cap.views);
}

inline std::shared_ptr<LightField> constant_lightfield(const Rgba& c) {
  return make_lightfield(2, 2, 4, 4, [c](int, int, int) { return c; });
}

// A capture of a synthetic scene, in memory, cameras 2 cm apart: float (linear) texels, or 8-bit
// sRGB as ingest writes them.
inline std::shared_ptr<LightField> synthetic_lightfield(const SynthScene& scene, int grid, int res,
                                                        ColorSpace space = ColorSpace::Linear) {
  CaptureOptions c;
  c.rows = c.cols = grid;
  c.width = c.height = res;
  c.spacing = 0.02;
  c.st_depth = 1.0;
  c.st_half_width = c.st_half_height = 0.5;
  c.color_space = space;
  Capture cap = render_capture(scene, c);
  return LightField::from_views(cap.info, cap.views);
}

// Renders scene text whose load("/mem/NAME.lf") resolve to the given light fields, on the CPU.
inline Image render_text(const std::string& text, const LightFieldMap& lfs, int w = 16, int h = 16,
                         RenderStats* stats = nullptr) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.quiet = true;
  o.backend = Backend::Cpu;  // these helpers test the reference evaluator
  RenderStats local;
  Image im = render_scene_text(text, "/mem/test.lfs", lfs, o, stats ? stats : &local);
  EXPECT_EQ((stats ? stats : &local)->nonfinite_fixed, 0) << "non-finite pixels were produced";
  return im;
}

// Renders scene text over light fields in memory on either backend, size x size, asserting that
// no pixel had to be cleared for being non-finite.
inline Image render_backend(const std::string& text, const LightFieldMap& lfs, Backend backend,
                            int size = 32, int max_layers = 0) {
  RenderOptions o;
  o.width = o.height = size;
  o.quiet = true;
  o.backend = backend;
  o.max_layers = max_layers;
  RenderStats stats;
  Image im = render_scene_text(text, "/mem/scene.lfs", lfs, o, &stats);
  EXPECT_EQ(stats.nonfinite_fixed, 0);
  EXPECT_TRUE(all_finite(im));
  return im;
}

// A point or vector and a plane as scene text, every digit kept.
inline std::string vec(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}
inline std::string plane(const Vec3& c, const Vec3& r, const Vec3& u) {
  return "plane(center: " + vec(c) + ", right: " + vec(r) + ", up: " + vec(u) + ")";
}

// The pinhole through the ST plane from the centre of the array.
inline const char* kPinhole =
    "project((0, 0, 0), plane(center: (0, 0, -1), right: (0.5, 0, 0), up: (0, 0.5, 0)), ";

inline void expect_images_near(const Image& a, const Image& b, float tol, const std::string& what) {
  ASSERT_EQ(a.width, b.width) << what;
  ASSERT_EQ(a.height, b.height) << what;
  float worst = 0.0f;
  int wx = 0, wy = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 4; ++c) {
        float d = std::abs(a.at(x, y)[c] - b.at(x, y)[c]);
        if (!(d <= worst)) {
          worst = d;
          wx = x;
          wy = y;
        }
      }
  EXPECT_LE(worst, tol) << what << ": largest difference at pixel (" << wx << ", " << wy << ")";
}

}  // namespace lf::test
