// GLSL generation: one fragment program for a scene's render expression (the paper's
// compilation of a composition into a single fragment program).
//
// The program is assembled from sections, each emitted by one method: the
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
#include "ir.hpp"
#include "lf/lightfield.hpp"
#include "lf/raytable.hpp"
#include "lf/scene.hpp"

namespace lf::gpu {

// A light field as the program sees it.
struct LightFieldBinding {
  const LightField* lf = nullptr;  // null: the render expression does not sample it
  // The manifest of every light field the render opens, sampled or not: a to_light() receiver
  // needs only its ST plane.
  const LightFieldInfo* info = nullptr;
  TextureLayout layout;
  int unit = -1;  // texture unit of its sampler u_lf<index>
};

// A light field seen from eyes that may sit on its UV plane: every ray of such an eye meets the
// UV plane at the eye, so the cameras it blends and their weights are the same for the whole
// image. The renderer works them out on the CPU for each lens sample (a table in a storage
// buffer, `binding`), and the program skips the UV intersection and reads one texture tap per
// camera with a non-zero weight — one tap, not four, for an eye on a camera. Samples whose eye
// is off the plane are marked and take the general path.
struct FastLeaf {
  int sum = -1;   // index into GeneratedProgram::sums: whose samples index the table
  int depth = 0;  // the lens variable the eye may depend on
  const ir::Node* eye = nullptr;  // the projection's eye
  // The affine ray operations between the projection and the light field, in the order they
  // apply: (transform, inverted) — `L at T` applies T^-1, `warp(L, transform(T))` applies T.
  std::vector<std::pair<const ir::Node*, bool>> chain;
  int lightfield = -1;
  int binding = 0;
};

// A ray table a lut() reads: its nodes in an RGBA32F array texture (ArrayTexture::upload_table)
// on unit `unit`, sampler u_lut<index into the bindings>. The program bakes in its frame, planes
// and resolution.
struct TableBinding {
  std::string path;  // as the scene's lut() resolves it
  const RayTable* table = nullptr;
  int unit = -1;
};

struct GeneratedProgram {
  std::string source;                  // the complete fragment shader
  std::vector<const ir::Node*> sums;   // Sum nodes; sum k reads buffer binding k, range u_lens<k>
  const ir::Node* root_sum = nullptr;  // the root, when it is a Sum: passes split its range
  std::set<std::string> operators;     // the operators compiled in
  std::vector<int> glsl_used;          // indices of the user functions the program calls
  std::vector<FastLeaf> fast_leaves;   // tables to fill before each frame
};

// Storage-buffer binding of fast leaf f's table (lens buffers take 0 .. sums - 1).
inline int fast_leaf_binding(int f) { return 16 + f; }

// Generates the fragment program of `root` (a scene's unbound render tree: params stay
// symbolic). `lightfields` is indexed like Scene::lightfields; `tables` holds every table the
// render expression's lut() warps name. Throws lf::Error at the place of a form the GPU backend
// cannot compile (a lens that depends on an enclosing sum's variable).
//
// `fast_shapes`, when given, specializes the fast leaves (in the order generate_program finds
// them): kFastOneTap where every sample's eye sits on a camera, kFastFourTaps where every eye is
// on the UV plane, kFastAny (or a missing entry) where some may be off it. A SIMD rasterizer
// runs both sides of a branch whatever the lanes take, so code that no sample needs must not be
// in the program at all.
inline constexpr int kFastAny = 0;
inline constexpr int kFastOneTap = 1;
inline constexpr int kFastFourTaps = 4;
GeneratedProgram generate_program(const Scene& scene, const ir::Node& root,
                                  const std::vector<LightFieldBinding>& lightfields,
                                  const std::vector<int>& fast_shapes = {},
                                  const std::vector<TableBinding>& tables = {});

// Replaces generated temporaries (t12, r7, ok3, …) by names numbered in order of appearance, so
// golden tests do not depend on the generator's counters.
std::string normalize_temporaries(const std::string& source);

// A float as a GLSL literal that reads back as the same 32-bit float.
std::string glsl_float(double v);

}  // namespace lf::gpu
