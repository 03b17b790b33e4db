// `lfedit view`: its --script parser, and the window driven by scripts under Xvfb (skipped where
// xvfb-run is not installed): a screenshot is the image `lfedit render` writes, `set` is
// `render --set`, a scene that breaks keeps the last good image and says where, a fixed scene
// is rendered again. Without a display the command says so and points to `lfedit render`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "lf/geometry.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"
#include "view_camera.hpp"
#include "view_script.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;
using view::ScriptAction;

std::string parse_error(const std::string& text) {
  return error_of([&] { view::parse_view_script(text, "s.txt"); });
}

TEST(ViewScript, ParsesEveryActionWithItsLine) {
  const auto a = view::parse_view_script(
      "# a comment\n\nframes 3\nscreenshot out/a.png\nset depth 1.25\nwait-reload\nkey F12\n"
      "  key Escape  \r\nquit\nwindow-screenshot w.png\n",
      "s.txt");
  ASSERT_EQ(a.size(), 8u);
  EXPECT_EQ(a[7].kind, ScriptAction::Kind::WindowScreenshot);
  EXPECT_EQ(a[7].text, "w.png");
  EXPECT_EQ(a[0].kind, ScriptAction::Kind::Frames);
  EXPECT_EQ(a[0].frames, 3);
  EXPECT_EQ(a[0].line, 3);
  EXPECT_EQ(a[1].kind, ScriptAction::Kind::Screenshot);
  EXPECT_EQ(a[1].text, "out/a.png");
  EXPECT_EQ(a[2].kind, ScriptAction::Kind::Set);
  EXPECT_EQ(a[2].text, "depth");
  EXPECT_EQ(a[2].value, 1.25);
  EXPECT_EQ(a[3].kind, ScriptAction::Kind::WaitReload);
  EXPECT_EQ(a[4].kind, ScriptAction::Kind::Key);
  EXPECT_EQ(a[4].text, "F12");
  EXPECT_EQ(a[5].text, "Escape");
  EXPECT_EQ(a[6].kind, ScriptAction::Kind::Quit);
  EXPECT_EQ(a[6].line, 9);
}

TEST(ViewScript, ParsesTheCameraAndFocusActions) {
  const auto a = view::parse_view_script(
      "drag orbit 12 -3.5\ndrag pan -4 2\nscroll -1.5\nclick 10 7\nhold\nrelease\nkey Left\n"
      "edit t.lfs\n",
      "s.txt");
  ASSERT_EQ(a.size(), 8u);
  EXPECT_EQ(a[0].kind, ScriptAction::Kind::Drag);
  EXPECT_FALSE(a[0].pan);
  EXPECT_EQ(a[0].x, 12.0);
  EXPECT_EQ(a[0].y, -3.5);
  EXPECT_TRUE(a[1].pan);
  EXPECT_EQ(a[2].kind, ScriptAction::Kind::Scroll);
  EXPECT_EQ(a[2].x, -1.5);
  EXPECT_EQ(a[3].kind, ScriptAction::Kind::Click);
  EXPECT_EQ(a[3].y, 7.0);
  EXPECT_EQ(a[4].kind, ScriptAction::Kind::Hold);
  EXPECT_EQ(a[5].kind, ScriptAction::Kind::Release);
  EXPECT_EQ(a[6].text, "Left");
  EXPECT_EQ(a[7].kind, ScriptAction::Kind::Edit);
  EXPECT_EQ(a[7].text, "t.lfs");
}

TEST(ViewScript, ErrorsNameTheFileLineAndWhatIsWrong) {
  EXPECT_EQ(parse_error("frames 2\njump 3\n").rfind("s.txt:2: unknown action 'jump'", 0), 0u);
  EXPECT_EQ(parse_error("frames 0\n").rfind("s.txt:1: ", 0), 0u);
  EXPECT_NE(parse_error("frames 0\n").find("frames"), std::string::npos);
  EXPECT_EQ(parse_error("frames\n"), "s.txt:1: frames takes one argument: frames N");
  EXPECT_EQ(parse_error("set depth\n"), "s.txt:1: set takes two arguments: set NAME VALUE");
  EXPECT_EQ(parse_error("quit now\n"), "s.txt:1: quit takes no argument: quit");
  EXPECT_NE(parse_error("set depth deep\n").find("s.txt:1: "), std::string::npos);
  EXPECT_EQ(parse_error("key F1\n"),
            "s.txt:1: unknown key 'F1' (keys: F12, Escape, Left, Right, Up, Down, Home)");
  EXPECT_EQ(parse_error("drag spin 1 2\n"), "s.txt:1: drag takes orbit or pan, found 'spin'");
  EXPECT_EQ(parse_error("drag pan 1\n"),
            "s.txt:1: drag takes three arguments: drag orbit|pan DX DY");
  EXPECT_EQ(parse_error("hold 3\n"), "s.txt:1: hold takes no argument: hold");
  EXPECT_NE(parse_error("click 1 x\n").find("s.txt:1: "), std::string::npos);
}

