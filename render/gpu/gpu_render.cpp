// The GPU backend: start-up (context, textures, program) and drawing a frame.
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "field_program.hpp"
#include "glsl_check.hpp"
#include "glsl_gen.hpp"
#include "gpu_context.hpp"
#include "gpu_direct.hpp"
#include "gpu_texture.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "render_deadline.hpp"

namespace lf {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The program's text with line numbers, for an internal error in generated code.
std::string numbered(const std::string& source) {
  std::ostringstream s;
  std::istringstream in(source);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) s << std::setw(5) << ++n << "  " << line << "\n";
  return s.str();
}

// Blending and the scissor test are on while a frame's passes draw; off again however the frame
// ends (a timeout throws between passes), so the next frame's clear covers the whole target.
struct PassState {
  PassState() {
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE);
    glEnable(GL_SCISSOR_TEST);
  }
  ~PassState() {
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
  }
  PassState(const PassState&) = delete;
  PassState& operator=(const PassState&) = delete;
};

constexpr const char* kGlslHint = "a GLSL body may loop without end";
constexpr const char* kLongerHint = "a longer timeout (0: none) lets it finish";

}  // namespace

struct GpuRenderer::Impl {
  const Scene* scene = nullptr;
  const SceneNeeds* needs = nullptr;
  RenderOptions options;
  std::unique_ptr<gpu::Context> context;
  std::vector<gpu::LightFieldBinding> bindings;
  std::vector<gpu::ArrayTexture> textures;
  std::vector<gpu::TableBinding> table_bindings;  // one per needs->tables entry
  std::vector<gpu::ArrayTexture> table_textures;
  gpu::GeneratedProgram program;
  unsigned gl_program = 0;
  std::vector<unsigned> lens_buffers;
  std::vector<int> lens_sizes;
  std::vector<std::vector<detail::LensSample>> lens_samples;
  std::vector<unsigned> fast_buffers;
  std::vector<std::vector<int32_t>> fast_tables;
  std::vector<int> shapes;  // of the compiled program's fast leaves
  std::map<std::vector<int>, unsigned> program_cache;
  std::unique_ptr<gpu::RenderTarget> target;
  long long bytes_uploaded = 0;
  int passes = 0;
  // The direct path (gpu_direct.hpp): its plan when the render expression has its shape, its two
  // programs (affine, projective; compiled when first needed) and the uniform buffer of taps.
  std::optional<gpu::DirectPlan> direct;
  std::map<std::string, unsigned> direct_programs;  // by source; the last frames' chunks
  std::vector<unsigned> direct_frame_programs;      // the current frame's chunks, in order
  int direct_texture = -1;         // index into textures of the light field it reads
  long long direct_taps_last = 0;  // taps per pixel of the last direct frame (0: general)
  // The frame's time limit (RenderOptions::timeout_seconds): the first frame's clock starts with
  // the renderer, each later frame's with its draw().
  std::unique_ptr<detail::RenderDeadline> deadline;
  int frames = 0;
  int lens_limit = 0;  // set_lens_limit

  ~Impl() {
    if (!context) return;
    context->make_current();
    for (const auto& [key, p] : program_cache) glDeleteProgram(p);
    for (const auto& [key, p] : direct_programs) glDeleteProgram(p);
    if (!lens_buffers.empty()) glDeleteBuffers(GLsizei(lens_buffers.size()), lens_buffers.data());
    if (!fast_buffers.empty()) glDeleteBuffers(GLsizei(fast_buffers.size()), fast_buffers.data());
    target.reset();
    textures.clear();
    table_textures.clear();
  }

