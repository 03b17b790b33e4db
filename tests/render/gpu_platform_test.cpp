// The GPU platform layer: EGL context creation, error names and checks, texture layout
// planning, light field upload (texel addressing, gutters, formats), the float render target's
// read-back and row order, shader compilation. These need an OpenGL 4.5 core context and FAIL
// without one: CI reaches llvmpipe through Mesa's surfaceless platform.
#define GL_GLEXT_PROTOTYPES
#include <EGL/egl.h>
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <set>
#include <tuple>

#include "gpu_context.hpp"
#include "gpu_texture.hpp"
#include "lf/image.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

using gpu::ArrayTexture;
using gpu::Context;
using gpu::RenderTarget;

// `part` occurs in `text` (a string), with the text in the failure message.
#define EXPECT_CONTAINS(text, part)                   \
  do {                                                \
    const std::string lf_text_ = (text);              \
    EXPECT_NE(lf_text_.find(part), std::string::npos) \
        << "'" << (part) << "' not in: " << lf_text_; \
  } while (0)

// A context, or a test failure saying why there is none (never a skip: CI has llvmpipe).
std::unique_ptr<Context> make_context() {
  try {
    return Context::create();
  } catch (const Error& e) {
    ADD_FAILURE() << "no GPU context: " << e.what();
  }
  return nullptr;
}

#define LF_NEED_CONTEXT(name)                     \
  std::unique_ptr<Context> name = make_context(); \
  ASSERT_TRUE(name != nullptr)

// rows x cols views of w x h, every texel different, alpha from 0 (where colour is dropped) to
// 1, stored as `storage` (sRGB: 8-bit texels; linear: float).
std::shared_ptr<LightField> patterned_lightfield(int rows, int cols, int w, int h,
                                                 ColorSpace storage) {
  CaptureOptions c;
  c.rows = rows;
  c.cols = cols;
  c.width = w;
  c.height = h;
  c.spacing = 0.02;
  c.color_space = storage;
  Capture cap = render_capture(SynthScene{}, c);
  for (int v = 0; v < rows * cols; ++v) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float alpha = float((x * 7 + y * 13 + v * 5) % 11) / 10.0f;
        const Rgba straight(float(x + 1) / float(w), float(y + 1) / float(h),
                            float(v + 1) / float(rows * cols), 1.0f);
        cap.views[size_t(v)].at(x, y) = Rgba(glm::vec3(straight) * alpha, alpha);
      }
    }
  }
  cap.info.alpha = AlphaMode::Premultiplied;
  return LightField::from_views(cap.info, cap.views);
}