// ---- the camera controls ---------------------------------------------------------------------

// Where point p shows in a w x h image from `eye` through the screen (center, right, up): the
// pixel coordinates of the language's projection (x right, y down, centres at k + 0.5).
glm::dvec2 pixel_of(const view::ViewCamera& cam, const Vec3& p, int w, int h) {
  const Vec3 e = cam.eye(), c = cam.screen_center(), r = cam.right(), u = cam.up();
  const Vec3 n = glm::cross(r, u);
  const double t = glm::dot(c - e, n) / glm::dot(p - e, n);
  const Vec3 on = e + t * (p - e) - c;
  const double a = glm::dot(on, r) / glm::dot(r, r), b = glm::dot(on, u) / glm::dot(u, u);
  return {(a + 1.0) / 2.0 * w, (1.0 - b) / 2.0 * h};
}

ProjectionView base_view() {
  ProjectionView v;
  v.found = true;
  v.eye = Vec3(0.01, 0.0, 0.0);
  v.screen_center = Vec3(0.0, -0.05, -1.2);
  v.screen_right = Vec3(0.4, 0.0, 0.0);
  v.screen_up = Vec3(0.0, 0.4, 0.0);
  return v;
}

TEST(ViewCamera, PanMovesThePivotsPointWithTheMouse) {
  view::ViewCamera cam;
  cam.reset(base_view(), 0.01, 200, 160);
  const Vec3 pivot = cam.pivot();  // the screen's centre
  const glm::dvec2 before = pixel_of(cam, pivot, 200, 160);
  cam.pan(17.0, -9.0);
  // The world point that was at the pivot follows the mouse by the drag, in pixels.
  const glm::dvec2 after = pixel_of(cam, pivot, 200, 160);
  EXPECT_NEAR(after.x - before.x, 17.0, 1e-9);
  EXPECT_NEAR(after.y - before.y, -9.0, 1e-9);
  // And the pivot moved with the view: it is at the image's centre again.
  const glm::dvec2 centre = pixel_of(cam, cam.pivot(), 200, 160);
  EXPECT_NEAR(centre.x, before.x, 1e-9);
  EXPECT_NEAR(centre.y, before.y, 1e-9);
}

TEST(ViewCamera, OrbitAndDollyKeepThePivotInTheMiddle) {
  view::ViewCamera cam;
  cam.reset(base_view(), 0.01, 200, 160, 40.0);
  const double d0 = glm::length(cam.pivot() - cam.eye());
  const glm::dvec2 centre = pixel_of(cam, cam.pivot(), 200, 160);
  cam.orbit(50.0, 0.0);  // a quarter of the width: 10 degrees about the up axis
  EXPECT_NEAR(glm::length(cam.pivot() - cam.eye()), d0, 1e-12);
  const glm::dmat3 turned(cam.motion());
  EXPECT_NEAR(glm::degrees(std::acos((turned[0][0] + turned[1][1] + turned[2][2] - 1.0) / 2.0)),
              10.0, 1e-9);
  cam.orbit(-20.0, 35.0);
  EXPECT_NEAR(glm::length(cam.pivot() - cam.eye()), d0, 1e-12);
  glm::dvec2 now = pixel_of(cam, cam.pivot(), 200, 160);
  EXPECT_NEAR(now.x, centre.x, 1e-9);
  EXPECT_NEAR(now.y, centre.y, 1e-9);
  cam.dolly(3.0);
  EXPECT_NEAR(glm::length(cam.pivot() - cam.eye()), d0 * std::pow(0.9, 3.0), 1e-12);
  now = pixel_of(cam, cam.pivot(), 200, 160);
  EXPECT_NEAR(now.x, centre.x, 1e-9);
  // The motion stays rigid after many turns.
  for (int k = 0; k < 2000; ++k) cam.orbit(0.7, -0.3);
  const glm::dmat3 r(cam.motion());
  const glm::dmat3 g = glm::transpose(r) * r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(g[i][j], i == j ? 1.0 : 0.0, 1e-12);
  EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
}