  void start(RenderStats* stats) {
    auto t0 = Clock::now();
    context = options.window_context ? gpu::Context::adopt_current("window (GLFW)")
                                     : gpu::Context::create();
    if (stats) stats->context_ms = ms_since(t0);
    // The framebuffer first: a size beyond the GPU's limits or its free memory is said before
    // any texture is uploaded (draw() keeps this target while the size stays).
    if (options.width > 0 && options.height > 0)
      target = std::make_unique<gpu::RenderTarget>(options.width, options.height);

    // Textures: the views pruning kept, one array texture per light field sampled.
    t0 = Clock::now();
    bindings.resize(scene->lightfields.size());
    int unit = 0;
    for (size_t i = 0; i < needs->lightfields.size(); ++i) {
      const auto& need = needs->lightfields[i];
      if (need.lf) bindings[i].info = &need.lf->info();
      if (!need.lf || !need.views_read || need.views.empty()) continue;
      std::string name = scene->lightfields[i].name.empty() ? scene->lightfields[i].path.string()
                                                            : scene->lightfields[i].name;
      auto& b = bindings[i];
      b.lf = need.lf.get();
      b.unit = unit++;
      try {
        upload(need, name, b);
      } catch (const Error& e) {
        needs->fail_at(need.loc, e);
      }
      bytes_uploaded += textures.back().bytes_uploaded();
    }
    // The ray tables of the lut() warps, after the light fields' units.
    for (const auto& t : needs->tables) {
      gpu::TableBinding b;
      b.path = t.path.string();
      b.table = t.table.get();
      b.unit = unit++;
      try {
        table_textures.push_back(
            gpu::ArrayTexture::upload_table(b.path, *t.table, context->info()));
      } catch (const Error& e) {
        needs->fail_at(t.loc, e);
      }
      bytes_uploaded += table_textures.back().bytes_uploaded();
      table_bindings.push_back(b);
    }
    if (stats) stats->upload_ms = ms_since(t0);
    compile_program(stats);
  }

  // One light field's views: a packed one's compressed layers, else its views streamed.
  void upload(const LightFieldNeeds& need, const std::string& name, gpu::LightFieldBinding& b) {
    if (need.lf->packed()) {
      // Compressed layers go up as they are, in the pack's tiling.
      textures.push_back(gpu::ArrayTexture::upload_packed(name, *need.lf, need.views,
                                                          context->info(), options.quiet));
      b.layout = textures.back().layout();
      return;
    }
    // Views go up layer by layer, decoded a batch at a time where they are not in memory.
    b.layout =
        gpu::plan_layout_for(name, *need.lf, need.views, context->info(), options.max_layers);
    gpu::ArrayTexture::StreamOptions stream;
    stream.channels = need.channels;
    stream.quiet = options.quiet;
    textures.push_back(
        gpu::ArrayTexture::upload_streamed(name, *need.lf, b.layout, context->info(), stream));
    b.layout = textures.back().layout();  // the same places, in the format it chose
  }

  // The program: user functions checked on their own (errors at their scene place), the whole
  // program by glslang, then by the driver. Where the direct path draws the first frame, its
  // program is the one compiled; the general one waits for a frame that needs it.
  void compile_program(RenderStats* stats) {
    const auto t0 = Clock::now();
    detail::EvalContext cx{scene, needs, true};
    cx.lens_limit = lens_limit;
    if (options.direct_path) {
      direct = gpu::plan_direct(cx, *scene->render);
      if (direct && !bindings[size_t(direct->lightfield)].lf) direct.reset();
      // Textures were uploaded in binding order, one per light field sampled.
      if (direct)
        direct_texture = int(std::count_if(bindings.begin(), bindings.begin() + direct->lightfield,
                                           [](const gpu::LightFieldBinding& b) { return b.lf; }));
    }
    std::optional<gpu::DirectFrame> first;
    if (direct) first = direct_frame(cx);
    if (first)
      direct_compile(*first);
    else
      build_program();
    if (stats) stats->compile_ms = ms_since(t0);
  }

  std::optional<gpu::DirectFrame> direct_frame(const detail::EvalContext& cx) {
    const auto& b = bindings[size_t(direct->lightfield)];
    return gpu::direct_taps(cx, *direct, *b.lf, b.layout);
  }