std::vector<int> all_views(const LightField& lf) {
  std::vector<int> v(size_t(lf.info().view_count()));
  for (size_t i = 0; i < v.size(); ++i) v[i] = int(i);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Context

TEST(GpuContext, CreatesOpenGL45CoreAndDescribesTheDevice) {
  LF_NEED_CONTEXT(context);
  const gpu::DeviceInfo& info = context->info();
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_GE(major * 10 + minor, 45);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
  EXPECT_CONTAINS(info.version, "4.");
  EXPECT_FALSE(info.renderer.empty());
  EXPECT_FALSE(info.vendor.empty());
  EXPECT_CONTAINS(info.glsl_version, "4.");
  // OpenGL 4.5's minimum limits; llvmpipe gives exactly 2048 layers.
  EXPECT_GE(info.max_array_layers, 2048);
  EXPECT_GE(info.max_texture_size, 16384);
  EXPECT_GE(info.max_3d_texture_size, 2048);
  EXPECT_TRUE(info.platform == "EGL device (EGL_EXT_platform_device)" ||
              info.platform == "Mesa surfaceless (EGL_MESA_platform_surfaceless)" ||
              info.platform == "EGL default display")
      << info.platform;
  // CI's GPU is llvmpipe; whatever the renderer, the software flag must say what it is.
  const bool llvmpipe = info.renderer.find("llvmpipe") != std::string::npos;
  if (llvmpipe) {
    EXPECT_TRUE(info.software);
  }
  if (info.software) {
    EXPECT_TRUE(llvmpipe || info.renderer.find("softpipe") != std::string::npos ||
                info.renderer.find("swrast") != std::string::npos)
        << info.renderer;
  }
  EXPECT_GE(info.memory_bytes, 0);
  EXPECT_GE(info.free_bytes, 0);
  const std::string text = info.describe();
  EXPECT_CONTAINS(text, info.renderer);
  EXPECT_CONTAINS(text, info.platform);
  EXPECT_CONTAINS(text, std::to_string(info.max_array_layers) + " array layers");
  EXPECT_EQ(Context::current(), context.get());
  EXPECT_EQ(gpu_description(), text);  // describes the current context, makes none
  EXPECT_EQ(Context::current(), context.get());
}

TEST(GpuContext, TwoContextsShareADisplayWithoutTerminatingIt) {
  LF_NEED_CONTEXT(first);
  {
    LF_NEED_CONTEXT(second);
    EXPECT_EQ(Context::current(), second.get());
  }
  EXPECT_EQ(Context::current(), nullptr);
  first->make_current();
  EXPECT_EQ(Context::current(), first.get());
  // The display is still initialized: the first context draws.
  RenderTarget target(2, 2);
  target.bind();
  glClearColor(0.5f, 0.25f, 0.125f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  gpu::check_gl("clearing in the first context");
  EXPECT_EQ(target.read().at(1, 1), Rgba(0.5f, 0.25f, 0.125f, 1.0f));
}

TEST(GpuContext, ForcedPlatformIsHonouredOrRefusedByName) {
  // Each forced kind either reaches that platform (and says so) or fails naming the variable
  // and the platform it tried. Were the variable ignored, all three would reach the same
  // platform; here (surfaceless Mesa, no display) the default display fails outright.
  struct Kind {
    const char* name;
    const char* platform;  // DeviceInfo::platform when reached
    const char* attempt;   // how the error names the attempt
  };
  const Kind kinds[] = {
      {"device", "EGL device (EGL_EXT_platform_device)", "EGL device"},
      {"surfaceless", "Mesa surfaceless (EGL_MESA_platform_surfaceless)", "Mesa surfaceless"},
      {"default", "EGL default display", "EGL default display"}};
  std::set<std::string> outcomes;
  for (const Kind& k : kinds) {
    ScopedEnv env("LFEDIT_EGL_PLATFORM", k.name);
    try {
      auto context = Context::create();
      EXPECT_EQ(context->info().platform, k.platform);
      EXPECT_CONTAINS(context->info().describe(), k.platform);
      outcomes.insert(context->info().platform);
    } catch (const Error& e) {
      EXPECT_CONTAINS(e.what(), std::string("(LFEDIT_EGL_PLATFORM=") + k.name + ")");
      EXPECT_CONTAINS(e.what(), k.attempt);
      outcomes.insert(std::string("error: ") + k.name);
    }
  }
  EXPECT_GE(outcomes.size(), 2u) << "every forced platform gave the same result";
  // The program's description follows the variable too.
  const CommandResult surfaceless = run_lfedit("info --gpu");
  EXPECT_EQ(surfaceless.exit_code, 0) << surfaceless.output;
  {
    ScopedEnv env("LFEDIT_EGL_PLATFORM", "surfaceless");
    const CommandResult r = run_lfedit("info --gpu");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_CONTAINS(r.output, "reached via:  Mesa surfaceless (EGL_MESA_platform_surfaceless)");
  }
  {
    ScopedEnv env("LFEDIT_EGL_PLATFORM", "default");
    const CommandResult r = run_lfedit("info --gpu");
    if (r.exit_code == 0) {
      EXPECT_CONTAINS(r.output, "reached via:  EGL default display");
    } else {
      EXPECT_CONTAINS(r.output, "(LFEDIT_EGL_PLATFORM=default): EGL default display");
    }
  }
  ScopedEnv env("LFEDIT_EGL_PLATFORM", "wayland");
  EXPECT_CONTAINS(error_of([] { Context::create(); }),
                  "LFEDIT_EGL_PLATFORM is 'wayland'; expected device, surfaceless or "
                  "default");
}

TEST(GpuContext, ErrorNames) {
  EXPECT_EQ(gpu::egl_error_name(EGL_SUCCESS), "EGL_SUCCESS");
  EXPECT_EQ(gpu::egl_error_name(EGL_BAD_MATCH), "EGL_BAD_MATCH");
  EXPECT_EQ(gpu::egl_error_name(EGL_NOT_INITIALIZED), "EGL_NOT_INITIALIZED");
  EXPECT_EQ(gpu::egl_error_name(EGL_BAD_ATTRIBUTE), "EGL_BAD_ATTRIBUTE");
  EXPECT_EQ(gpu::egl_error_name(0x322B), "EGL_BAD_DEVICE_EXT");
  EXPECT_EQ(gpu::egl_error_name(0x1234), "EGL error 0x1234");
  EXPECT_EQ(gpu::gl_error_name(GL_NO_ERROR), "GL_NO_ERROR");
  EXPECT_EQ(gpu::gl_error_name(GL_INVALID_ENUM), "GL_INVALID_ENUM");
  EXPECT_EQ(gpu::gl_error_name(GL_INVALID_VALUE), "GL_INVALID_VALUE");
  EXPECT_EQ(gpu::gl_error_name(GL_INVALID_OPERATION), "GL_INVALID_OPERATION");
  EXPECT_EQ(gpu::gl_error_name(GL_OUT_OF_MEMORY), "GL_OUT_OF_MEMORY");
  EXPECT_EQ(gpu::gl_error_name(GL_INVALID_FRAMEBUFFER_OPERATION),
            "GL_INVALID_FRAMEBUFFER_OPERATION");
  EXPECT_EQ(gpu::gl_error_name(0xBEEF), "GL error 0xBEEF");
  EXPECT_EQ(gpu::describe_bytes(512), "512 B");
  EXPECT_EQ(gpu::describe_bytes(3 << 20), "3.0 MiB");
  EXPECT_EQ(gpu::describe_bytes(3LL << 30), "3.0 GiB");
}

TEST(GpuContext, CheckGlThrowsAfterABadCallAndDrainsTheErrors) {
  LF_NEED_CONTEXT(context);
  gpu::check_gl("nothing");  // a fresh context has no error
  glEnable(0xFFFF);          // not a capability
  try {
    gpu::check_gl("a deliberately bad glEnable");
    ADD_FAILURE() << "check_gl did not throw";
  } catch (const InternalError& e) {
    EXPECT_CONTAINS(e.what(), "GL_INVALID_ENUM after a deliberately bad glEnable");
  }
  EXPECT_NO_THROW(gpu::check_gl("nothing more"));

  // A name glGenTextures never gave cannot be bound in a core profile.
  glBindTexture(GL_TEXTURE_2D_ARRAY, 12345678);
  try {
    gpu::check_gl("binding an unknown texture");
    ADD_FAILURE() << "check_gl did not throw";
  } catch (const InternalError& e) {
    EXPECT_CONTAINS(e.what(), "GL_INVALID_OPERATION after binding an unknown texture");
  }
  EXPECT_NO_THROW(gpu::check_gl("nothing more"));
}

TEST(GpuContext, DebugCallbackCollectsHighSeverityMessages) {
  LF_NEED_CONTEXT(context);
  EXPECT_EQ(gpu::take_debug_log(), "");
  glEnable(0xFFFF);
  // Drivers report GL errors through KHR_debug at high severity (Mesa does, synchronously).
  const std::string log = gpu::take_debug_log();
  EXPECT_FALSE(log.empty());
  EXPECT_EQ(gpu::take_debug_log(), "");  // taken
  EXPECT_THROW(gpu::check_gl("a deliberately bad glEnable"), InternalError);
}

// ---------------------------------------------------------------------------------------------
// Shaders and the render target

const char* kRowShader = R"(#version 450 core
layout(location = 0) out vec4 colour;
void main() { colour = vec4(gl_FragCoord.y, gl_FragCoord.x, 0.25, 1.0); }
)";

TEST(GpuShaders, CompileProgramReportsTheDriverLog) {
  LF_NEED_CONTEXT(context);
  std::string log = "stale";
  const unsigned good = gpu::compile_program(gpu::fullscreen_vertex_shader(), kRowShader, &log);
  EXPECT_NE(good, 0u) << log;
  glDeleteProgram(good);

  const unsigned bad = gpu::compile_program(
      gpu::fullscreen_vertex_shader(),
      "#version 450 core\nout vec4 c;\nvoid main() { c = undeclared_name; }\n", &log);
  EXPECT_EQ(bad, 0u);
  EXPECT_CONTAINS(log, "fragment shader");
  EXPECT_CONTAINS(log, "undeclared_name");
  EXPECT_EQ(gpu::compile_program("#version 450 core\nvoid main() { oops }\n", kRowShader, nullptr),
            0u);
  gpu::check_gl("after failed compilations");  // a failed compile is not a GL error
}

TEST(GpuRenderTarget, ReadsBackAClearExactlyTopRowFirst) {
  LF_NEED_CONTEXT(context);
  RenderTarget target(5, 3);
  target.bind();
  glClearColor(0.1f, 0.2f, 0.3f, 0.4f);
  glClear(GL_COLOR_BUFFER_BIT);
  Image cleared = target.read();
  ASSERT_EQ(cleared.width, 5);
  ASSERT_EQ(cleared.height, 3);
  for (const Rgba& p : cleared.pixels) EXPECT_EQ(p, Rgba(0.1f, 0.2f, 0.3f, 0.4f));
  target.clear();
  for (const Rgba& p : target.read().pixels) EXPECT_EQ(p, Rgba(0.0f));

  // Image row 0 is the top: the highest gl_FragCoord.y. The full-screen triangle covers every
  // pixel exactly once.
  std::string log;
  const unsigned program = gpu::compile_program(gpu::fullscreen_vertex_shader(), kRowShader, &log);
  ASSERT_NE(program, 0u) << log;
  glUseProgram(program);
  gpu::draw_fullscreen();
  gpu::check_gl("drawing gl_FragCoord");
  const Image rows = target.read();
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      EXPECT_EQ(rows.at(x, y), Rgba(float(3 - y) - 0.5f, float(x) + 0.5f, 0.25f, 1.0f))
          << "pixel " << x << "," << y;
    }
  }
  glDeleteProgram(program);
}