TEST(ViewCamera, ArrowsStepTheEyeOverTheCameraPlaneAndHomeGoesBack) {
  view::ViewCamera cam;
  cam.reset(base_view(), 0.01, 200, 160);
  cam.step(1, 0);
  cam.step(1, 0);
  cam.step(0, -1);
  const Vec3 moved = cam.eye() - base_view().eye;
  EXPECT_NEAR(moved.x, 0.02, 1e-15);
  EXPECT_NEAR(moved.y, -0.01, 1e-15);
  EXPECT_NEAR(moved.z, 0.0, 1e-15);
  EXPECT_TRUE(cam.moved());
  cam.home();
  EXPECT_FALSE(cam.moved());
  EXPECT_EQ(cam.motion(), Mat4(1.0));
  EXPECT_EQ(cam.pivot(), base_view().screen_center);
}

TEST(ViewCamera, TheDragsLensCountSettlesWithinTheBudget) {
  // The still frame's estimate: 32 samples in 160 ms is 5 ms a sample, 10 fit 50 ms: capped at 8.
  EXPECT_EQ(view::drag_lens_limit(160.0, 32, 8), 8);
  EXPECT_EQ(view::drag_lens_limit(800.0, 32, 8), 2);
  EXPECT_EQ(view::drag_lens_limit(800.0, 96, 24), 2);  // three sums a pixel share the budget
  EXPECT_EQ(view::drag_lens_limit(5000.0, 32, 8), 1);
  EXPECT_EQ(view::drag_lens_limit(0.0, 32, 8), 8);  // no still frame timed yet
  // --frame-budget: a larger budget fits more, a smaller fewer.
  EXPECT_EQ(view::drag_lens_limit(800.0, 32, 8, 1e9), 8);
  EXPECT_EQ(view::drag_lens_limit(800.0, 32, 8, 200.0), 8);
  EXPECT_EQ(view::drag_lens_limit(160.0, 32, 8, 10.0), 2);
  EXPECT_EQ(view::next_drag_lens_limit(8, 5000.0, 1e9), 8);
  // Frame by frame under a cost of 30 ms plus 6 ms a sample: down from 8 (78 ms) to 5 (60 ms),
  // then 4 (54 ms, within a tenth over 50), where it stays.
  int limit = 8;
  std::vector<int> seen;
  for (int k = 0; k < 20; ++k) {
    limit = view::next_drag_lens_limit(limit, 30.0 + 6.0 * limit);
    seen.push_back(limit);
  }
  EXPECT_EQ(seen[0], 5);
  EXPECT_EQ(seen[1], 4);
  EXPECT_EQ(limit, 4);
  // A cheap frame climbs one sample a frame.
  EXPECT_EQ(view::next_drag_lens_limit(3, 20.0), 4);
  // Never below 1 or above 8.
  EXPECT_EQ(view::next_drag_lens_limit(1, 1000.0), 1);
  EXPECT_EQ(view::next_drag_lens_limit(8, 1.0), 8);
}

// ---- the window, under Xvfb ---------------------------------------------------------------------

bool have_xvfb() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

