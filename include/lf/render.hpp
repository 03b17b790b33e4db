// Rendering a checked scene: what it needs (pruning, --explain) and the CPU reference evaluator.
//
// The CPU evaluator is the oracle every other backend is tested against, so it follows the
// definitions of the language reference (render/lang/LANGUAGE.md) literally: each output pixel of a
// `project` is one ray through the pixel's centre on the screen; a light field is sampled
// quadrilinearly (lf/lightfield.hpp); `sum` is the weighted mean of its body over the lens samples;
// every operator works on linear premultiplied RGBA in float, geometry in double. It renders tiles
// on all cores.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/raytable.hpp"
#include "lf/scene.hpp"

namespace lf {

enum class Backend {
  Gpu,  // the fragment-program renderer (OpenGL 4.5 through EGL): the default
  Cpu,  // the reference evaluator: the oracle the GPU backend is tested against
};

struct RenderOptions {
  int width = 512;  // output size in pixels
  int height = 512;
  bool quiet = false;  // no progress on the terminal
  Backend backend = Backend::Gpu;
  // GPU: the most array layers a light field's texture may use; 0 = the device's limit. Beyond
  // it, views are tiled several to a layer (the paper used 512).
  int max_layers = 0;
  // GPU: the most light field samples one draw call may take (pixels x lens samples); larger
  // frames are split into passes and tiles so that no draw runs long enough to trip a watchdog.
  long long max_samples_per_draw = 1LL << 26;
  // GPU: frames whose eyes all sit on the light field's camera plane (a refocus through cameras,
  // a disk on the camera plane, a pinhole at or between cameras) are drawn as a list of texture
  // taps, one per camera per lens sample (the direct path, render/gpu/gpu_direct.hpp); false
  // draws every frame with the general program (tests compare the two).
  bool direct_path = true;
  // GPU: the most output pixels one draw covers where the program calls GLSL functions, whose
  // cost per pixel is unknown (max_samples_per_draw bounds the rest): a GLSL body that is slow
  // but finite is then drawn in short passes, with the deadline checked between them. Tiles are
  // at least 16 x 16 pixels.
  long long max_glsl_pixels_per_pass = 1LL << 16;
  // Seconds a frame may take, start-up included for a renderer's first frame (`lfedit render
  // --timeout`); 0: no limit. The deadline is checked between passes (GPU draws, each followed
  // by glFinish) and between tiles (CPU); past it the render throws lf::Error "SCENE: render did
  // not finish within T s (pass K of N); ...".
  double timeout_seconds = 0.0;
  // Where timeout_seconds is set: called from a watchdog thread with that message when a pass is
  // still running a grace period (a quarter of the timeout, 1 to 10 s) after the deadline — a
  // GLSL body that loops without end never returns from the driver, so no check between passes
  // can run. `lfedit render` prints the message and ends the process with _exit(1); empty: no
  // watchdog (such a render hangs).
  std::function<void(const std::string& message)> on_hang;
  // GPU: render through the OpenGL context current on the calling thread (the window of
  // `lfedit view`) instead of a headless EGL context of the renderer's own. The frame is drawn
  // into the renderer's framebuffer and read back as always; the caller's framebuffer binding
  // and viewport are not kept (rebind them after draw()).
  bool window_context = false;
  // Progressive refinement and previews (`lfedit render --lens-samples N`, lfedit view while the
  // user drags): every lens of more samples than this is drawn with this many of them, spread
  // over the lens, each weighted with the samples nearest to it (the weights keep their sum);
  // the views read shrink with it. 0: every sample.
  int lens_limit = 0;
  // Throws lf::Error naming the first bad field.
  void check() const;
};

// What the scene reads, worked out from the geometry before any view is decoded.
struct LightFieldNeeds {
  int index = -1;                      // into Scene::lightfields
  std::shared_ptr<LightField> lf;      // opened (manifest only) when the render expression uses it
  bool views_read = false;             // false when only cameras() refers to it
  std::vector<int> views;              // the views any ray of the render can touch, sorted
  Channels channels = Channels::Rgba;  // Rgb for opaque light fields: alpha is never read
  // What loading those views will read from disk: the sizes of their view files or, for a packed
  // light field, the texture's bytes before its level data (header, index, DFD, key/value data)
  // and the layers holding the views (`texture_layers` of them), each read once.
  size_t file_bytes = 0;
  int texture_layers = 0;
  size_t decoded_bytes = 0;  // their texels in memory (0 for a packed light field on the GPU)
  // Whether an operator reads its alpha (over, in, composite with alpha factors, *, GLSL, …);
  // false when alpha is only carried to the output.
  bool alpha_read_by_operators = false;
  // Where the scene loads it, for errors found only when its views are read (a corrupt
  // texture's layer, a view file changed since it was opened).
  SourceLoc loc;
};

// A ray table that a lut() of the render expression reads (only those are opened).
struct RayTableNeeds {
  std::filesystem::path path;       // as the scene's lut() resolves it
  std::shared_ptr<RayTable> table;  // the header after analyze_scene, the nodes once loaded
  bool loaded = false;
  SourceLoc loc;  // of the scene's lut(), as above
};

struct SceneNeeds {
  std::vector<LightFieldNeeds> lightfields;  // one per Scene::lightfields entry
  std::vector<RayTableNeeds> tables;         // in order of first use, each path once
  std::set<std::string> operators;           // IR operators of the bound render expression
  long long lens_samples_per_pixel = 1;      // rays per pixel: lens samples x projections
  bool all_views_reason_warp = false;        // a non-rigid warp forced reading every view
  Backend backend = Backend::Gpu;            // the backend the views are read for
  // The scene's diagnostic at a place ("FILE:LINE:COLUMN: error: MESSAGE" and the marked line):
  // errors met while reading views and tables name where the scene asks for them.
  std::function<std::string(const SourceLoc&, const std::string&)> diagnostic;
  // lf::Error(diagnostic(loc, what)) where there is a diagnostic, else what is thrown as it is.
  [[noreturn]] void fail_at(const SourceLoc& loc, const Error& what) const;
};

// Light fields already in memory, by the path a scene's load() resolves to (tests, benchmarks).
using LightFieldMap = std::map<std::filesystem::path, std::shared_ptr<LightField>>;

// Binds the scene's params, opens the manifests of the light fields the render expression uses
// (no others; `in_memory` ones are taken as they are), and works out the views each one needs
// for an output of `options`' size.
SceneNeeds analyze_scene(const Scene& scene, const RenderOptions& options,
                         const LightFieldMap* in_memory = nullptr);

// Decodes exactly the views `needs` lists, and reads the nodes of the ray tables it lists.
void load_needed_views(SceneNeeds& needs, bool quiet);

// The --explain report. Before the render (`rendered` false) it gives the bytes a render would
// read from disk (SceneNeeds' file_bytes) and says that nothing was read; once the views are
// loaded and the frame rendered, the bytes each light field did read (LightField::disk_reads()).
std::string explain(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
                    bool rendered = false);

// What lfedit view shows and moves: the render expression's first projection (depth first, as
// a reader meets them) with the current params, before any camera moves it — its eye (where the
// eye is a sum's lens variable, the weighted centre of that lens), its screen as the language's
// plane(center, right, up), and its lens's sample count — and the scene's own camera (`camera
// T` with the current params; the identity where there is none). `found` is false where the
// expression has no projection (clear).
struct ProjectionView {
  bool found = false;
  Vec3 eye{0.0};
  Vec3 screen_center{0.0, 0.0, -1.0}, screen_right{1.0, 0.0, 0.0}, screen_up{0.0, 1.0, 0.0};
  bool eye_is_lens = false;    // the eye is a lens variable: `eye` is its lens's centre
  long long lens_samples = 1;  // of the sum binding the eye (1 for a pinhole)
  Mat4 camera{1.0};            // the scene's camera C
};
ProjectionView projection_view(const Scene& scene, const SceneNeeds& needs);

// Autofocus from view consistency (lfedit view's click on the image). The ray of pixel (x, y)
// of a width x height image of the first projection (from its lens's centre, through the
// cameras the scene has) is followed into each light field the projection reads through rigid
// transforms, front operand first. Along it 256 depths are tried, evenly in inverse depth from a
// tenth to a hundred times the distance between the light field's camera and ST planes; at each
// the cameras (at most 25, spread over the array) are asked for the colour they see at that
// point, over a 3x3 texel patch, and the depth where they agree best (least colour variance
// where they are opaque) wins, refined between its neighbours. The views asked are decoded for
// the probe and freed after (those that were loaded stay).
struct FocusProbe {
  bool found = false;
  Vec3 point{0.0};        // the point seen, in the first projection's frame (before any camera)
  double depth = 0.0;     // its distance from the eye along the screen's normal
  double contrast = 0.0;  // the median disagreement over the least: how clear the minimum is
  int lightfield = -1;    // the light field it was found in (index into Scene::lightfields)
  std::string why;        // where not found: what the pixel sees instead
};
FocusProbe probe_focus(const Scene& scene, const SceneNeeds& needs, int x, int y, int width,
                       int height);

// The param with a range (not hidden) that moves the first projection's screen furthest along
// the screen's normal over its range, and the value that puts the screen `depth` from the eye
// (bisection over its range); `clamped` where the range ends short of it. param -1 with `why`
// where no param moves the screen.
struct FocusSetting {
  int param = -1;
  double value = 0.0;
  bool clamped = false;
  std::string why;
};
FocusSetting focus_setting(const Scene& scene, const SceneNeeds& needs, double depth);

struct RenderStats {
  double seconds = 0.0;
  long long rays = 0;             // light field samples taken
  long long nonfinite_fixed = 0;  // pixels that were not finite and were cleared (should be 0)
  // GPU backend: start-up (context, texture upload, compile) and each frame's draw + read-back.
  double context_ms = 0.0, upload_ms = 0.0, compile_ms = 0.0;
  std::vector<double> draw_ms;
  int passes = 0;  // draw calls per frame (lens passes x output tiles)
  // GPU: texture taps per pixel of the last frame where the direct path drew it; 0 where the
  // general program did.
  long long taps_per_pixel = 0;
};

// Renders the scene's render expression on the CPU. `needs` must come from analyze_scene and
// load_needed_views for the same scene and options. GLSL bodies are reported as unsupported (an
// lf::Error at their place in the scene).
Image render_cpu(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
                 RenderStats* stats = nullptr);

// The GPU backend: one fragment program for the scene, the light fields' views in array
// textures, drawn into a float framebuffer. Construction does the start-up work (context,
// upload, glslang check, compile); draw() renders a frame with the scene's current params, so
// set_param() between draws changes the picture without recompiling.
class GpuRenderer {
 public:
  GpuRenderer(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
              RenderStats* stats = nullptr);
  ~GpuRenderer();
  GpuRenderer(const GpuRenderer&) = delete;
  GpuRenderer& operator=(const GpuRenderer&) = delete;
  Image draw(RenderStats* stats = nullptr);
  // Progressive refinement (lfedit view while the user drags): the frames after this draw each
  // sum over at most `samples` of its lens's samples, spread over the lens and weighted with
  // the samples nearest to them (detail::spread_lens); 0, the default, draws every sample.
  void set_lens_limit(int samples);
  // For --explain: the device, views and bytes uploaded per light field, operators compiled
  // in, shader length, passes.
  std::string explain() const;
  const std::string& shader_source() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Renders with options.backend (both backends give the same image up to float rounding).
Image render(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
             RenderStats* stats = nullptr);

// parse + analyze + load + render in one call (tests, the demo, benchmarks).
Image render_scene_file(const std::filesystem::path& scene_file, const RenderOptions& options,
                        const std::vector<std::string>& assignments = {},
                        RenderStats* stats = nullptr);
// The same for scene text whose loads resolve to light fields in memory.
Image render_scene_text(const std::string& text, const std::filesystem::path& file,
                        const LightFieldMap& in_memory, const RenderOptions& options,
                        RenderStats* stats = nullptr);

// The GPU lfedit renders on (renderer, OpenGL version, how it was reached, limits, memory), as
// several lines of text; or "GPU: none (why)" when no OpenGL 4.5 core context can be made.
std::string gpu_description();

}  // namespace lf
