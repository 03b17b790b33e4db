// GLSL generation: one fragment program for a scene's render expression (the paper's
// compilation of a composition into a single fragment program).
//
// The program is assembled from sections, each emitted by one method (STYLE.md item 7): the
// prolog, the prelude (the Ray type), uniforms (params, the output size, lens ranges), samplers
// and lens buffers, helper functions (only those the scene uses), one sampling function per
// light field, the user's GLSL functions, and main(). Params are uniforms, so `--set` changes a
// value without recompiling; lens samples live in shader storage buffers, computed on the CPU
// from the current params.
//
// Each light field's sampling function bakes in its geometry (UV and ST rectangles, camera
// positions, the slot of each uploaded view and the tile layout): those are facts of the files,
// not of the scene. It follows lf::LightField::sample(): quadrilinear over the four nearest
// cameras, transparent black outside either rectangle or for a ray parallel to a plane, texels
// clamped to the edge texel within the half-texel border; the hardware's bilinear filter on
// an sRGB texture does the decoding and the in-view interpolation.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "gpu_texture.hpp"
#include "lf/lightfield.hpp"
#include "lf/scene.hpp"

namespace lf::gpu {

// A light field as the program sees it.
struct LightFieldBinding {
  const LightField* lf = nullptr;  // null: the render expression does not sample it
  TextureLayout layout;
  int unit = -1;                   // texture unit of its sampler u_lf<index>
};

struct GeneratedProgram {
  std::string source;                  // the complete fragment shader
  std::vector<const ir::Node*> sums;   // Sum nodes; sum k reads buffer binding k, range u_lens<k>
  const ir::Node* root_sum = nullptr;  // the root, when it is a Sum: passes split its range
  std::set<std::string> operators;     // the operators compiled in
  std::vector<int> glsl_used;          // indices of the user functions the program calls
};

// Generates the fragment program of `root` (a scene's unbound render tree: params stay
// symbolic). `lightfields` is indexed like Scene::lightfields. Throws lf::Error at the place of
// a form the GPU backend cannot compile (lut(), to_light(), a lens that depends on an enclosing
// sum's variable).
GeneratedProgram generate_program(const Scene& scene, const ir::Node& root,
                                  const std::vector<LightFieldBinding>& lightfields);

// Replaces generated temporaries (t12, r7, ok3, …) by names numbered in order of appearance, so
// golden tests do not depend on the generator's counters.
std::string normalize_temporaries(const std::string& source);

// A float as a GLSL literal that reads back as the same 32-bit float.
std::string glsl_float(double v);

}  // namespace lf::gpu