// Appended piece by piece: GCC 12 misreports "literal" + std::string as an overlapping memcpy.
std::string q(const fs::path& p) {
  std::string s = "'";
  s.append(p.string()).append("'");
  return s;
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

// Replaces `file` as an editor that saves by rename does: a new file, renamed over the old.
void save_by_rename(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".new";
  write_text(tmp, text);
  fs::rename(tmp, file);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A 5x5 capture of the synthetic spheres and a refocus scene over it whose focal depth is a
// param: the window's sliders and `set` have something to change.
fs::path refocus_scene(const fs::path& dir, double depth = 1.0) {
  if (!fs::exists(dir / "s.lf")) {
    CaptureOptions c;
    c.rows = c.cols = 5;
    c.spacing = 0.02;
    c.width = c.height = 32;
    const Capture cap = render_capture(synth_spheres(), c);
    write_lightfield(dir / "s.lf", cap.info, cap.views);
  }
  std::ostringstream s;
  s << "lightfield s = load(\"s.lf\")\n"
    << "param depth = " << depth << " in [0.5, 3]\n"
    << "lens aperture = disk(center: (0, 0, 0), right: (0.04, 0, 0), up: (0, 0.04, 0), "
       "samples: 12)\n"
    << "plane focal = plane(center: (0, 0, -depth), right: (0.4 * depth, 0, 0), up: (0, 0.4 * "
       "depth, 0))\n"
    << "render sum(i in aperture) project(i, focal, s)\n";
  write_text(dir / "s.lfs", s.str());
  return dir / "s.lfs";
}

// A 7x7 capture of the spheres, 3 cm apart, views of 64x64, and the same refocus over it: a
// baseline wide enough for autofocus to tell the two spheres' depths apart.
fs::path focus_scene(const fs::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 7;
  c.spacing = 0.03;
  c.width = c.height = 64;
  const Capture cap = render_capture(synth_spheres(), c);
  write_lightfield(dir / "s.lf", cap.info, cap.views);
  return refocus_scene(dir);
}

// The sanitized runs preload a helper into the test processes (tests/sanitize/keep_modules.cpp):
// it goes to lfedit, not to xvfb-run and the X server it starts.
std::string xvfb(const std::string& args) {
  const char* preload = std::getenv("LD_PRELOAD");
  std::string cmd;
  if (preload && *preload) cmd += "env -u LD_PRELOAD ";
  cmd += "xvfb-run -a -s '-screen 0 1024x768x24' ";
  if (preload && *preload) cmd.append("env LD_PRELOAD='").append(preload).append("' ");
  cmd.append("'").append(LFEDIT_EXE).append("' ").append(args);
  return cmd;
}

Image render_of(const fs::path& scene, const fs::path& out, const std::string& extra = "") {
  const auto r = run_lfedit("render " + q(scene) + " -o " + q(out) + " --size 48x40 " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_image(out);
}

TEST(ViewWindow, AFrameBudgetThatIsNotAPositiveNumberIsRefused) {
  const fs::path dir = scratch_dir();
  const fs::path scene = refocus_scene(dir);
  for (const char* bad : {"0", "-5", "fast"}) {
    const auto r = run_lfedit("view " + q(scene) + " --frame-budget " + bad);
    EXPECT_EQ(r.exit_code, 1) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("--frame-budget"), std::string::npos) << bad << "\n" << r.output;
  }
}

TEST(ViewWindow, WithoutADisplayItSaysSoAndPointsToRender) {
  const fs::path dir = scratch_dir();
  const fs::path scene = refocus_scene(dir);
  const std::string cmd = "env -u DISPLAY -u WAYLAND_DISPLAY '" + std::string(LFEDIT_EXE) +
                          "' view " + q(scene) + " > " + q(dir / "log") + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string log = read_text(dir / "log");
  EXPECT_EQ(log.rfind("lfedit view: no display to open a window on", 0), 0u) << log;
  EXPECT_NE(log.find("'lfedit render " + scene.string() + " -o OUT.png'"), std::string::npos)
      << log;
}

TEST(ViewWindow, ScreenshotIsTheRenderAndSetIsRenderSet) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = scratch_dir();
  const fs::path scene = refocus_scene(dir);
  write_text(dir / "script", "frames 2\nscreenshot " + (dir / "a.png").string() +
                                 "\nset depth 2.25\nframes 1\n" + "screenshot " +
                                 (dir / "b.png").string() + "\nquit\n");
  const std::string cmd = xvfb("view " + q(scene) + " --size 48x40 --script " + q(dir / "script")) +
                          " > " + q(dir / "log") + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir / "log");
  const Image a = read_image(dir / "a.png"), b = read_image(dir / "b.png");
  ASSERT_EQ(a.width, 48);
  ASSERT_EQ(a.height, 40);
  const Image want_a = render_of(scene, dir / "ra.png");
  const Image want_b = render_of(scene, dir / "rb.png", "--set depth=2.25");
  EXPECT_GE(psnr_rgba(a, want_a), 40.0);
  EXPECT_GE(psnr_rgba(b, want_b), 40.0);
  EXPECT_LT(psnr_rgba(a, b), 40.0) << "the param changed nothing";
  std::printf("[ view     ] screenshot vs render %.1f dB, after set vs render --set %.1f dB\n",
              psnr_rgba(a, want_a), psnr_rgba(b, want_b));
}

