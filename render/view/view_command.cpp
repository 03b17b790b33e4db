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
#include <imgui_stdlib.h>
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
#include "view_camera.hpp"
#include "view_commands.hpp"
#include "view_script.hpp"

namespace lf {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kPanelWidth = 380;  // the controls, right of the image
constexpr int kMinHeight = 600;   // the window's least height, for the panel

const char* const kViewUsage =
    "usage: lfedit view SCENE.lfs [--size WxH] [--set NAME=VALUE]... [--script FILE]\n"
    "                  [--frame-budget MS] [--quiet]\n"
    "  shows the scene rendered live in a window, through the same renderer as lfedit render;\n"
    "  every param with a range is a slider. The scene file is watched: saving it reloads it\n"
    "  (its param defaults win); while it has errors the last good image stays and the error\n"
    "  is shown. The panel's text pane edits the scene in the window (apply, save). Needs a\n"
    "  display (X11 or Wayland); without one, lfedit render SCENE.lfs -o OUT.png renders the\n"
    "  same image.\n"
    "  --size WxH       the rendered image in pixels (default 512x512)\n"
    "  --set NAME=VALUE a param's starting value (repeatable; checked against its range)\n"
    "  --script FILE    drive the window, one action a line: frames N, screenshot PATH,\n"
    "                   window-screenshot PATH, set NAME VALUE, wait-reload, key KEY, drag\n"
    "                   orbit|pan DX DY, scroll N, click X Y, hold, release, edit PATH, quit\n"
    "  --frame-budget MS how long a frame may take while a drag lasts (default 50)\n"
    "  The camera: drag to orbit about the point looked at (a drag across the image sweeps the\n"
    "  eye across the camera plane), right drag or shift+drag to pan,\n"
    "  the wheel to dolly, arrow keys to step the eye over the camera plane, Home to go back;\n"
    "  the panel shows it as a camera statement to copy. A click focuses on what it shows\n"
    "  (autofocus: the focal param set to the depth where the views agree). While a drag\n"
    "  lasts, sums draw as few lens samples (1 to 8) as keep a frame within the frame budget;\n"
    "  the full count once it ends.\n"
    "  F12 writes view-N.png (the rendered image) and view-N.lfs (the scene with its params as\n"
    "  set and the camera as moved) beside the scene file, N counting from 1 past the files\n"
    "  already there; Escape closes the window.\n";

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

// A scene that loaded: the parsed scene (with the view's camera motion added), what it reads,
// the renderer over both (it keeps pointers to them, so they live here together).
struct Loaded {
  Scene scene;
  SceneNeeds needs;
  std::unique_ptr<GpuRenderer> renderer;
  int motion = -1;                // the first of the view motion's params (add_view_motion)
  long long limited_samples = 1;  // lens samples a pixel while the user drags
};

// Whether the views and tables `loaded` holds serve what `wanted` reads: the renderer over them
// then draws `wanted`'s frames with new uniforms alone.
bool covers(const SceneNeeds& loaded, const SceneNeeds& wanted) {
  if (loaded.lightfields.size() != wanted.lightfields.size()) return false;
  for (size_t i = 0; i < loaded.lightfields.size(); ++i) {
    const auto &x = loaded.lightfields[i], &y = wanted.lightfields[i];
    if (x.views_read != y.views_read || x.channels != y.channels || bool(x.lf) != bool(y.lf) ||
        !std::includes(x.views.begin(), x.views.end(), y.views.begin(), y.views.end()))
      return false;
  }
  return loaded.tables.size() == wanted.tables.size() &&
         loaded.lens_samples_per_pixel == wanted.lens_samples_per_pixel;
}

// An arrow key's step: half the spacing of the first light field's cameras, or 2% of the
// screen's width where no light field has two cameras.
double arrow_step(const SceneNeeds& needs, const ProjectionView& view) {
  for (const auto& need : needs.lightfields) {
    if (!need.lf || need.lf->info().view_count() < 2) continue;
    const LightFieldInfo& info = need.lf->info();
    double spacing = HUGE_VAL;
    for (int v = 1; v < info.view_count(); ++v)
      spacing = std::min(spacing, glm::length(info.camera_position(v) - info.camera_position(0)));
    if (spacing > 0.0 && std::isfinite(spacing)) return 0.5 * spacing;
  }
  return 0.04 * glm::length(view.screen_right);
}

// The degrees a drag across the whole image turns the view: what sweeps the eye across the
// first light field's camera plane, seen from the pivot (a light field holds no rays from
// further out), between 2 and 90; 60 where no light field is read.
double orbit_span(const SceneNeeds& needs, const ProjectionView& view) {
  const double distance = glm::length(view.screen_center - view.eye);
  for (const auto& need : needs.lightfields) {
    if (!need.lf || !(distance > 0.0)) continue;
    const Rect& uv = need.lf->info().uv;
    const double extent = std::max(glm::length(uv.right), glm::length(uv.up));
    const double degrees = 2.0 * glm::degrees(std::atan(0.5 * extent / distance));
    if (std::isfinite(degrees)) return std::clamp(degrees, 2.0, 90.0);
  }
  return 60.0;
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
      if (p.hidden || p.loc.line != number) continue;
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

std::string vec_text(const Vec3& v) {
  char s[128];
  std::snprintf(s, sizeof s, "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return s;
}

constexpr int kDragLensSamples = 8;  // progressive refinement: the most a lens draws in a drag

class Viewer {
 public:
  Viewer(fs::path scene_file, RenderOptions options, std::vector<std::string> assignments,
         double frame_budget_ms)
      : file_(std::move(scene_file)),
        options_(std::move(options)),
        assignments_(std::move(assignments)),
        frame_budget_ms_(frame_budget_ms) {}

  // The first load must succeed: there is no good image to keep yet.
  void start() {
    stamp_ = seen_ = stamp_of(file_);
    current_ = load(read_text(file_, "the scene file"), true);
    text_ = current_->scene.source;
    const ProjectionView view = projection_view(current_->scene, current_->needs);
    camera_.reset(view, arrow_step(current_->needs, view), options_.width, options_.height,
                  orbit_span(current_->needs, view));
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
    std::string text;
    try {
      text = read_text(file_, "the scene file");
    } catch (const Error& e) {
      fail(e.what());
      ++reloads_;
      return true;
    }
    if (!text_dirty_) text_ = text;
    apply_text(text);
    ++reloads_;
    return true;
  }

  // The text pane's content as the scene (as a save of the file would be); the file is not
  // written. False when it has errors (shown as for a save).
  bool apply_text(const std::string& text) {
    try {
      auto next = load(text, false);
      current_ = std::move(next);
      error_.clear();
      camera_.rebase(projection_view(current_->scene, current_->needs));
      render();
      return true;
    } catch (const Error& e) {
      fail(e.what());
      return false;
    }
  }

  // A param as a slider or `set` gives it: lf::Error for an unknown name or a value outside
  // its range. The renderer stays where the views it reads stay the same (the values reach the
  // program as uniforms); otherwise it is made again for the new views.
  void set(const std::string& name, double value) {
    set_param(current_->scene, name, value);
    refresh();
  }

  // The camera after the controls moved it (they act on camera() directly).
  void camera_moved() { refresh(); }

  // Progressive refinement: while the user drags, frames draw kDragLensSamples of each lens;
  // once the user lets go, one frame at the full count.
  void interacting(bool busy) {
    if (busy == busy_) return;
    busy_ = busy;
    if (!busy_ && drawn_limit_ > 0) render();
  }

  void render() {
    if (busy_ && full_samples_ > 1)
      drag_limit_ = drawn_limit_ > 0
                        ? view::next_drag_lens_limit(drawn_limit_, frame_ms_, frame_budget_ms_)
                        : view::drag_lens_limit(still_ms_, full_samples_, current_->limited_samples,
                                                frame_budget_ms_);
    const int limit = busy_ && full_samples_ > 1 ? drag_limit_ : 0;
    current_->renderer->set_lens_limit(limit);
    const auto t0 = Clock::now();
    RenderStats stats;
    image_ = current_->renderer->draw(&stats);
    frame_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    full_samples_ = current_->needs.lens_samples_per_pixel;
    samples_ =
        limit > 0 ? std::max<long long>(1, current_->limited_samples * limit / 8) : full_samples_;
    if (limit == 0) still_ms_ = frame_ms_;
    drawn_limit_ = limit;
    dirty_texture_ = true;
    camera_text_ = make_camera_text();
  }

  // The .lfs that reproduces the image: the file's text with the params as set and, where the
  // view's camera moved, the camera statement of the camera the view looks through.
  std::string scene_text() const {
    std::string text = scene_with_params(current_->scene);
    if (!camera_.moved()) return text;
    const std::string statement = camera_statement(total_camera());
    const Scene again = parse_scene_text(text, file_);
    if (again.camera_end > again.camera_begin)
      return text.replace(again.camera_begin, again.camera_end - again.camera_begin, statement);
    if (!text.empty() && text.back() != '\n') text += "\n";
    return text + "# the camera lfedit view was looking through\n" + statement + "\n";
  }

  // The camera and the first projection as it places them, as .lfs text to copy: made when a
  // frame is rendered (every change renders one), not on each of the window's frames.
  const std::string& camera_text() const { return camera_text_; }

  const Image& image() const { return image_; }

 private:
  std::string make_camera_text() const {
    const Mat4 m = total_camera();
    const ProjectionView view = projection_view(current_->scene, current_->needs);
    std::string s = camera_statement(m) + "\n";
    s += std::string("# ") + (view.eye_is_lens ? "lens centre " : "eye ") +
         vec_text(transform_point(m, view.eye));
    if (view.eye_is_lens) s += ", " + std::to_string(view.lens_samples) + " samples";
    s += "\n# screen plane(center: " + vec_text(transform_point(m, view.screen_center)) +
         ", right: " + vec_text(transform_dir(m, view.screen_right)) +
         ", up: " + vec_text(transform_dir(m, view.screen_up)) + ")\n";
    return s;
  }

 public:
  Scene& scene() { return current_->scene; }
  const SceneNeeds& needs() const { return current_->needs; }
  view::ViewCamera& camera() { return camera_; }
  const std::string& error() const { return error_; }
  int reloads() const { return reloads_; }
  double frame_ms() const { return frame_ms_; }
  long long samples() const { return samples_; }
  long long full_samples() const { return full_samples_; }
  const fs::path& file() const { return file_; }
  bool take_dirty_texture() { return std::exchange(dirty_texture_, false); }
  std::string& text() { return text_; }
  void text_edited(bool dirty) { text_dirty_ = dirty; }
  bool text_dirty() const { return text_dirty_; }
  void note(const std::string& message) { note_ = message; }
  const std::string& note() const { return note_; }

 private:
  Mat4 total_camera() const {
    return projection_view(current_->scene, current_->needs).camera * camera_.motion();
  }

  void fail(const std::string& message) {
    error_ = message;
    std::fprintf(stderr, "lfedit view: %s\n", error_.c_str());
    std::fflush(stderr);
  }

  // After a param or the camera moved: new uniforms, or new views where the loaded ones no
  // longer serve.
  void refresh() {
    Loaded& c = *current_;
    set_view_motion(c.scene, c.motion, camera_.motion());
    const LightFieldMap open = view::opened(c.scene, c.needs);
    SceneNeeds again = analyze_scene(c.scene, options_, &open);
    if (!covers(c.needs, again)) {
      if (camera_.moved()) view::widen_to_all_views(again);
      current_ = prepare(c.scene, std::move(again), c.motion);
    }
    camera_.rebase(projection_view(current_->scene, current_->needs));
    render();
  }

  std::unique_ptr<Loaded> load(const std::string& text, bool with_assignments) {
    Scene scene = parse_scene_text(text, file_);
    if (with_assignments)
      for (const auto& a : assignments_) set_param_assignment(scene, a);
    const int motion = add_view_motion(scene);
    set_view_motion(scene, motion, camera_.motion());
    SceneNeeds needs = analyze_scene(scene, options_);
    if (camera_.moved()) view::widen_to_all_views(needs);
    return prepare(std::move(scene), std::move(needs), motion);
  }

  // The scene and what it reads, its views loaded and a renderer made over both.
  std::unique_ptr<Loaded> prepare(Scene scene, SceneNeeds needs, int motion) {
    auto next = std::make_unique<Loaded>();
    next->scene = std::move(scene);
    next->needs = std::move(needs);
    next->motion = motion;
    RenderOptions limited = options_;
    limited.lens_limit = kDragLensSamples;
    const LightFieldMap open = view::opened(next->scene, next->needs);
    next->limited_samples = analyze_scene(next->scene, limited, &open).lens_samples_per_pixel;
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
  view::ViewCamera camera_;
  Image image_;
  std::string error_, note_;
  std::string text_;  // the text pane
  bool text_dirty_ = false;
  int reloads_ = 0;
  double frame_ms_ = 0.0, still_ms_ = 0.0;
  double frame_budget_ms_;  // --frame-budget
  long long samples_ = 1, full_samples_ = 1;
  std::string camera_text_;
  bool busy_ = false;
  int drawn_limit_ = 0;  // of the last frame drawn (0: every sample)
  int drag_limit_ = 8;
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

// The first free view-N.png / view-N.lfs pair beside the scene file: there the scene's relative
// load() and lut() paths hold for the .lfs too.
std::pair<fs::path, fs::path> next_capture_names(const fs::path& scene_file) {
  const fs::path folder = scene_file.parent_path();
  for (int n = 1;; ++n) {
    const fs::path png = folder / ("view-" + std::to_string(n) + ".png");
    const fs::path lfs = folder / ("view-" + std::to_string(n) + ".lfs");
    if (!fs::exists(png) && !fs::exists(lfs)) return {png, lfs};
  }
}

void write_capture(Viewer& v) {
  const auto [png, lfs] = next_capture_names(v.file());
  write_image(png, v.image());
  write_file_atomic(lfs, v.scene_text());
  std::fprintf(stderr, "lfedit view: wrote %s and %s\n", png.c_str(), lfs.c_str());
}

// Autofocus (a click on the image's pixel x, y): the focal param set to the depth the views
// agree on there. What it did, or why it could not, goes to the panel and stderr.
void autofocus(Viewer& v, int x, int y, int width, int height) {
  std::string message;
  const FocusProbe probe = probe_focus(v.scene(), v.needs(), x, y, width, height);
  if (!probe.found) {
    message = "autofocus at (" + std::to_string(x) + ", " + std::to_string(y) + "): " + probe.why;
  } else {
    const FocusSetting f = focus_setting(v.scene(), v.needs(), probe.depth);
    if (f.param < 0) {
      message = "autofocus: " + f.why;
    } else {
      const std::string name = v.scene().params[size_t(f.param)].name;
      v.set(name, f.value);
      char text[200];
      std::snprintf(text, sizeof text, "autofocus at (%d, %d): depth %.4g, %s = %.6g%s", x, y,
                    probe.depth, name.c_str(), f.value, f.clamped ? " (its range ends there)" : "");
      message = text;
    }
  }
  v.note(message);
  std::fprintf(stderr, "lfedit view: %s\n", message.c_str());
  std::fflush(stderr);
}

// The script's progress: the action it is on, and what that action waits for.
struct ScriptState {
  std::vector<view::ScriptAction> actions;
  size_t next = 0;
  int frames_left = -1;     // Frames: the frames still to pass; -1: not started
  int reloads_before = -1;  // WaitReload: the viewer's reload count when it started
  std::string window_shot;  // WindowScreenshot: written once this frame is drawn
};

void press_key(Viewer& v, const std::string& key) {
  if (key == "F12") write_capture(v);
  if (key == "Home") v.camera().home();
  if (key == "Left") v.camera().step(-1, 0);
  if (key == "Right") v.camera().step(1, 0);
  if (key == "Up") v.camera().step(0, 1);
  if (key == "Down") v.camera().step(0, -1);
  if (key != "F12") v.camera_moved();
}

// Runs the script's actions that can run now; false when it asks to quit or has ended.
bool step_script(ScriptState& s, Viewer& v, const std::string& script_file,
                 const RenderOptions& options) {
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
        press_key(v, a.text);
        break;
      case view::ScriptAction::Kind::Drag:
        if (a.pan)
          v.camera().pan(a.x, a.y);
        else
          v.camera().orbit(a.x, a.y);
        v.camera_moved();
        break;
      case view::ScriptAction::Kind::Scroll:
        v.camera().dolly(a.x);
        v.camera_moved();
        break;
      case view::ScriptAction::Kind::Click:
        if (a.x < 0 || a.y < 0 || a.x >= options.width || a.y >= options.height)
          throw Error(where + "click " + std::to_string(int(a.x)) + " " + std::to_string(int(a.y)) +
                      ": outside the " + std::to_string(options.width) + "x" +
                      std::to_string(options.height) + " image");
        autofocus(v, int(a.x), int(a.y), options.width, options.height);
        break;
      case view::ScriptAction::Kind::Hold:
        v.interacting(true);
        v.render();
        break;
      case view::ScriptAction::Kind::Release:
        v.interacting(false);
        break;
      case view::ScriptAction::Kind::Edit:
        v.text() = read_text(a.text, "the text to edit in");
        v.text_edited(false);
        v.apply_text(v.text());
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

// The controls, right of the image. True while a slider is held (the user is dragging).
bool draw_panel(Viewer& v, GLFWwindow* window, int image_w, int image_h) {
  bool busy = false;
  ImGui::SetNextWindowPos(ImVec2(float(image_w), 0.0f));
  ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), float(std::max(image_h, kMinHeight))));
  ImGui::Begin("scene", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::TextWrapped("%s", v.file().c_str());
  if (v.samples() == v.full_samples())
    ImGui::Text("frame %.1f ms, %lld lens sample%s a pixel", v.frame_ms(), v.samples(),
                v.samples() == 1 ? "" : "s");
  else
    ImGui::Text("frame %.1f ms, %lld of %lld lens samples (refining)", v.frame_ms(), v.samples(),
                v.full_samples());
  ImGui::Separator();
  for (ParamDecl& p : v.scene().params) {
    if (p.hidden) continue;
    if (!p.min || !p.max) {
      ImGui::Text("%s = %g", p.name.c_str(), p.value);
      continue;
    }
    float value = float(p.value);
    const bool changed =
        ImGui::SliderFloat(p.name.c_str(), &value, float(*p.min), float(*p.max), "%.4g");
    busy |= ImGui::IsItemActive();
    if (busy) v.interacting(true);  // this very frame draws as a drag
    if (changed) {
      try {
        v.set(p.name, std::clamp(double(value), *p.min, *p.max));
      } catch (const Error& e) {
        std::fprintf(stderr, "lfedit view: %s\n", e.what());
      }
    }
  }
  ImGui::Separator();
  ImGui::TextWrapped(
      "drag: orbit; right drag or shift+drag: pan; wheel: dolly; arrows: eye over the camera "
      "plane; Home: back; click: autofocus; F12: screenshot and .lfs");
  std::string camera = v.camera_text();  // a copy: the read-only field takes a string
  ImGui::InputTextMultiline("##camera", &camera, ImVec2(-1.0f, ImGui::GetTextLineHeight() * 4.5f),
                            ImGuiInputTextFlags_ReadOnly);
  if (ImGui::Button("copy camera")) glfwSetClipboardString(window, camera.c_str());
  if (!v.note().empty()) ImGui::TextWrapped("%s", v.note().c_str());
  ImGui::Separator();
  ImGui::Text("scene text%s", v.text_dirty() ? " (edited)" : "");
  if (ImGui::InputTextMultiline("##text", &v.text(), ImVec2(-1.0f, -ImGui::GetFrameHeight() * 1.3f),
                                ImGuiInputTextFlags_AllowTabInput))
    v.text_edited(true);
  if (ImGui::Button("apply")) v.apply_text(v.text());
  ImGui::SameLine();
  if (ImGui::Button("save")) {
    write_file_atomic(v.file(), v.text());  // the watch reloads it
    v.text_edited(false);
  }
  if (!v.error().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", v.error().c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
  return busy;
}

// The mouse over the image and the keys: the camera, autofocus. True while the user drags.
struct Pointer {
  int button = -1;       // the button of the drag under way, or -1
  double travelled = 0;  // pixels the drag has moved: a click moves under 3
  ImVec2 pressed_at;
};

bool handle_input(Viewer& v, Pointer& p, bool over_image, ImVec2 image_origin,
                  const RenderOptions& options) {
  ImGuiIO& io = ImGui::GetIO();
  bool moved = false, busy = false;
  if (p.button < 0 && over_image)
    for (int b = 0; b < 3; ++b)
      if (ImGui::IsMouseClicked(b)) {
        p.button = b;
        p.travelled = 0.0;
        p.pressed_at = io.MousePos;
      }
  if (p.button >= 0) {
    if (ImGui::IsMouseDown(p.button)) {
      const double dx = io.MouseDelta.x, dy = io.MouseDelta.y;
      if (dx != 0.0 || dy != 0.0) {
        p.travelled += std::hypot(dx, dy);
        if (p.button == 0 && !io.KeyShift)
          v.camera().orbit(dx, dy);
        else
          v.camera().pan(dx, dy);
        moved = true;
      }
      busy = p.travelled >= 3.0;
    } else {
      if (p.button == 0 && p.travelled < 3.0) {
        const int x = int(p.pressed_at.x - image_origin.x),
                  y = int(p.pressed_at.y - image_origin.y);
        if (x >= 0 && y >= 0 && x < options.width && y < options.height)
          autofocus(v, x, y, options.width, options.height);
      }
      p.button = -1;
    }
  }
  if (over_image && io.MouseWheel != 0.0f) {
    v.camera().dolly(io.MouseWheel);
    moved = busy = true;
  }
  if (!io.WantTextInput) {
    const struct {
      ImGuiKey key;
      int sx, sy;
    } arrows[] = {{ImGuiKey_LeftArrow, -1, 0},
                  {ImGuiKey_RightArrow, 1, 0},
                  {ImGuiKey_UpArrow, 0, 1},
                  {ImGuiKey_DownArrow, 0, -1}};
    for (const auto& a : arrows)
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(a.key))) {
        v.camera().step(a.sx, a.sy);
        moved = true;
      }
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home))) {
      v.camera().home();
      moved = true;
    }
  }
  if (busy) v.interacting(true);  // this very frame draws as a drag
  if (moved) v.camera_moved();
  return busy;
}

