// The paper's figures as scenes: `lfedit demo OUTDIR --figure NAME`.
//
// Each figure of "Interactive Light Field Editing and Compositing" that lfedit can make is a scene
// file in render/examples/ (embedded into the program when it is built, so an installed lfedit
// needs no source tree). The scenes load synthetic stand-ins for the paper's captures from a
// folder `data/` beside them; this library builds those stand-ins (light fields rendered from
// analytic scenes with lf/synthetic.hpp, and the glass ball's ray tables with lf/raytable.hpp),
// only the ones a figure loads, writes the scene next to them and renders it.
//
//   data/flower.lf      a flower: soft-edged textured spheres as petals around a centre, a stem
//                       and two leaves, alpha everywhere else (11x11 cameras 10 cm apart)
//   data/giraffe.lf     a giraffe: body, neck, head, legs and tail, a patched texture, soft alpha
//   data/table.lf       the table top the objects stand on, its ST plane on the table's surface
//                       (so that to_light() finds the surface where a ray meets it)
//   data/background.lf  an opaque chequered wall 1.8 m away, its ST plane on the wall
//   data/env.lf         the room behind the viewer as the glass ball reflects it: dark, with a
//                       bright soft window; light without coverage (alpha 1/64, linear EXR)
//   data/ambient.lf     a uniform grey light field seen by every ray: R * ambient is R under
//                       ambient light only, what a shadow leaves of R
//   data/refr.lut       the glass ball (radius 0.15 at (0, 0, -1), index 1.5) refracting
//   data/refl.lut       the same ball reflecting
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "lf/render.hpp"
#include "lf/synthetic.hpp"

namespace lf::figures {

struct FigureScene {
  std::string name;   // "fig4": what --figure takes
  std::string stem;   // "fig4_refraction_highlight": the scene's file name without .lfs
  std::string title;  // what it shows, one line
  std::string text;   // the scene, as in render/examples/STEM.lfs
};

// Every figure, in the paper's order (embedded from render/examples/ at build time).
const std::vector<FigureScene>& figure_scenes();
// By name ("fig4") or stem ("fig4_refraction_highlight"); throws lf::Error listing the names.
const FigureScene& find_figure(const std::string& name);
// The data files a scene loads: the "data/NAME" paths of its load() and lut() calls, as NAME
// ("flower.lf", "refr.lut"), in the order they first appear.
std::vector<std::string> datasets_of(const FigureScene& figure);

// The analytic scenes behind the light fields (the glass ball is not one: it is a table).
SynthScene synth_flower();
SynthScene synth_giraffe();
SynthScene synth_table();
SynthScene synth_wall();
SynthScene synth_room();  // what env.lf sees: the dark room with its window, behind the viewer

// The glass ball of refr.lut and refl.lut.
inline constexpr double kBallRadius = 0.15;
inline const Vec3 kBallCenter{0.0, 0.0, -1.0};
inline constexpr double kBallIor = 1.5;

struct DataOptions {
  int view_size = 128;          // texels across the objects' views (others scale with it)
  int lut_positions = 48;       // ray table nodes along each position axis
  int lut_slopes = 12;          // and along each slope axis
  double lut_max_angle = 14.0;  // degrees from -z the ray tables cover
};

// Builds data file `name` ("flower.lf", "refr.lut", ...) into `data_dir`, replacing what is
// there. Throws lf::Error for a name it does not know.
void build_dataset(const std::filesystem::path& data_dir, const std::string& name,
                   const DataOptions& options);

struct FigureRunOptions {
  int size = 256;  // square output, pixels
  Backend backend = Backend::Gpu;
  DataOptions data;
};

struct FigureResult {
  const FigureScene* figure = nullptr;
  std::filesystem::path scene;                  // figures_dir/STEM.lfs
  std::vector<std::filesystem::path> pictures;  // figures_dir/STEM.png, then any variants
  double seconds = 0.0;                         // rendering only
};

// Writes the scenes of `names` ("fig4", ..., or "all") into figures_dir, builds the data files
// they load (each once, none that no chosen scene loads) into figures_dir/data, renders each scene
// into figures_dir/STEM.png (fig8 also renders its hard-shadow variant, STEM_hard.png) and reports
// each step through `say`.
std::vector<FigureResult> make_figures(const std::filesystem::path& figures_dir,
                                       const std::vector<std::string>& names,
                                       const FigureRunOptions& options,
                                       const std::function<void(const std::string&)>& say);

// The `--set` assignments of a figure's extra pictures: {suffix, assignments}.
struct FigureVariant {
  std::string suffix;  // "_hard": the picture is STEM_hard.png
  std::vector<std::string> assignments;
};
std::vector<FigureVariant> figure_variants(const FigureScene& figure);

}  // namespace lf::figures