TEST(GpuRenderTarget, RefusesSizesBeyondTheLimitsByName) {
  LF_NEED_CONTEXT(context);
  const std::string big = error_of([] { RenderTarget(1 << 20, 4); });
  EXPECT_CONTAINS(big, "render size 1048576x4");
  EXPECT_CONTAINS(big, "GL_MAX_VIEWPORT_DIMS");
  EXPECT_CONTAINS(big, "GL_MAX_RENDERBUFFER_SIZE");
  EXPECT_CONTAINS(error_of([] { RenderTarget(0, 4); }), "must be positive");
  RenderTarget moved(4, 4);
  RenderTarget into = std::move(moved);
  EXPECT_NE(into.framebuffer(), 0u);
  EXPECT_EQ(moved.framebuffer(), 0u);  // NOLINT(bugprone-use-after-move): moved-from is empty
}

// ---------------------------------------------------------------------------------------------
// Layout planning (no GPU)

TEST(GpuLayout, OneViewPerLayerWhileTheyFit) {
  const TextureLayout L = gpu::plan_layout("lf", 64, 32, 9, {0, 2, 3, 8}, 4, 16384);
  EXPECT_EQ(L.layers, 4);
  EXPECT_EQ(L.tiles_x, 1);
  EXPECT_EQ(L.tiles_y, 1);
  EXPECT_EQ(L.gutter, 0);
  EXPECT_EQ(L.layer_width, 64);
  EXPECT_EQ(L.layer_height, 32);
  EXPECT_EQ(L.slot_of_view, (std::vector<int>{0, -1, 1, 2, -1, -1, -1, -1, 3}));
  EXPECT_EQ(L.bytes(), 4LL * 64 * 32 * 4);
}

