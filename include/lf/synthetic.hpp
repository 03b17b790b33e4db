// Synthetic captures: analytic scenes rendered into light fields with exact ground truth.
//
// A scene is a set of textured planes and spheres with soft alpha edges, over an optional
// background. Its radiance along any ray is known exactly (SynthScene::radiance), so tests can
// compare a renderer against the truth, and the demo needs no downloaded data. A capture places
// a rows x cols grid of cameras on the z = 0 plane and records, for every view pixel, the ray
// from the camera through the pixel's centre on the ST plane: views are point samples of the
// analytic radiance, so sampling a view at a pixel centre reproduces it exactly.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lf/geometry.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"

namespace lf {

struct SynthTexture {
  enum class Kind { Solid, Checker, Rings, Smooth };
  Kind kind = Kind::Solid;
  Rgba color0{1.0f, 1.0f, 1.0f, 1.0f};  // straight (not premultiplied) colour, linear
  Rgba color1{0.0f, 0.0f, 0.0f, 1.0f};
  double period = 0.1;  // metres per checker square / ring / smooth feature
  // Colour at surface coordinates (u, v) in metres.
  Rgba at(double u, double v) const;
};

struct SynthPlane {
  Rect rect;  // the textured rectangle (texture coordinates: a*|right|, b*|up|)
  SynthTexture texture;
  double soft_edge = 0.0;  // metres over which alpha ramps from 0 at the border to full
  float opacity = 1.0f;    // alpha multiplier
};

struct SynthSphere {
  Vec3 center{0.0};
  double radius = 0.1;
  SynthTexture texture;    // on (longitude, latitude) times radius
  double soft_edge = 0.0;  // fraction of the radius over which alpha falls at the silhouette
  float opacity = 1.0f;
  // Diffuse shading under a fixed light from the upper left front, (-0.4, 0.5, 1) normalized:
  // colour *= 1 - shading + shading * max(0, n . light). 0 leaves the texture as it is. The
  // light is fixed in space, so a shaded sphere looks the same from every camera (Lambertian).
  float shading = 0.0f;
};

struct SynthScene {
  std::vector<SynthPlane> planes;
  std::vector<SynthSphere> spheres;
  std::optional<Rgba> background;  // seen by rays that hit nothing (straight colour); else clear

  // Premultiplied linear radiance along the half-line origin + t*dir, t > 0: the surfaces hit,
  // nearest first, composited with `over`. Never NaN; a zero direction gives clear.
  Rgba radiance(const Ray& ray) const;
  // Distance along the ray to the nearest surface hit with alpha > 0, or +infinity.
  // In metres (t * |dir|), whatever the length of dir.
  double depth(const Ray& ray) const;
};

struct CaptureOptions {
  int rows = 5;
  int cols = 5;
  double spacing = 0.05;       // metres between neighbouring cameras
  double st_depth = 1.0;       // the ST plane is z = -st_depth
  double st_half_width = 0.5;  // ST rectangle: centre (0,0,-st_depth) +- half extents
  double st_half_height = 0.5;
  int width = 64;  // view resolution
  int height = 64;
  ColorSpace color_space = ColorSpace::Srgb;  // how the views are to be stored
  std::string source = "synthetic";
};

// Camera (row, col) sits at x = (col - (cols-1)/2) * spacing, y = ((rows-1)/2 - row) * spacing,
// z = 0. The UV rectangle is the cameras' bounding box grown by half a spacing on every side
// (each camera owns one cell), so view (row, col) is at a = (col+0.5)/cols, b = 1-(row+0.5)/rows.
struct Capture {
  LightFieldInfo info;
  std::vector<Image> views;  // premultiplied linear, row-major
};
// info.alpha is Opaque when every pixel of every view has alpha 1; otherwise the convention of
// the files write_lightfield makes: Straight for sRGB (PNG), Premultiplied for linear (EXR).
// The views in memory are premultiplied either way. Bad options throw lf::Error.
Capture render_capture(const SynthScene& scene, const CaptureOptions& options);

// View `i` of a capture laid out as `info` says (its camera position, ST rectangle and view
// size), rendered as render_capture renders it: one ray per pixel from the camera through the
// pixel's centre on ST. The same pixels as render_capture's view i for the same options.
Image render_capture_view(const SynthScene& scene, const LightFieldInfo& info, int i);

// Writes the capture render_capture(scene, options) describes as a NAME.lf folder at `dir`
// (write_lightfield), each view rendered as it is written on a worker: a few views in memory
// at a time, whatever the capture's size (32x32 views of 1024x1024 is 16 GiB as float). With
// `opaque` the manifest says Opaque and a view with any alpha below 1 is an lf::Error naming
// it; otherwise the files' alpha convention. Returns the info written.
LightFieldInfo write_synthetic_capture(const std::filesystem::path& dir, const SynthScene& scene,
                                       const CaptureOptions& options, bool opaque,
                                       bool quiet = true);

// Ready-made scenes used by the demo and the tests.
SynthScene synth_checker_plane(double depth, double half_extent, double period);
SynthScene synth_spheres();   // two soft-edged textured spheres, no background (alpha)
SynthScene synth_backdrop();  // a textured wall with a soft-edged card in front (opaque)

}  // namespace lf