  // The chunks' programs of a frame (kDirectMaxTaps taps a program, fewer where
  // max_samples_per_draw asks), compiled unless an earlier frame had the same; the programs no
  // chunk of this frame uses are dropped once there are many.
  void direct_compile(const gpu::DirectFrame& frame) {
    const auto& b = bindings[size_t(direct->lightfield)];
    const size_t per = direct_taps_per_draw();
    std::set<unsigned> used;
    direct_frame_programs.clear();
    for (size_t begin = 0; begin < frame.taps.size(); begin += per) {
      const size_t end = std::min(frame.taps.size(), begin + per);
      const std::string source = gpu::direct_program_source(frame, begin, end, b.layout, b.unit);
      unsigned& p = direct_programs[source];
      if (!p) {
        std::string log;
        p = gpu::compile_program(gpu::fullscreen_vertex_shader(), source, &log);
        if (!p)
          internal_error(
              __FILE__, __LINE__,
              "the GL driver refused the direct path's program:\n" + log + "\n" + numbered(source));
      }
      direct_frame_programs.push_back(p);
      used.insert(p);
    }
    if (direct_programs.size() > 64)
      for (auto it = direct_programs.begin(); it != direct_programs.end();) {
        if (used.count(it->second)) {
          ++it;
        } else {
          glDeleteProgram(it->second);
          it = direct_programs.erase(it);
        }
      }
    gpu::check_gl("compiling the direct path's programs");
  }

  // The output tile side and the taps one draw may take under max_samples_per_draw.
  int direct_tile() const {
    const long long budget = std::max(1LL, options.max_samples_per_draw);
    int tile = std::max(options.width, options.height);
    while (tile > 64 && (long long)tile * tile > budget) tile /= 2;
    return tile;
  }
  size_t direct_taps_per_draw() const {
    const int tile = direct_tile();
    const long long tile_pixels =
        (long long)std::min(tile, options.width) * std::min(tile, options.height);
    return size_t(std::clamp<long long>(std::max(1LL, options.max_samples_per_draw) / tile_pixels,
                                        1, gpu::kDirectMaxTaps));
  }

  // Draws a frame from its list of taps: one draw per chunk per output tile, added by blending.
  void draw_direct(const gpu::DirectFrame& frame, int w, int h) {
    direct_compile(frame);
    const auto& b = bindings[size_t(direct->lightfield)];
    glActiveTexture(GLenum(GL_TEXTURE0 + b.unit));
    glBindTexture(GL_TEXTURE_2D_ARRAY, textures[size_t(direct_texture)].id());
    const int tile = direct_tile();
    const int tiles = ((w + tile - 1) / tile) * ((h + tile - 1) / tile);
    const int total = int(direct_frame_programs.size()) * tiles;
    deadline->set_hint(kLongerHint);
    passes = 0;
    {
      PassState state;
      for (unsigned p : direct_frame_programs) {
        glUseProgram(p);
        GLint size_loc = glGetUniformLocation(p, "u_size");
        if (size_loc >= 0) glUniform2f(size_loc, float(w), float(h));
        for (int y0 = 0; y0 < h; y0 += tile)
          for (int x0 = 0; x0 < w; x0 += tile) {
            detail::PassScope pass(*deadline, passes + 1, total);
            const int th = std::min(tile, h - y0), tw = std::min(tile, w - x0);
            glScissor(x0, h - y0 - th, tw, th);
            gpu::draw_fullscreen();
            // Under a deadline, a frame of several draws is finished draw by draw, so that the
            // deadline is checked between them (each is bounded by max_samples_per_draw);
            // otherwise, and for a frame of one draw, the read-back waits for them all.
            if (total > 1 && deadline->limited()) glFinish();
            ++passes;
          }
      }
    }
    gpu::check_gl("drawing the direct path");
    direct_taps_last = (long long)frame.taps.size();
  }

  std::vector<detail::LensSample> samples_of(const detail::EvalContext& cx,
                                             const gpu::GeneratedProgram& prog, int k) {
    return detail::eval_lens(cx, prog.sums[size_t(k)]->lens(), detail::Env{});
  }