// Waits for `file` to appear (the window writes it); false after `seconds`.
bool wait_for(const fs::path& file, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(file)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST(ViewWindow, ABrokenSceneKeepsTheLastImageAndSaysWhereAndTheFixIsRenderedAgain) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = scratch_dir();
  const fs::path scene = refocus_scene(dir);
  const std::string good = read_text(scene);
  write_text(dir / "script", "frames 2\nscreenshot " + (dir / "a.png").string() +
                                 "\nwait-reload\nframes 1\nscreenshot " + (dir / "b.png").string() +
                                 "\nwait-reload\nframes 1\n" + "screenshot " +
                                 (dir / "c.png").string() + "\nquit\n");
  const std::string cmd = "(" +
                          xvfb("view " + q(scene) + " --size 48x40 --script " + q(dir / "script")) +
                          " > " + q(dir / "log") + " 2>&1; echo $? > " + q(dir / "rc") + ") &";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_TRUE(wait_for(dir / "a.png", 60.0)) << read_text(dir / "log");
  // Line 5 names a light field that does not exist: an error at 5:...
  std::string broken = good;
  broken.replace(broken.rfind("focal, s)"), 9, "focal, flowr)");
  save_by_rename(scene, broken);
  ASSERT_TRUE(wait_for(dir / "b.png", 60.0)) << read_text(dir / "log");
  // The fix, with another focal depth as the file's default (written in place this time: the
  // window waits for the file to stay the same a moment before reading it).
  std::string fixed = good;
  fixed.replace(fixed.find("depth = 1 "), 10, "depth = 1.75 ");
  write_text(scene, fixed);
  ASSERT_TRUE(wait_for(dir / "rc", 60.0)) << read_text(dir / "log");
  EXPECT_EQ(read_text(dir / "rc"), "0\n") << read_text(dir / "log");
  const std::string log = read_text(dir / "log");
  EXPECT_NE(log.find("lfedit view: " + scene.string() + ":5:"), std::string::npos) << log;
  EXPECT_NE(log.find(": error: "), std::string::npos) << log;
  const Image a = read_image(dir / "a.png"), b = read_image(dir / "b.png");
  const Image c = read_image(dir / "c.png");
  EXPECT_EQ(max_abs_diff(a, b), 0.0f) << "the last good image stays while the scene is broken";
  const Image want_c = render_of(scene, dir / "rc.png");
  EXPECT_GE(psnr_rgba(c, want_c), 40.0);
  EXPECT_LT(psnr_rgba(a, c), 40.0) << "the fixed file's own default was not taken";
}

// Runs `lfedit view` on `scene` with `script` from the working folder dir/cwd (the script's
// relative paths land there; F12 writes beside the scene); the log's text.
std::string run_view_script(const fs::path& dir, const fs::path& scene, const std::string& script,
                            const std::string& extra = "") {
  write_text(dir / "script", script);
  fs::create_directories(dir / "cwd");
  const std::string cmd =
      "cd " + q(dir / "cwd") + " && " +
      xvfb("view " + q(scene) + " --size 48x40 --script " + q(dir / "script") + extra) + " > " +
      q(dir / "log") + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir / "log");
  return read_text(dir / "log");
}

TEST(ViewWindow, TheCameraMovesAndF12WritesTheSceneThatRendersWhatItShows) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = scratch_dir();
  const fs::path scene = refocus_scene(dir);
  run_view_script(dir, scene,
                  "key Right\nkey Up\ndrag orbit 12 -5\ndrag pan 3 2\nscroll 1\n"
                  "screenshot moved.png\nkey F12\nkey Home\nscreenshot home.png\nquit\n");
  const Image moved = read_image(dir / "cwd" / "moved.png");
  const Image home = read_image(dir / "cwd" / "home.png");
  EXPECT_FALSE(fs::exists(dir / "cwd" / "view-1.lfs")) << "F12 wrote into the working folder";
  EXPECT_EQ(max_abs_diff(moved, read_image(dir / "view-1.png")), 0.0f);
  const std::string lfs = read_text(dir / "view-1.lfs");
  EXPECT_NE(lfs.find("\ncamera translate("), std::string::npos) << lfs;
  EXPECT_NE(lfs.find("render sum(i in aperture) project(i, focal, s)"), std::string::npos) << lfs;
  // The written scene renders what the window showed; Home is the scene's own view again.
  const Image again = render_of(dir / "view-1.lfs", dir / "again.png");
  EXPECT_GE(psnr_rgba(moved, again), 40.0);
  EXPECT_GE(psnr_rgba(home, render_of(scene, dir / "plain.png")), 40.0);
  EXPECT_LT(psnr_rgba(moved, home), 30.0) << "the camera did not move";
  std::printf("[ view     ] moved camera vs render of its F12 scene %.1f dB\n",
              psnr_rgba(moved, again));
}

