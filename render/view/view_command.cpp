// `lfedit view SCENE.lfs`: the scene rendered live in a window (GLFW, Dear ImGui for the
// controls), through the renderer `lfedit render` uses: the same analysis, textures, GLSL
// generation and fast paths, on the window's OpenGL context (RenderOptions::window_context).
// Each frame the renderer draws into its own framebuffer and reads the image back, as for
// `render`; the window shows that image, so a screenshot is exactly what `render` writes.
//
// The scene file is watched (its modification time, size and inode, so that an editor that
// writes a new file and renames it over the old is seen); a change reloads it, the file's param
// defaults winning. A scene that fails to load keeps the last good image on screen and shows the
// error in the window and on stderr.
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "args.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/render.hpp"
#include "lf/scene.hpp"
#include "view_commands.hpp"
#include "view_script.hpp"

namespace lf {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kPanelWidth = 340;  // the controls, right of the image

const char* const kViewUsage =
    "usage: lfedit view SCENE.lfs [--size WxH] [--set NAME=VALUE]... [--script FILE] [--quiet]\n"
    "  shows the scene rendered live in a window, through the same renderer as lfedit render;\n"
    "  every param with a range is a slider. The scene file is watched: saving it reloads it\n"
    "  (its param defaults win); while it has errors the last good image stays and the error\n"
    "  is shown. Needs a display (X11 or Wayland); without one, lfedit render SCENE.lfs -o\n"
    "  OUT.png renders the same image.\n"
    "  --size WxH       the rendered image in pixels (default 512x512)\n"
    "  --set NAME=VALUE a param's starting value (repeatable; checked against its range)\n"
    "  --script FILE    drive the window, one action a line: frames N, screenshot PATH,\n"
    "                   set NAME VALUE, wait-reload, key F12|Escape, quit\n"
    "  F12 writes view-N.png (the rendered image) and view-N.lfs (the scene with its params as\n"
    "  set), N counting from 1 past the files already there; Escape closes the window.\n";

std::string g_glfw_error;

// What identifies the file's content on disk: an editor's save by rename changes the inode.
struct FileStamp {
  bool exists = false;
  long long mtime_ns = 0, size = 0, inode = 0;
  bool operator==(const FileStamp&) const = default;
};

FileStamp stamp_of(const fs::path& file) {
  struct stat st {};
  FileStamp s;
  if (::stat(file.c_str(), &st) != 0) return s;
  s.exists = true;
  s.mtime_ns = (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
  s.size = (long long)st.st_size;
  s.inode = (long long)st.st_ino;
  return s;
}

std::string read_text(const fs::path& file, const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot read " + what);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scene that loaded: the parsed scene, what it reads, the renderer over both (it keeps
// pointers to them, so they live here together).
struct Loaded {
  Scene scene;
  SceneNeeds needs;
  std::unique_ptr<GpuRenderer> renderer;
};

bool same_views(const SceneNeeds& a, const SceneNeeds& b) {
  if (a.lightfields.size() != b.lightfields.size()) return false;
  for (size_t i = 0; i < a.lightfields.size(); ++i) {
    const auto &x = a.lightfields[i], &y = b.lightfields[i];
    if (x.views != y.views || x.views_read != y.views_read || x.channels != y.channels ||
        bool(x.lf) != bool(y.lf))
      return false;
  }
  return a.tables.size() == b.tables.size() && a.lens_samples_per_pixel == b.lens_samples_per_pixel;
}

// The scene's text with each param's `= VALUE` replaced by its current value (the form the
// language's param declaration has: `param NAME = NUMBER ...`), so that F12's .lfs renders the
// image F12 wrote. A declaration it cannot find is left as written.
std::string scene_with_params(const Scene& scene) {
  std::string text = scene.source;
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    for (const ParamDecl& p : scene.params) {
      if (p.loc.line != number) continue;
      const size_t eq = line.find('=', size_t(std::max(0, p.loc.column - 1)));
      if (eq == std::string::npos) continue;
      size_t end = eq + 1;
      while (end < line.size() && line[end] == ' ') ++end;
      size_t stop = end;
      while (stop < line.size() &&
             (std::isdigit((unsigned char)line[stop]) || line[stop] == '.' || line[stop] == '-' ||
              line[stop] == '+' || line[stop] == 'e' || line[stop] == 'E'))
        ++stop;
      if (stop == end) continue;
      char value[40];
      std::snprintf(value, sizeof value, "%.17g", p.value);
      line = line.substr(0, end) + value + line.substr(stop);
    }
    out << line << "\n";
  }
  return out.str();
}

class Viewer {
 public:
  Viewer(fs::path scene_file, RenderOptions options, std::vector<std::string> assignments)
      : file_(std::move(scene_file)),
        options_(std::move(options)),
        assignments_(std::move(assignments)) {}

  // The first load must succeed: there is no good image to keep yet.
  void start() {
    stamp_ = seen_ = stamp_of(file_);
    current_ = load(true);
    render();
  }

  // Reloads when the file changed and has then stayed the same for a moment (an editor that
  // writes in place may be caught half way); true when a reload (good or not) happened.
  bool poll_file() {
    const FileStamp now = stamp_of(file_);
    if (!(now == seen_)) {
      seen_ = now;
      seen_at_ = Clock::now();
      return false;
    }
    if (now == stamp_ || !now.exists) return false;
    if (Clock::now() - seen_at_ < std::chrono::milliseconds(150)) return false;
    stamp_ = now;
    try {
      auto next = load(false);
      current_ = std::move(next);
      error_.clear();
      render();
    } catch (const Error& e) {
      error_ = e.what();
      std::fprintf(stderr, "lfedit view: %s\n", error_.c_str());
      std::fflush(stderr);
    }
    ++reloads_;
    return true;
  }

  // A param as a slider or `set` gives it: lf::Error for an unknown name or a value outside
  // its range. The renderer stays where the views it reads stay the same (the values reach the
  // program as uniforms); otherwise it is made again for the new views.
  void set(const std::string& name, double value) {
    set_param(current_->scene, name, value);
    SceneNeeds again = analyze_scene(current_->scene, options_);
    if (!same_views(again, current_->needs)) current_ = prepare(current_->scene, std::move(again));
    render();
  }

  void render() {
    const auto t0 = Clock::now();
    RenderStats stats;
    image_ = current_->renderer->draw(&stats);
    frame_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    samples_ = current_->needs.lens_samples_per_pixel;
    dirty_texture_ = true;
  }

  const Image& image() const { return image_; }
  Scene& scene() { return current_->scene; }
  const std::string& error() const { return error_; }
  int reloads() const { return reloads_; }
  double frame_ms() const { return frame_ms_; }
  long long samples() const { return samples_; }
  const fs::path& file() const { return file_; }
  bool take_dirty_texture() { return std::exchange(dirty_texture_, false); }

 private:
  std::unique_ptr<Loaded> load(bool with_assignments) {
    Scene scene = parse_scene(file_);
    if (with_assignments)
      for (const auto& a : assignments_) set_param_assignment(scene, a);
    SceneNeeds needs = analyze_scene(scene, options_);
    return prepare(std::move(scene), std::move(needs));
  }

  // The scene and what it reads, its views loaded and a renderer made over both.
  std::unique_ptr<Loaded> prepare(Scene scene, SceneNeeds needs) {
    auto next = std::make_unique<Loaded>();
    next->scene = std::move(scene);
    next->needs = std::move(needs);
    load_needed_views(next->needs, true);
    next->renderer = std::make_unique<GpuRenderer>(next->scene, next->needs, options_);
    return next;
  }

  fs::path file_;
  RenderOptions options_;
  std::vector<std::string> assignments_;
  FileStamp stamp_;  // of the file last loaded (or tried)
  FileStamp seen_;   // of the file as last polled, since seen_at_
  Clock::time_point seen_at_ = Clock::now();
  std::unique_ptr<Loaded> current_;
  Image image_;
  std::string error_;
  int reloads_ = 0;
  double frame_ms_ = 0.0;
  long long samples_ = 1;
  bool dirty_texture_ = false;
};

// The image as the window shows it: sRGB-encoded, premultiplied over black (as a PNG of it
// looks on a black page), top row first.
std::vector<uint8_t> display_bytes(const Image& image) {
  std::vector<uint8_t> out(image.pixels.size() * 4);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const Rgba& p = image.pixels[i];
    out[4 * i + 0] = linear_to_srgb8(p.r);
    out[4 * i + 1] = linear_to_srgb8(p.g);
    out[4 * i + 2] = linear_to_srgb8(p.b);
    out[4 * i + 3] = 255;
  }
  return out;
}

// The window's back buffer as drawn (sRGB-encoded bytes, bottom row first) as an image file: the
// bytes decoded to linear so that the writer encodes them back to themselves.
void write_window(const std::string& path, int w, int h) {
  std::vector<uint8_t> bytes(size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
  const float* lin = srgb8_to_linear_table();
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t* b = &bytes[(size_t(h - 1 - y) * w + x) * 4];
      image.pixels[size_t(y) * w + x] = Rgba(lin[b[0]], lin[b[1]], lin[b[2]], 1.0f);
    }
  write_image(path, image);
}

// The first free view-N.png / view-N.lfs pair in the working folder.
std::pair<fs::path, fs::path> next_capture_names() {
  for (int n = 1;; ++n) {
    const fs::path png = "view-" + std::to_string(n) + ".png";
    const fs::path lfs = "view-" + std::to_string(n) + ".lfs";
    if (!fs::exists(png) && !fs::exists(lfs)) return {png, lfs};
  }
}

void write_capture(Viewer& v) {
  const auto [png, lfs] = next_capture_names();
  write_image(png, v.image());
  write_file_atomic(lfs, scene_with_params(v.scene()));
  std::fprintf(stderr, "lfedit view: wrote %s and %s\n", png.c_str(), lfs.c_str());
}

// The script's progress: the action it is on, and what that action waits for.
struct ScriptState {
  std::vector<view::ScriptAction> actions;
  size_t next = 0;
  int frames_left = -1;     // Frames: the frames still to pass; -1: not started
  int reloads_before = -1;  // WaitReload: the viewer's reload count when it started
  std::string window_shot;  // WindowScreenshot: written once this frame is drawn
};

// Runs the script's actions that can run now; false when it asks to quit or has ended.
bool step_script(ScriptState& s, Viewer& v, const std::string& script_file) {
  while (s.next < s.actions.size()) {
    const view::ScriptAction& a = s.actions[s.next];
    const std::string where = script_file + ":" + std::to_string(a.line) + ": ";
    switch (a.kind) {
      case view::ScriptAction::Kind::Frames:
        if (s.frames_left < 0) s.frames_left = a.frames;
        if (s.frames_left-- > 0) return true;  // this frame passes
        s.frames_left = -1;
        break;
      case view::ScriptAction::Kind::Screenshot:
        write_image(a.text, v.image());
        break;
      case view::ScriptAction::Kind::WindowScreenshot:
        s.window_shot = a.text;
        ++s.next;
        return true;  // this frame draws it
      case view::ScriptAction::Kind::Set:
        try {
          v.set(a.text, a.value);
        } catch (const Error& e) {
          throw Error(where + "set " + a.text + ": " + e.what());
        }
        break;
      case view::ScriptAction::Kind::WaitReload:
        if (s.reloads_before < 0) s.reloads_before = v.reloads();
        if (v.reloads() == s.reloads_before) return true;  // wait a frame more
        s.reloads_before = -1;
        break;
      case view::ScriptAction::Kind::Key:
        if (a.text == "Escape") return false;
        if (a.text == "F12") write_capture(v);
        break;
      case view::ScriptAction::Kind::Quit:
        return false;
    }
    ++s.next;
  }
  return false;
}

struct GlfwSession {
  GLFWwindow* window = nullptr;
  bool imgui = false;
  ~GlfwSession() {
    if (imgui) {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    if (window) glfwDestroyWindow(window);
    glfwTerminate();
  }
};

void draw_panel(Viewer& v, int image_w, int image_h) {
  ImGui::SetNextWindowPos(ImVec2(float(image_w), 0.0f));
  ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), float(std::max(image_h, 400))));
  ImGui::Begin("scene", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::TextWrapped("%s", v.file().c_str());
  ImGui::Text("frame %.1f ms, %lld lens sample%s a pixel", v.frame_ms(), v.samples(),
              v.samples() == 1 ? "" : "s");
  ImGui::Separator();
  for (ParamDecl& p : v.scene().params) {
    if (!p.min || !p.max) {
      ImGui::Text("%s = %g", p.name.c_str(), p.value);
      continue;
    }
    float value = float(p.value);
    if (ImGui::SliderFloat(p.name.c_str(), &value, float(*p.min), float(*p.max), "%.4g")) {
      try {
        v.set(p.name, std::clamp(double(value), *p.min, *p.max));
      } catch (const Error& e) {
        std::fprintf(stderr, "lfedit view: %s\n", e.what());
      }
    }
  }
  if (!v.error().empty()) {
    ImGui::Separator();
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", v.error().c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

int run_view(const std::vector<std::string>& argv) {
  const Args args(argv, {"--size", "--set", "--script"}, {}, {"--set"});
  const std::string& scene_file = args.need(0, "a scene file (SCENE.lfs)");
  RenderOptions options;
  if (auto size = args.value("--size"))
    parse_size(*size, "--size", &options.width, &options.height);
  options.quiet = true;
  options.backend = Backend::Gpu;
  options.window_context = true;
  std::optional<ScriptState> script;
  std::string script_file;
  if (auto s = args.value("--script")) {
    script_file = *s;
    script.emplace();
    script->actions = view::parse_view_script(read_text(*s, "the script"), *s);
  }
  if (!fs::exists(scene_file)) throw Error(scene_file + ": no such scene file");

  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland)) {
    throw Error(
        "no display to open a window on (neither DISPLAY nor WAYLAND_DISPLAY is set); "
        "'lfedit render " +
        scene_file + " -o OUT.png' renders the scene without one");
  }
  glfwSetErrorCallback([](int, const char* what) { g_glfw_error = what ? what : "?"; });
  GlfwSession session;
  if (!glfwInit())
    throw Error("cannot open a window (" + g_glfw_error + "); 'lfedit render " + scene_file +
                " -o OUT.png' renders the scene without one");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const int win_w = options.width + kPanelWidth, win_h = std::max(options.height, 400);
  session.window =
      glfwCreateWindow(win_w, win_h, ("lfedit view: " + scene_file).c_str(), nullptr, nullptr);
  if (!session.window)
    throw Error("cannot open an OpenGL 4.5 core window (" + g_glfw_error + "); 'lfedit render " +
                scene_file + " -o OUT.png' renders the scene without one");
  glfwMakeContextCurrent(session.window);
  glfwSwapInterval(script ? 0 : 1);

  Viewer viewer(scene_file, options, args.values("--set"));
  viewer.start();

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside the user's files
  ImGui_ImplGlfw_InitForOpenGL(session.window, true);
  ImGui_ImplOpenGL3_Init("#version 450");
  session.imgui = true;

  GLuint texture = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  glTextureStorage2D(texture, 1, GL_RGBA8, options.width, options.height);
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);

  bool running = true, esc_down = false, f12_down = false;
  while (running && !glfwWindowShouldClose(session.window)) {
    glfwPollEvents();
    viewer.poll_file();
    if (script) running = step_script(*script, viewer, script_file);
    if (!script) {
      // Edges of the key states (GLFW's own codes: Dear ImGui 1.86 names no F keys).
      const bool esc = glfwGetKey(session.window, GLFW_KEY_ESCAPE) == GLFW_PRESS;
      const bool f12 = glfwGetKey(session.window, GLFW_KEY_F12) == GLFW_PRESS;
      if (esc && !esc_down) running = false;
      if (f12 && !f12_down) write_capture(viewer);
      esc_down = esc;
      f12_down = f12;
    }
    if (viewer.take_dirty_texture()) {
      const std::vector<uint8_t> bytes = display_bytes(viewer.image());
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTextureSubImage2D(texture, 0, 0, 0, options.width, options.height, GL_RGBA,
                          GL_UNSIGNED_BYTE, bytes.data());
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(0.0f, 0.0f));
    ImGui::SetNextWindowSize(ImVec2(float(options.width), float(options.height)));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0.0f, 0.0f));
    ImGui::Begin("image", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                     ImGuiWindowFlags_NoBringToFrontOnFocus);
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<uintptr_t>(texture)),
                 ImVec2(float(options.width), float(options.height)));
    ImGui::End();
    ImGui::PopStyleVar();
    draw_panel(viewer, options.width, options.height);
    ImGui::Render();
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(session.window, &fb_w, &fb_h);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (script && !script->window_shot.empty()) {
      write_window(script->window_shot, fb_w, fb_h);
      script->window_shot.clear();
    }
    glfwSwapBuffers(session.window);
  }
  glDeleteTextures(1, &texture);
  return 0;
}

}  // namespace

std::vector<Command> view_commands() {
  return {{"view", run_view, "edit a scene live in a window: view SCENE.lfs", kViewUsage}};
}

}  // namespace lf