  // Generates and compiles the program for the fast-leaf shapes the current params give, unless
  // the compiled one already has them.
  void build_program() {
    detail::EvalContext cx{scene, needs, true};
    cx.lens_limit = lens_limit;
    // The fast leaves come out in the same order whatever the shapes, so once a program exists its
    // own list serves to measure them; only the first frame generates a program just to find them.
    if (!gl_program)
      program = gpu::generate_program(*scene, *scene->render, bindings, shapes, table_bindings);
    std::vector<int> wanted = compute_fast_tables(cx, program);
    if (gl_program && wanted == shapes) return;
    shapes = wanted;
    program = gpu::generate_program(*scene, *scene->render, bindings, shapes, table_bindings);
    if (program_cache.count(shapes)) {
      gl_program = program_cache[shapes];
      return;
    }
    glsl::check_user_functions(*scene, program.glsl_used);
    auto messages = glsl::check_fragment_shader(program.source);
    if (!messages.empty()) {
      std::ostringstream s;
      s << "the generated GLSL program does not compile:\n";
      for (const auto& m : messages)
        s << "  " << m.source << ":" << m.line << ": " << m.text << "\n";
      s << numbered(program.source);
      internal_error(__FILE__, __LINE__, s.str());
    }
    std::string log;
    gl_program = gpu::compile_program(gpu::fullscreen_vertex_shader(), program.source, &log);
    if (!gl_program)
      internal_error(
          __FILE__, __LINE__,
          "the GL driver refused the generated program:\n" + log + "\n" + numbered(program.source));
    program_cache[shapes] = gl_program;
    if (lens_buffers.size() < program.sums.size()) {
      size_t old = lens_buffers.size();
      lens_buffers.resize(program.sums.size());
      glGenBuffers(GLsizei(lens_buffers.size() - old), lens_buffers.data() + old);
    }
    if (fast_buffers.size() < program.fast_leaves.size()) {
      size_t old = fast_buffers.size();
      fast_buffers.resize(program.fast_leaves.size());
      glGenBuffers(GLsizei(fast_buffers.size() - old), fast_buffers.data() + old);
    }
    lens_sizes.assign(program.sums.size(), 0);
    lens_samples.resize(program.sums.size());
    gpu::check_gl("compiling the program");
  }