int run_view(const std::vector<std::string>& argv) {
  const Args args(argv, {"--size", "--set", "--script", "--frame-budget"}, {}, {"--set"});
  const std::string& scene_file = args.need(0, "a scene file (SCENE.lfs)");
  RenderOptions options;
  if (auto size = args.value("--size"))
    parse_size(*size, "--size", &options.width, &options.height);
  double frame_budget_ms = view::kFrameBudgetMs;
  if (auto b = args.value("--frame-budget")) {
    frame_budget_ms = parse_number(*b, "--frame-budget");
    if (!(frame_budget_ms > 0.0)) throw Error("--frame-budget must be a positive number of ms");
  }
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
  const int win_w = options.width + kPanelWidth, win_h = std::max(options.height, kMinHeight);
  session.window =
      glfwCreateWindow(win_w, win_h, ("lfedit view: " + scene_file).c_str(), nullptr, nullptr);
  if (!session.window)
    throw Error("cannot open an OpenGL 4.5 core window (" + g_glfw_error + "); 'lfedit render " +
                scene_file + " -o OUT.png' renders the scene without one");
  glfwMakeContextCurrent(session.window);
  glfwSwapInterval(script ? 0 : 1);

  Viewer viewer(scene_file, options, args.values("--set"), frame_budget_ms);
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

  bool running = true, esc_down = false, f12_down = false, over_image = false;
  ImVec2 image_origin(0.0f, 0.0f);
  Pointer pointer;
  while (running && !glfwWindowShouldClose(session.window)) {
    glfwPollEvents();
    viewer.poll_file();
    if (script) running = step_script(*script, viewer, script_file, options);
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
    image_origin = ImGui::GetCursorScreenPos();
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<uintptr_t>(texture)),
                 ImVec2(float(options.width), float(options.height)));
    over_image = ImGui::IsItemHovered();
    ImGui::End();
    ImGui::PopStyleVar();
    bool busy = draw_panel(viewer, session.window, options.width, options.height);
    if (!script) {
      busy |= handle_input(viewer, pointer, over_image, image_origin, options);
      viewer.interacting(busy);
    }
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