// Checks what every layout promises: distinct slots, tiles inside their layer, limits kept.
void expect_valid_layout(const TextureLayout& L, const std::vector<int>& views, int max_layers,
                         int max_texture_size, int gutter) {
  EXPECT_LE(L.layers, max_layers);
  EXPECT_LE(L.layer_width, max_texture_size);
  EXPECT_LE(L.layer_height, max_texture_size);
  EXPECT_EQ(L.tile_width, L.view_width + 2 * L.gutter);
  EXPECT_EQ(L.tile_height, L.view_height + 2 * L.gutter);
  EXPECT_EQ(L.layer_width, L.tiles_x * L.tile_width);
  EXPECT_EQ(L.layer_height, L.tiles_y * L.tile_height);
  if (L.slots_per_layer() > 1) {
    EXPECT_EQ(L.gutter, gutter);
  }
  std::set<std::tuple<int, int, int>> places;
  int placed = 0;
  for (size_t v = 0; v < L.slot_of_view.size(); ++v) {
    const int s = L.slot_of_view[v];
    const bool wanted = std::find(views.begin(), views.end(), int(v)) != views.end();
    EXPECT_EQ(s >= 0, wanted) << "view " << v;
    if (s < 0) continue;
    ++placed;
    const TextureAddress a = address_of_slot(L, s);
    EXPECT_LT(a.layer, L.layers);
    EXPECT_LT(a.tile_x, L.tiles_x);
    EXPECT_LT(a.tile_y, L.tiles_y);
    EXPECT_TRUE(places.insert({a.layer, a.tile_x, a.tile_y}).second)
        << "two views share slot " << s;
  }
  EXPECT_EQ(placed, int(views.size()));
  // No layer is wholly unused.
  EXPECT_LT((L.layers - 1) * L.slots_per_layer(), int(views.size()));
}