  // Lens samples of every sum, from the current params.
  void upload_lenses() {
    detail::EvalContext cx{scene, needs, true};
    cx.lens_limit = lens_limit;
    for (size_t k = 0; k < program.sums.size(); ++k) {
      auto samples = detail::eval_lens(cx, program.sums[k]->lens(), detail::Env{});
      std::vector<float> data;
      data.reserve(samples.size() * 4);
      for (const auto& s : samples) {
        data.push_back(float(s.point.x));
        data.push_back(float(s.point.y));
        data.push_back(float(s.point.z));
        data.push_back(float(s.weight));
      }
      if (data.empty()) data.assign(4, 0.0f);
      glBindBuffer(GL_SHADER_STORAGE_BUFFER, lens_buffers[k]);
      glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(),
                   GL_DYNAMIC_DRAW);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GLuint(k), lens_buffers[k]);
      lens_sizes[k] = int(samples.size());
      lens_samples[k] = std::move(samples);
    }
    upload_fast_tables();
    gpu::check_gl("uploading lens samples");
  }

  // The cameras and weights each lens sample's eye reads, where the eye sits on the light
  // field's UV plane (glsl_gen.hpp, FastLeaf); slot.x = -2 where it does not. Fills fast_tables
  // (std430 Taps records) and returns each leaf's shape (glsl_gen.hpp).
  std::vector<int> compute_fast_tables(const detail::EvalContext& cx,
                                       const gpu::GeneratedProgram& prog) {
    std::vector<int> found;
    fast_tables.assign(prog.fast_leaves.size(), {});
    for (size_t f = 0; f < prog.fast_leaves.size(); ++f) {
      const gpu::FastLeaf& leaf = prog.fast_leaves[f];
      int shape = gpu::kFastOneTap;
      const auto& binding = bindings[size_t(leaf.lightfield)];
      const LightField& lf = *binding.lf;
      const Rect& uv = lf.info().uv;
      const Vec3 normal = glm::normalize(uv.normal());
      Mat4 m(1.0);
      detail::Env fixed;
      for (const auto& [node, inverted] : leaf.chain) {
        Mat4 t = detail::eval_transform(cx, *node, fixed);
        m = (inverted ? glm::inverse(t) : t) * m;
      }
      std::vector<int32_t> slots;
      std::vector<float> weights;
      detail::Env env;
      env.lens.assign(size_t(leaf.depth) + 1, Vec3(0.0));
      for (const auto& sample : samples_of(cx, prog, leaf.sum)) {
        env.lens[size_t(leaf.depth)] = sample.point;
        const Vec3 eye = transform_point(m, detail::eval_vec(cx, *leaf.eye, env));
        const double extent = std::max(
            {glm::length(uv.right), glm::length(uv.up), glm::length(eye - uv.origin), 1.0});
        int views[4] = {-1, -1, -1, -1}, slot[4] = {-1, -1, -1, -1};
        float w[4] = {0, 0, 0, 0};
        bool fast = std::abs(glm::dot(eye - uv.origin, normal)) <= 1e-9 * extent;
        if (fast) {
          auto hit = intersect_plane(Ray{eye, normal}, uv);
          int n = hit ? lf.uv_taps(hit->a, hit->b, views, w) : 0;
          for (int k = 0; k < n; ++k) {
            slot[k] = binding.layout.slot_of_view[size_t(views[k])];
            fast &= slot[k] >= 0;  // pruning keeps these; if not, the general path decides
          }
        }
        if (!fast) slot[0] = -2;
        if (!fast)
          shape = gpu::kFastAny;
        else if (shape == gpu::kFastOneTap && (w[1] > 0.0f || w[2] > 0.0f || w[3] > 0.0f))
          shape = gpu::kFastFourTaps;
        // Unused entries repeat the first camera with weight 0, so the program may read them.
        for (int k = 1; k < 4; ++k)
          if (slot[k] < 0) {
            slot[k] = std::max(slot[0], 0);
            w[k] = 0.0f;
          }
        if (fast && slot[0] < 0) slot[0] = 0;  // no camera: every weight is 0, the tap reads clear
        slots.insert(slots.end(), slot, slot + 4);
        weights.insert(weights.end(), w, w + 4);
      }
      std::vector<int32_t> data;  // std430 Taps: ivec4 slot, vec4 w
      for (size_t k = 0; k < slots.size() / 4; ++k) {
        for (int j = 0; j < 4; ++j) data.push_back(slots[4 * k + size_t(j)]);
        for (int j = 0; j < 4; ++j) {
          int32_t bits;
          std::memcpy(&bits, &weights[4 * k + size_t(j)], 4);
          data.push_back(bits);
        }
      }
      if (data.empty()) data.assign(8, 0);
      fast_tables[f] = std::move(data);
      found.push_back(shape);
    }
    return found;
  }

  void upload_fast_tables() {
    for (size_t f = 0; f < program.fast_leaves.size(); ++f) {
      glBindBuffer(GL_SHADER_STORAGE_BUFFER, fast_buffers[f]);
      glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(fast_tables[f].size() * sizeof(int32_t)),
                   fast_tables[f].data(), GL_DYNAMIC_DRAW);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GLuint(program.fast_leaves[f].binding),
                       fast_buffers[f]);
    }
  }

  void set_int(const std::string& name, int v) {
    GLint loc = glGetUniformLocation(gl_program, name.c_str());
    if (loc >= 0) glUniform1i(loc, v);
  }

  Image draw(RenderStats* stats) {
    context->make_current();
    if (frames++ > 0) deadline->restart();
    const int w = options.width, h = options.height;
    if (direct) {
      auto t0 = Clock::now();
      detail::EvalContext cx{scene, needs, true};
      cx.lens_limit = lens_limit;
      if (auto frame = direct_frame(cx)) {
        if (!target || target->width() != w || target->height() != h)
          target = std::make_unique<gpu::RenderTarget>(w, h);
        target->bind();
        target->clear();
        draw_direct(*frame, w, h);
        return finish_frame(t0, stats);
      }
    }
    direct_taps_last = 0;
    build_program();  // params may have moved an eye off a camera plane
    auto t0 = Clock::now();
    if (!target || target->width() != w || target->height() != h)
      target = std::make_unique<gpu::RenderTarget>(w, h);
    target->bind();
    target->clear();
    glUseProgram(gl_program);
    GLint size_loc = glGetUniformLocation(gl_program, "u_size");
    if (size_loc >= 0) glUniform2f(size_loc, float(w), float(h));
    for (size_t i = 0; i < scene->params.size(); ++i) {
      GLint loc = glGetUniformLocation(gl_program, ("u_param" + std::to_string(i)).c_str());
      if (loc >= 0) glUniform1f(loc, float(scene->params[i].value));
    }
    upload_lenses();
    for (size_t k = 0; k < program.sums.size(); ++k) {
      set_int("u_lens" + std::to_string(k) + "_begin", 0);
      set_int("u_lens" + std::to_string(k) + "_end", lens_sizes[k]);
    }
    int t = 0;  // textures were uploaded in binding order
    for (size_t i = 0; i < bindings.size(); ++i) {
      if (!bindings[i].lf) continue;
      glActiveTexture(GLenum(GL_TEXTURE0 + bindings[i].unit));
      glBindTexture(GL_TEXTURE_2D_ARRAY, textures[size_t(t++)].id());
    }
    for (size_t k = 0; k < table_bindings.size(); ++k) {
      glActiveTexture(GLenum(GL_TEXTURE0 + table_bindings[k].unit));
      glBindTexture(GL_TEXTURE_2D_ARRAY, table_textures[k].id());
    }
    gpu::check_gl("setting up the frame");

    // Split the frame so that no draw takes more than max_samples_per_draw samples: the root
    // sum's samples into passes (added up by blending), the output into tiles.
    const long long per_pixel = std::max(1LL, needs->lens_samples_per_pixel);
    int root_k = -1;
    for (size_t k = 0; k < program.sums.size(); ++k)
      if (program.sums[k] == program.root_sum) root_k = int(k);
    const int root_samples = root_k >= 0 ? std::max(1, lens_sizes[size_t(root_k)]) : 1;
    const long long inner = std::max(1LL, per_pixel / root_samples);
    const long long budget = std::max(1LL, options.max_samples_per_draw);
    int tile = w >= h ? w : h;
    while (tile > 64 && (long long)tile * tile * inner > budget) tile /= 2;
    // A program that calls GLSL functions costs an unknown amount per pixel: its passes are also
    // bounded in pixels alone, as square tiles of a power of two (at least 16) side.
    const bool user_glsl = !program.glsl_used.empty();
    if (user_glsl &&
        (long long)std::min(tile, w) * std::min(tile, h) > options.max_glsl_pixels_per_pass) {
      int side = 16;
      while ((long long)(2 * side) * (2 * side) <= options.max_glsl_pixels_per_pass) side *= 2;
      tile = std::min(tile, side);
    }
    const long long tile_pixels = (long long)std::min(tile, w) * std::min(tile, h);
    const int chunk = root_k >= 0
                          ? int(std::clamp<long long>(budget / std::max(1LL, tile_pixels * inner),
                                                      1, root_samples))
                          : 1;
    const int total =
        ((w + tile - 1) / tile) * ((h + tile - 1) / tile) * ((root_samples + chunk - 1) / chunk);
    deadline->set_hint(user_glsl ? kGlslHint : kLongerHint);
    passes = 0;
    {
      PassState state;
      for (int y0 = 0; y0 < h; y0 += tile)
        for (int x0 = 0; x0 < w; x0 += tile) {
          // Image rows count from the top, framebuffer rows from the bottom.
          const int th = std::min(tile, h - y0), tw = std::min(tile, w - x0);
          glScissor(x0, h - y0 - th, tw, th);
          for (int s0 = 0; s0 < root_samples; s0 += chunk) {
            // Throws once the deadline has passed; the watchdog watches the draw and its finish.
            detail::PassScope pass(*deadline, passes + 1, total);
            if (root_k >= 0) {
              set_int("u_lens" + std::to_string(root_k) + "_begin", s0);
              set_int("u_lens" + std::to_string(root_k) + "_end",
                      std::min(root_samples, s0 + chunk));
            }
            gpu::draw_fullscreen();
            glFinish();  // one draw at a time: keeps each submission short
            ++passes;
          }
        }
    }
    gpu::check_gl("drawing");
    return finish_frame(t0, stats);
  }

  // Reads the frame back, clears what is not finite, and fills the frame's stats.
  Image finish_frame(Clock::time_point t0, RenderStats* stats) {
    const long long per_pixel = std::max(1LL, needs->lens_samples_per_pixel);
    const int w = options.width, h = options.height;
    Image out = target->read();
    double ms = ms_since(t0);
    long long fixed = 0;
    for (auto& p : out.pixels)
      if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) ||
          !std::isfinite(p.a)) {
        p = Rgba(0.0f);
        ++fixed;
      }
    if (stats) {
      stats->draw_ms.push_back(ms);
      stats->passes = passes;
      stats->seconds = ms / 1000.0;
      stats->rays = (long long)w * h * per_pixel;
      stats->nonfinite_fixed += fixed;
      stats->taps_per_pixel = direct_taps_last;
    }
    return out;
  }
};