TEST(ViewWindow, AClickFocusesADragDrawsFewLensSamplesAndThePaneApplies) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = scratch_dir();
  const fs::path scene = focus_scene(dir);
  const std::string before = read_text(scene);
  // The pane's text: the same scene with a wider aperture and another default depth.
  std::string other = before;
  other.replace(other.find("depth = 1 "), 10, "depth = 0.8 ");
  other.replace(other.find("samples: 12"), 11, "samples: 20");
  write_text(dir / "other.lfs", other);
  const std::string log =
      run_view_script(dir, scene,
                      "click 15 17\nscreenshot focused.png\nclick 30 21\nhold\nset depth 2\n"
                      "screenshot rough.png\nrelease\nscreenshot full.png\nedit ../other.lfs\n"
                      "screenshot pane.png\nquit\n",
                      // A budget no frame exceeds: a held frame draws 8 samples a sum however
                      // loaded the machine (the budget's arithmetic: ViewCamera tests above).
                      " --frame-budget 1e9");
  // The depth each click should find: where the pixel's ray from the lens centre meets the
  // synthetic spheres, along the view's axis.
  const SynthScene truth = synth_spheres();
  auto true_depth = [&](int x, int y) {
    const Vec3 dir_(((x + 0.5) / 48 * 2 - 1) * 0.4, (1 - (y + 0.5) / 40 * 2) * 0.4, -1.0);
    return truth.depth(Ray{Vec3(0.0), dir_}) / glm::length(dir_);
  };
  double found[2] = {0, 0};
  size_t at = 0;
  for (double& f : found) {
    at = log.find("lfedit view: autofocus at (", at);
    ASSERT_NE(at, std::string::npos) << log;
    const size_t value = log.find("depth = ", at);
    ASSERT_NE(value, std::string::npos) << log;
    f = std::strtod(log.c_str() + value + 8, nullptr);
    ++at;
  }
  EXPECT_NEAR(found[0], true_depth(15, 17), 0.05 * true_depth(15, 17)) << log;
  EXPECT_NEAR(found[1], true_depth(30, 21), 0.05 * true_depth(30, 21)) << log;
  std::printf("[ view     ] autofocus depth %.4f (truth %.4f), %.4f (truth %.4f)\n", found[0],
              true_depth(15, 17), found[1], true_depth(30, 21));
  char set[64];
  std::snprintf(set, sizeof set, "--set depth=%.17g", found[0]);
  EXPECT_GE(
      psnr_rgba(read_image(dir / "cwd" / "focused.png"), render_of(scene, dir / "rf.png", set)),
      40.0);
  // While held: 8 of the 12 lens samples, as `render --lens-samples 8` draws them; let go: all.
  const Image rough = read_image(dir / "cwd" / "rough.png");
  const Image full = read_image(dir / "cwd" / "full.png");
  EXPECT_GE(psnr_rgba(rough, render_of(scene, dir / "r8.png", "--set depth=2 --lens-samples 8")),
            40.0);
  EXPECT_GE(psnr_rgba(full, render_of(scene, dir / "r12.png", "--set depth=2")), 40.0);
  EXPECT_LT(psnr_rgba(rough, full), 60.0) << "the held frames drew every sample";
  // The pane's text is applied (its own default depth) and the file is left as it was.
  EXPECT_GE(
      psnr_rgba(read_image(dir / "cwd" / "pane.png"), render_of(dir / "other.lfs", dir / "ro.png")),
      40.0);
  EXPECT_EQ(read_text(scene), before);
}

}  // namespace
}  // namespace lf::test