TEST(GpuLayout, TilesWhenViewsOutnumberLayers) {
  std::vector<int> views(25);
  for (int i = 0; i < 25; ++i) views[size_t(i)] = i;
  const TextureLayout L = gpu::plan_layout("lf", 64, 64, 25, views, 4, 1024);
  expect_valid_layout(L, views, 4, 1024, 2);
  // 25 views in at most 4 layers need 7 tiles a layer; 3x3 is the squarest grid holding them.
  EXPECT_EQ(L.tiles_x, 3);
  EXPECT_EQ(L.tiles_y, 3);
  EXPECT_EQ(L.layers, 3);
  EXPECT_EQ(L.tile_width, 68);
  EXPECT_EQ(L.layer_width, 204);
}

TEST(GpuLayout, EveryLayoutKeepsItsPromisesOrIsImpossible) {
  // Small limits so that both outcomes occur; wide views to exercise unequal tile sides.
  for (int n : {1, 2, 5, 9, 17, 40}) {
    for (int max_layers : {1, 2, 3, 8}) {
      for (int max_size : {20, 45, 100, 300}) {
        for (const auto& size : {std::pair{8, 8}, std::pair{30, 6}, std::pair{5, 17}}) {
          const int w = size.first, h = size.second;  // not a binding: a lambda uses them
          std::vector<int> views;
          for (int i = 0; i < n; ++i) views.push_back(2 * i);  // every other view of 2n
          const int fit = (max_size / (w + 4)) * (max_size / (h + 4));
          const bool one_per_layer = n <= max_layers && w <= max_size && h <= max_size;
          const bool possible = one_per_layer || (long long)fit * max_layers >= n;
          SCOPED_TRACE(::testing::Message() << n << " views of " << w << "x" << h << ", "
                                            << max_layers << " layers of " << max_size);
          if (possible) {
            expect_valid_layout(gpu::plan_layout("lf", w, h, 2 * n, views, max_layers, max_size),
                                views, max_layers, max_size, 2);
          } else {
            EXPECT_CONTAINS(
                error_of([&] { gpu::plan_layout("lf", w, h, 2 * n, views, max_layers, max_size); }),
                "light field 'lf'");
          }
        }
      }
    }
  }
}

// What gpu::plan_layout produced before it and pack's planner were merged into
// lf::plan_texture_layout (recorded from the code of commit bf0d4d1): unaligned tiles of the view
// and a gutter of 2, one view per layer while they fit.
TEST(GpuLayout, LayoutsAreThoseOfBefore) {
  struct Known {
    int w, h, n, max_layers, max_size;
    int layers, tiles_x, tiles_y, tile_w, tile_h, gutter, layer_w, layer_h;
  };
  const Known known[] = {
      {512, 512, 81, 2048, 16384, 55, 1, 1, 512, 512, 0, 512, 512},
      {512, 512, 81, 16, 16384, 14, 2, 2, 516, 516, 2, 1032, 1032},
      {64, 64, 1024, 512, 16384, 342, 1, 2, 68, 68, 2, 68, 136},
      {30, 6, 40, 3, 300, 3, 2, 5, 34, 10, 2, 68, 50},
      {5, 17, 40, 2, 300, 2, 7, 2, 9, 21, 2, 63, 42},
      {13, 7, 100, 8, 4096, 8, 3, 3, 17, 11, 2, 51, 33},
      {96, 96, 81, 9, 16384, 7, 3, 3, 100, 100, 2, 300, 300},
      {6, 5, 25, 4, 16384, 3, 2, 3, 10, 9, 2, 20, 27},
      {33, 33, 289, 4, 2048, 4, 7, 7, 37, 37, 2, 259, 259},
      {7, 9, 17, 3, 1000, 3, 2, 2, 11, 13, 2, 22, 26},
      {13, 7, 5, 8, 4096, 4, 1, 1, 13, 7, 0, 13, 7},
      {30, 6, 9, 9, 300, 7, 1, 1, 30, 6, 0, 30, 6},
  };
  for (const Known& k : known) {
    SCOPED_TRACE(::testing::Message() << k.n << " views of " << k.w << "x" << k.h << ", "
                                      << k.max_layers << " layers of " << k.max_size);
    std::vector<int> views;  // two of every three views
    for (int i = 0; i < k.n; i += 1 + (i % 3 == 2)) views.push_back(i);
    const TextureLayout L = gpu::plan_layout("lf", k.w, k.h, k.n, views, k.max_layers, k.max_size);
    EXPECT_EQ(std::tuple(L.layers, L.tiles_x, L.tiles_y, L.tile_width, L.tile_height, L.gutter,
                         L.layer_width, L.layer_height),
              std::tuple(k.layers, k.tiles_x, k.tiles_y, k.tile_w, k.tile_h, k.gutter, k.layer_w,
                         k.layer_h));
    EXPECT_EQ(L.format, TextureFormat::Rgba8Srgb);
  }
}