GpuRenderer::GpuRenderer(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
                         RenderStats* stats)
    : impl_(std::make_unique<Impl>()) {
  options.check();
  impl_->scene = &scene;
  impl_->needs = &needs;
  impl_->options = options;
  impl_->lens_limit = options.lens_limit;
  impl_->deadline =
      std::make_unique<detail::RenderDeadline>(options, scene.file.string(), "pass", kLongerHint);
  impl_->start(stats);
}

GpuRenderer::~GpuRenderer() = default;

Image GpuRenderer::draw(RenderStats* stats) { return impl_->draw(stats); }

void GpuRenderer::set_lens_limit(int samples) {
  LF_CHECK(samples >= 0, "set_lens_limit: a negative count");
  impl_->lens_limit = samples;
}

const std::string& GpuRenderer::shader_source() const { return impl_->program.source; }

std::string GpuRenderer::explain() const {
  const Impl& m = *impl_;
  std::ostringstream s;
  s << "gpu:\n";
  std::istringstream dev(m.context->info().describe());
  std::string line;
  while (std::getline(dev, line)) s << "  " << line << "\n";
  for (size_t i = 0; i < m.bindings.size(); ++i) {
    const auto& b = m.bindings[i];
    if (!b.lf) continue;
    int uploaded = 0;
    if (b.lf->packed()) {
      // Whole layers of the packed texture go up: the views in layers some wanted view is in.
      std::set<int> layers;
      for (int v : m.needs->lightfields[i].views) layers.insert(address_of_view(b.layout, v).layer);
      for (int v = 0; v < b.lf->info().view_count(); ++v)
        uploaded += layers.count(address_of_view(b.layout, v).layer) > 0;
    } else {
      for (int slot : b.layout.slot_of_view) uploaded += slot >= 0;
    }
    s << "  texture of "
      << (m.scene->lightfields[i].name.empty() ? m.scene->lightfields[i].path.string()
                                               : m.scene->lightfields[i].name)
      << ": " << uploaded << " of " << b.lf->info().view_count() << " views uploaded, "
      << b.layout.layers << " layers of " << b.layout.layer_width << "x" << b.layout.layer_height
      << (b.lf->packed()
              ? std::string(" (packed ") + format_name(b.layout.format) + ", uploaded as stored)"
          : b.layout.format == TextureFormat::Rgba16
              ? std::string(" (rgba16: 8-bit sRGB decoded for a software rasterizer)")
              : std::string());
    if (b.layout.slots_per_layer() > 1)
      s << " (" << b.layout.tiles_x << "x" << b.layout.tiles_y << " tiles, gutter "
        << b.layout.gutter << ")";
    s << ", " << gpu::describe_bytes(b.layout.bytes()) << "\n";  // in the layout's format
  }
  for (size_t k = 0; k < m.table_bindings.size(); ++k) {
    const auto& L = m.table_textures[k].layout();
    s << "  ray table " << m.table_bindings[k].path << ": " << L.layers << " layers of "
      << L.layer_width << "x" << L.layer_height << " RGBA32F, " << gpu::describe_bytes(L.bytes())
      << "\n";
  }
  s << "  bytes uploaded: " << gpu::describe_bytes(m.bytes_uploaded) << "\n";
  s << "  operators compiled in:";
  for (const auto& op : m.program.operators) s << " " << op;
  if (m.program.source.empty()) {
    // Only the direct path's programs exist: they draw the render expression's operators.
    for (const auto& op : m.needs->operators) s << " " << op;
    s << " (direct path)";
    s << "\n  general program: not compiled (no frame has needed it)\n";
  } else {
    s << "\n  shader: " << m.program.source.size() << " characters, "
      << std::count(m.program.source.begin(), m.program.source.end(), '\n') << " lines\n";
  }
  if (m.direct_taps_last)
    s << "  direct path: " << m.direct_taps_last
      << " texture taps per pixel (eyes on the camera plane: one tap per camera per sample)\n";
  if (m.passes) s << "  draw calls per frame: " << m.passes << "\n";
  return s.str();
}

}  // namespace lf
