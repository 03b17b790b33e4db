// A synthetic camera array in front of a known background, for matting end to end (tests, the
// demo): every camera photographs an object in front of a studio wall and, once the object is
// gone, the wall alone (the clean plate); both with camera noise, as 8-bit sRGB files. The
// object's own light field, with exact alpha, is the answer matting should recover.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lf/synthetic.hpp"

namespace lf::matting {

// A textured wall behind the demo's objects, 1.8 m away, filling every view: smooth variation
// between a teal close to the back sphere's and a warm grey (so some of the object's colours
// match the plate: the hard case).
SynthScene synth_studio_wall();

struct MattingCapture {
  Capture truth;   // the object alone: premultiplied, with its alpha
  Capture images;  // the object in front of the wall, opaque, noisy
  Capture plates;  // the wall alone, opaque, noisy (independent noise)
};

// Renders the three captures with `options` (one grid of cameras); noise of σ (linear light,
// clipped to [0, 1]) drawn from std::mt19937(seed), independently for images and plates.
MattingCapture render_matting_capture(const SynthScene& object, const SynthScene& wall,
                                      const CaptureOptions& options, double noise, uint32_t seed);

// The file name of camera (row, col)'s image, plate and matte: "view_RR_CC.png".
std::string matting_view_file(int row, int col);

// Writes DIR/images/view_RR_CC.png and DIR/plates/view_RR_CC.png (8-bit sRGB, atomic) and
// DIR/capture.json: a grid manifest (lfedit ingest grid) whose views are
// DIR/<mattes>/view_RR_CC.png with straight alpha, so that
//   lfedit matte DIR/images --plates DIR/plates -o DIR/<mattes>
//   lfedit ingest grid DIR/capture.json -o OBJECT.lf
// turns the capture into the object's light field.
void write_matting_capture(const MattingCapture& capture, const std::filesystem::path& dir,
                           const std::string& mattes = "mattes");

// The hard set's camera array (issue 23): a flat object 0.3 m in front of a wall, seen by a grid
// of cameras, each with its own clean plate. The object's colours are one photograph, the
// wall's another (the hard set's photographs under `data`, procedural pictures without them);
// its shape an opaque rounded rectangle with soft (1.5 px) edges and two discs: a real hole
// (alpha 0: the wall shows through, moving with the wall from view to view) and a patch whose
// colours are the wall's as the centre camera sees it behind the patch (invisible against the
// plate in that view, moving with the object in the others). Rendered in linear light at one
// point sample per pixel (textures bilinear), the ST plane between object and wall (both
// move between views), then noise of σ on the encoded sRGB values of images and plates
// independently, 8-bit.
struct ArrayCaptureOptions {
  int rows = 3;
  int cols = 3;
  double spacing = 0.055;      // metres between neighbouring cameras
  double object_depth = 0.8;   // the object's plane is z = -object_depth
  double wall_gap = 0.3;       // the wall is that far behind it
  double st_depth = 1.0;       // the ST plane
  double st_half_width = 0.3;  // square views of the ST rectangle
  int size = 240;              // view side in pixels
  double noise = 0.01;         // σ on the sRGB code values (in units of full scale)
  uint32_t seed = 1;
  // Extreme cases: a wall of one colour (its picture's mean: nothing moves against it) and an
  // object of one colour (nothing to find its depth by).
  bool flat_wall = false;
  bool flat_object = false;
  // Also the unrectified cameras of a rig: camera v's raw image (size × size) is the scene
  // through its own homography H_v from raw pixels to ST texels: a zoom of 1.15 about the
  // centre, a turn of rig_turn_deg·(v − centre view) and a shift of v px along x.
  bool rig = false;
  double rig_turn_deg = 2.0;
};

struct ArrayMattingCapture {
  MattingCapture capture;
  // Per view (row-major), the pixels at least 2 px inside the hole and inside the patch.
  std::vector<std::vector<uint8_t>> hole, patch;
  // With options.rig: the raw cameras, row-major; their images and plates noisy like the
  // views, the truth premultiplied; homography: row-major 3×3, raw pixel corner coordinates to
  // ST texels of the whole ST rectangle (what RIG.json holds).
  std::vector<Image> raw_images, raw_plates, raw_truth;
  std::vector<std::vector<uint8_t>> raw_hole, raw_patch;
  std::vector<std::array<double, 9>> homography;
};

ArrayMattingCapture array_matting_capture(const std::filesystem::path& data,
                                          const ArrayCaptureOptions& options);

// Writes a rig capture (options.rig): DIR/images/view_RR_CC.png and DIR/plates/ (the raw
// cameras, 8-bit sRGB) and DIR/rig.json (lfedit-rig: the grid, the ST plane, the view size,
// each camera's image, place, position and homography), so that
//   lfedit matte DIR/images --plates DIR/plates -o DIR/mattes --array DIR/rig.json
//   lfedit ingest rig DIR/rig.json DIR/mattes -o OBJECT.lf
// work on it. lf::Error without the raw cameras.
void write_rig_capture(const ArrayMattingCapture& capture, const std::filesystem::path& dir);

}  // namespace lf::matting