TEST(GpuLayout, ImpossibleLayoutNamesTheLightFieldAndTheSizes) {
  std::vector<int> views(25);
  for (int i = 0; i < 25; ++i) views[size_t(i)] = i;
  const std::string e = error_of([&] { gpu::plan_layout("cotton", 512, 512, 25, views, 4, 1024); });
  EXPECT_CONTAINS(e, "light field 'cotton': 25 views of 512x512 need 25 layers");
  EXPECT_CONTAINS(e, "7 tiles of 516x516 (gutter 2)");
  EXPECT_CONTAINS(e, "the GPU allows 4 layers of at most 1024x1024 texels");
  EXPECT_CONTAINS(e, "which hold 1 such tile each");
  EXPECT_CONTAINS(error_of([] { gpu::plan_layout("big", 4096, 16, 1, {0}, 8, 2048); }),
                  "no such tile");
}

// ---------------------------------------------------------------------------------------------
// Upload

// Reads a whole array texture back as stored (glGetTextureImage does not decode sRGB).
template <typename T>
std::vector<T> texture_contents(const ArrayTexture& texture) {
  const TextureLayout& L = texture.layout();
  std::vector<T> out(size_t(L.layers) * L.layer_width * L.layer_height * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(texture.id(), 0, GL_RGBA,
                    sizeof(T) == 1   ? GL_UNSIGNED_BYTE
                    : sizeof(T) == 2 ? GL_UNSIGNED_SHORT
                                     : GL_FLOAT,
                    GLsizei(out.size() * sizeof(T)), out.data());
  gpu::check_gl("reading a texture back");
  return out;
}

// Every tile's interior is its view's texels, rows top first; every gutter texel is the
// nearest edge texel; unused tiles are zero.
template <typename T>
void expect_tiles_hold_views(const LightField& lf, const ArrayTexture& texture,
                             const std::vector<T>& stored) {
  const TextureLayout& L = texture.layout();
  const int w = L.view_width, h = L.view_height, g = L.gutter;
  std::vector<int> view_of_slot(size_t(L.layers * L.slots_per_layer()), -1);
  for (size_t v = 0; v < L.slot_of_view.size(); ++v) {
    if (L.slot_of_view[v] >= 0) view_of_slot[size_t(L.slot_of_view[v])] = int(v);
  }
  int mismatches = 0;
  for (size_t s = 0; s < view_of_slot.size(); ++s) {
    const int slot = int(s), v = view_of_slot[s];
    const TextureAddress a = address_of_slot(L, slot);
    const int layer = a.layer, x0 = a.tile.x, y0 = a.tile.y;
    const ViewTexels* texels = v >= 0 ? &lf.view_texels(v) : nullptr;
    for (int ty = 0; ty < L.tile_height; ++ty) {
      for (int tx = 0; tx < L.tile_width; ++tx) {
        const size_t at =
            ((size_t(layer) * L.layer_height + size_t(y0 + ty)) * L.layer_width + size_t(x0 + tx)) *
            4;
        const int x = std::clamp(tx - g, 0, w - 1), y = std::clamp(ty - g, 0, h - 1);
        for (int c = 0; c < 4; ++c) {
          T want = T(0);
          if (texels) {
            const size_t src = (size_t(y) * w + size_t(x)) * 4 + size_t(c);
            if constexpr (sizeof(T) == 1) {
              want = texels->srgb8[src];
            } else if constexpr (sizeof(T) == 2) {
              // RGBA16: colour decoded from sRGB, alpha widened (code * 257).
              const uint8_t code = texels->srgb8[src];
              want = c == 3 ? T(code * 257)
                            : T(std::lround(double(srgb8_to_linear_table()[code]) * 65535.0));
            } else {
              want = texels->linear[src];
            }
          }
          if (stored[at + size_t(c)] != want && ++mismatches <= 5) {
            ADD_FAILURE() << "slot " << slot << " (view " << v << ") tile texel " << tx << "," << ty
                          << " channel " << c << ": " << double(stored[at + size_t(c)])
                          << " instead of " << double(want);
          }
        }
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(GpuTexture, TiledSrgbUploadRoundTripsWithEdgeGutters) {
  LF_NEED_CONTEXT(context);
  // 5x5 views of 6x5 (not square, so that x and y cannot be swapped unseen) in at most 4 layers.
  auto lf = patterned_lightfield(5, 5, 6, 5, ColorSpace::Srgb);
  const TextureLayout layout =
      gpu::plan_layout("pattern", 6, 5, 25, all_views(*lf), 4, context->info().max_texture_size, 2);
  ASSERT_GT(layout.slots_per_layer(), 1);
  gpu::DeviceInfo hardware = context->info();
  hardware.software = false;  // a hardware GPU keeps sRGB8 (the next test: a software one)
  ArrayTexture texture = ArrayTexture::upload("pattern", *lf, layout, hardware);
  EXPECT_EQ(texture.internal_format(), unsigned(GL_SRGB8_ALPHA8));
  EXPECT_EQ(texture.bytes(), layout.bytes());
  EXPECT_EQ(texture.bytes_uploaded(), 25LL * 10 * 9 * 4);
  GLint filter = 0, wrap = 0, layers = 0;
  glGetTextureParameteriv(texture.id(), GL_TEXTURE_MIN_FILTER, &filter);
  glGetTextureParameteriv(texture.id(), GL_TEXTURE_WRAP_S, &wrap);
  glGetTextureLevelParameteriv(texture.id(), 0, GL_TEXTURE_DEPTH, &layers);
  EXPECT_EQ(filter, GL_LINEAR);
  EXPECT_EQ(wrap, GL_CLAMP_TO_EDGE);
  EXPECT_EQ(layers, layout.layers);
  expect_tiles_hold_views(*lf, texture, texture_contents<uint8_t>(texture));
}

TEST(GpuTexture, SoftwareRasterizerGetsSrgbViewsDecodedToSixteenBits) {
  LF_NEED_CONTEXT(context);
  auto lf = patterned_lightfield(5, 5, 6, 5, ColorSpace::Srgb);
  const TextureLayout layout =
      gpu::plan_layout("pattern", 6, 5, 25, all_views(*lf), 4, context->info().max_texture_size, 2);
  gpu::DeviceInfo software = context->info();
  software.software = true;
  ArrayTexture texture = ArrayTexture::upload("pattern", *lf, layout, software);
  EXPECT_EQ(texture.internal_format(), unsigned(GL_RGBA16));
  EXPECT_EQ(texture.layout().format, TextureFormat::Rgba16);
  EXPECT_EQ(texture.bytes(), 2 * layout.bytes());
  EXPECT_EQ(texture.bytes_uploaded(), 25LL * 10 * 9 * 8);
  expect_tiles_hold_views(*lf, texture, texture_contents<uint16_t>(texture));
  // Where the 16-bit texture would take more than half the memory available, sRGB8 it is.
  const ArrayTexture narrow = [&] {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", std::to_string(layout.bytes() * 3));
    return ArrayTexture::upload("pattern", *lf, layout, software);
  }();
  EXPECT_EQ(narrow.internal_format(), unsigned(GL_SRGB8_ALPHA8));
  EXPECT_EQ(narrow.bytes(), layout.bytes());
  expect_tiles_hold_views(*lf, narrow, texture_contents<uint8_t>(narrow));
}

TEST(GpuTexture, FloatViewsOneLayerEachRoundTripExactly) {
  LF_NEED_CONTEXT(context);
  auto lf = patterned_lightfield(2, 3, 7, 4, ColorSpace::Linear);
  const TextureLayout layout = gpu::plan_layout_for("float", *lf, {1, 2, 5}, context->info());
  EXPECT_EQ(layout.layers, 3);
  EXPECT_EQ(layout.format, TextureFormat::Rgba32F);
  EXPECT_EQ(block_bytes(layout.format), 16);
  ArrayTexture texture = ArrayTexture::upload("float", *lf, layout, context->info());
  EXPECT_EQ(texture.internal_format(), unsigned(GL_RGBA32F));
  EXPECT_EQ(texture.bytes(), 3LL * 7 * 4 * 16);
  expect_tiles_hold_views(*lf, texture, texture_contents<float>(texture));
  ArrayTexture moved = std::move(texture);
  EXPECT_NE(moved.id(), 0u);
  EXPECT_EQ(texture.id(), 0u);  // NOLINT(bugprone-use-after-move): moved-from is empty
}

// The addressing the GLSL generator uses (gpu_texture.hpp's header comment), through hardware
// filtering: texel centres read one texel, a view's edges and corners read the edge texel (the
// gutter holds a copy), and a point between texels blends them as LightField::sample_view does.
TEST(GpuTexture, ShaderSamplesMatchTheCpuLightField) {
  LF_NEED_CONTEXT(context);
  auto lf = patterned_lightfield(3, 3, 6, 5, ColorSpace::Srgb);
  const TextureLayout L =
      gpu::plan_layout("pattern", 6, 5, 9, all_views(*lf), 2, context->info().max_texture_size);
  ASSERT_EQ(L.slots_per_layer(), 6);  // 9 views in 2 layers: 3x2 tiles
  ArrayTexture texture = ArrayTexture::upload("pattern", *lf, L, context->info());

  // Points (a, b) on the ST plane per view; one fragment per (point, view).
  const std::vector<glm::vec2> points = {
      {0.5f / 6, 1 - 0.5f / 5},
      {3.5f / 6, 1 - 2.5f / 5},  // texel centres
      {0.0f, 1.0f},
      {1.0f, 0.0f},  // corners: top-left, bottom-right
      {0.0f, 0.3f},
      {1.0f, 0.7f},  // left and right edges
      {0.4f, 1.0f},
      {0.6f, 0.0f},              // top and bottom edges
      {2.0f / 6, 1 - 2.0f / 5},  // halfway between four texels
  };
  const char* fragment = R"(#version 450 core
layout(binding = 0) uniform sampler2DArray field;
uniform vec2 points[9];
uniform ivec3 tiles;        // tiles_x, tiles_y, gutter
uniform ivec2 view_size, tile_size, layer_size;
layout(location = 0) out vec4 colour;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);   // x: point, y: slot
  vec2 ab = points[p.x];
  int slot = p.y;
  int per_layer = tiles.x * tiles.y;
  ivec2 tile = ivec2(slot % tiles.x, (slot / tiles.x) % tiles.y);
  vec2 texel = vec2(tile * tile_size + tiles.z) + vec2(ab.x, 1.0 - ab.y) * vec2(view_size);
  colour = textureLod(field, vec3(texel / vec2(layer_size), float(slot / per_layer)), 0.0);
}
)";
  std::string log;
  const unsigned program = gpu::compile_program(gpu::fullscreen_vertex_shader(), fragment, &log);
  ASSERT_NE(program, 0u) << log;
  glUseProgram(program);
  glProgramUniform2fv(program, glGetUniformLocation(program, "points"), GLsizei(points.size()),
                      &points[0].x);
  glProgramUniform3i(program, glGetUniformLocation(program, "tiles"), L.tiles_x, L.tiles_y,
                     L.gutter);
  glProgramUniform2i(program, glGetUniformLocation(program, "view_size"), L.view_width,
                     L.view_height);
  glProgramUniform2i(program, glGetUniformLocation(program, "tile_size"), L.tile_width,
                     L.tile_height);
  glProgramUniform2i(program, glGetUniformLocation(program, "layer_size"), L.layer_width,
                     L.layer_height);
  glBindTextureUnit(0, texture.id());
  RenderTarget target(int(points.size()), 9);
  target.bind();
  target.clear();
  gpu::draw_fullscreen();
  gpu::check_gl("sampling the light field texture");
  const Image got = target.read();
  glDeleteProgram(program);

  for (int v = 0; v < 9; ++v) {
    const int row = 9 - 1 - L.slot_of_view[size_t(v)];  // image rows are top first
    for (size_t i = 0; i < points.size(); ++i) {
      const Rgba want = lf->sample_view(v, points[i].x, points[i].y);
      const Rgba have = got.at(int(i), row);
      // llvmpipe decodes sRGB texels with errors up to about 1.2e-3 in linear colour (alpha is
      // exact); hardware filter weights differ from the CPU's in the last bits.
      for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(have[c], want[c], 2e-3f) << "view " << v << " point " << i << " channel " << c;
      }
    }
  }
}

TEST(GpuTexture, RefusesATextureLargerThanTheGpuMemory) {
  LF_NEED_CONTEXT(context);
  auto lf = patterned_lightfield(2, 2, 8, 8, ColorSpace::Srgb);
  const TextureLayout layout = gpu::plan_layout_for("huge", *lf, all_views(*lf), context->info());
  gpu::DeviceInfo small = context->info();
  small.software = false;   // 8-bit texels (a software rasterizer's are twice the size)
  small.free_bytes = 1000;  // the texture needs 4 * 8 * 8 * 4 = 1024
  if (gpu::query_free_bytes() > 0) GTEST_SKIP() << "the driver reports live free memory";
  const std::string e = error_of([&] { ArrayTexture::upload("huge", *lf, layout, small); });
  EXPECT_CONTAINS(e, "light field 'huge'");
  EXPECT_CONTAINS(e, "needs 1.0 KiB but the GPU has 1000 B free");
  small.free_bytes = 0;
  small.memory_bytes = 1023;
  EXPECT_CONTAINS(error_of([&] { ArrayTexture::upload("huge", *lf, layout, small); }),
                  "the GPU has 1023 B in all");
  gpu::check_gl("after refused uploads");  // refused before any GL call
}

}  // namespace
}  // namespace lf::test
