// Renders in bounded passes and the render timeout (RenderOptions::timeout_seconds, `lfedit
// render --timeout`): the deadline and its watchdog on their own; a frame drawn in many passes
// equals the frame drawn in one (the general program with a GLSL body, the direct path); a slow
// but finite GLSL body stops between passes, naming the pass; the CPU backend stops between
// tiles; and the program, given a GLSL body that never ends, exits with code 1, the message and
// no output within seconds.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <thread>

#include "eval_support.hpp"
#include "render_deadline.hpp"

namespace lf::test {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- the deadline and the watchdog ----------------------------------------------------------

TEST(RenderDeadline, ThrowsBeforeThePassThatFindsItPassedAndNamesIt) {
  RenderOptions o;
  o.timeout_seconds = 0.3;
  detail::RenderDeadline d(o, "/x/s.lfs", "pass", "a hint");
  EXPECT_TRUE(d.limited());
  d.begin_pass(1, 4);  // at once: well within the limit
  d.end_pass();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(error_of([&] { d.begin_pass(2, 4); }),
            "/x/s.lfs: render did not finish within 0.3 s (pass 2 of 4); a hint");
  // A restart gives the whole time again.
  d.restart();
  EXPECT_NO_THROW(d.begin_pass(2, 4));
  d.end_pass();
  // No limit: never throws.
  RenderOptions none;
  detail::RenderDeadline unlimited(none, "/x/s.lfs", "pass", "");
  EXPECT_FALSE(unlimited.limited());
  EXPECT_NO_THROW(unlimited.begin_pass(7, 9));
  EXPECT_EQ(detail::describe_seconds(600), "600 s");
  EXPECT_EQ(detail::describe_seconds(0.25), "0.25 s");
  EXPECT_EQ(detail::hang_grace_seconds(2), 1.0);
  EXPECT_EQ(detail::hang_grace_seconds(600), 10.0);
}

TEST(RenderDeadline, WatchdogCallsOnHangOnlyForAPassStillRunningAfterTheGrace) {
  std::mutex m;
  std::vector<std::string> calls;
  RenderOptions o;
  o.timeout_seconds = 0.2;  // grace: 1 s
  o.on_hang = [&](const std::string& message) {
    std::lock_guard<std::mutex> lock(m);
    calls.push_back(message);
  };
  {
    // A pass that ends before the grace is up: no call, and the next pass throws instead.
    detail::RenderDeadline d(o, "s.lfs", "pass", "");
    d.begin_pass(1, 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    d.end_pass();
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    EXPECT_NE(error_of([&] { d.begin_pass(2, 2); }).find("(pass 2 of 2)"), std::string::npos);
  }
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_TRUE(calls.empty());
  }
  // A pass that never returns (here: until the call, or 3 s): the watchdog calls once, with
  // its number.
  const auto t0 = Clock::now();
  detail::RenderDeadline d(o, "s.lfs", "pass", "a GLSL body may loop without end");
  d.begin_pass(3, 5);
  for (int i = 0; i < 300; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::lock_guard<std::mutex> lock(m);
    if (!calls.empty()) break;
  }
  const double waited = seconds_since(t0);
  d.end_pass();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0],
            "s.lfs: render did not finish within 0.2 s (pass 3 of 5); a GLSL body may loop "
            "without end");
  EXPECT_GE(waited, 1.15);  // the deadline (0.2 s) and the grace (1 s)
}

// ---- the GPU: bands equal one pass; a slow body stops between passes --------------------------

std::shared_ptr<LightField> capture(int grid, int res) {
  return synthetic_lightfield(synth_spheres(), grid, res, ColorSpace::Srgb);
}

const char* kDecl =
    "lightfield S = load(\"/mem/s.lf\")\n"
    "param z = 0.9 in [0.1, 10]\n"
    "plane st = plane(center: (0, 0, -z), right: (0.5 * z, 0, 0), up: (0, 0.5 * z, 0))\n";

// A GLSL apply function with a loop whose trip count comes from the texels (the compiler cannot
// know it) and whose result is used: `n` rounds of sines. Finite.
std::string slow_apply(int rounds) {
  return "glsl apply slow(vec4 a, vec4 b) {\n"
         "  vec4 c = a + 0.5 * b;\n"
         "  float n = " +
         std::to_string(rounds) +
         ".0 * (1.0 + step(2.0, a.a));\n"  // a.a <= 1: n rounds
         "  for (float i = 0.0; i < n; i += 1.0) {\n"
         "    c = sin(c * 1.37 + 0.25); c = sin(c * 1.41 + 0.5); c = sin(c * 1.29 + 0.75);\n"
         "    c = sin(c * 1.33 + 0.1); c = sin(c * 1.47 + 0.2); c = sin(c * 1.31 + 0.3);\n"
         "  }\n"
         "  return a * (0.75 + 0.25 * c.x) + 1e-30 * c;\n"
         "}\n";
}

struct Drawn {
  Image image;
  RenderStats stats;
};

Drawn draw(const std::string& text, const LightFieldMap& lfs, RenderOptions o) {
  o.quiet = true;
  Drawn d;
  d.image = render_scene_text(text, "/mem/t.lfs", lfs, o, &d.stats);
  return d;
}

RenderOptions gpu_options(int w, int h) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.backend = Backend::Gpu;
  return o;
}

class GpuPasses : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { lfs_ = new LightFieldMap{{"/mem/s.lf", capture(5, 32)}}; }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;
};
LightFieldMap* GpuPasses::lfs_ = nullptr;

TEST_F(GpuPasses, GlslProgramDrawnInBandsEqualsOnePass) {
  // 96 x 80 pixels: tiles of 16 x 16 beyond 256 pixels a pass (6 x 5 of them, the last column
  // and row whole), one pass with room for the frame.
  const std::string text = std::string(kDecl) + slow_apply(3) +
                           "render apply(slow, project((0.01, 0, 0), st, S), project(S))\n";
  RenderOptions one = gpu_options(96, 80);
  one.max_glsl_pixels_per_pass = 1LL << 30;
  RenderOptions bands = one;
  bands.max_glsl_pixels_per_pass = 256;
  bands.timeout_seconds = 120;  // the deadline is checked (and far)
  const Drawn a = draw(text, *lfs_, one), b = draw(text, *lfs_, bands);
  EXPECT_EQ(a.stats.passes, 1);
  EXPECT_EQ(b.stats.passes, 6 * 5);
  EXPECT_EQ(max_abs_diff(a.image, b.image), 0.0f);  // each pixel drawn once, the same way
  double alpha = 0.0;
  for (const auto& p : a.image.pixels) alpha += p.a;
  EXPECT_GT(alpha / double(a.image.pixels.size()), 0.05);  // not an empty picture
  // The default: a 512 x 256 GLSL frame is two passes of 256 x 256.
  EXPECT_EQ(RenderOptions{}.max_glsl_pixels_per_pass, 65536);
  // A GLSL body under a sum: tiles and lens chunks at once, the same sums in another order.
  const std::string sum = std::string(kDecl) + slow_apply(1) +
                          "render sum(i in cameras(S)) apply(slow, project(i, st, S), "
                          "project(S))\n";
  RenderOptions chunks = bands;
  chunks.max_samples_per_draw = 7 * 2 * 16 * 16;  // 7 of the 25 samples (2 rays each) a draw
  chunks.direct_path = false;
  const Drawn c = draw(sum, *lfs_, one), d = draw(sum, *lfs_, chunks);
  EXPECT_EQ(c.stats.passes, 1);
  EXPECT_EQ(d.stats.passes, 6 * 5 * 4);
  EXPECT_LE(max_abs_diff(c.image, d.image), 1e-6f);
}

TEST_F(GpuPasses, DirectPathDrawnInPassesWithADeadlineEqualsOnePass) {
  const std::string text = std::string(kDecl) + "render sum(i in cameras(S)) project(i, st, S)\n";
  RenderOptions one = gpu_options(128, 128);
  RenderOptions split = one;
  split.max_samples_per_draw = 1;  // tiles of 64 x 64, one tap a draw: 4 x 25 passes
  split.timeout_seconds = 120;
  const Drawn a = draw(text, *lfs_, one), b = draw(text, *lfs_, split);
  EXPECT_EQ(a.stats.taps_per_pixel, 25);  // the direct path drew both
  EXPECT_EQ(b.stats.taps_per_pixel, 25);
  EXPECT_EQ(a.stats.passes, 1);
  EXPECT_EQ(b.stats.passes, 4 * 25);
  EXPECT_LE(max_abs_diff(a.image, b.image), 1e-5f);
  // And a timeout that is not reached changes nothing on one pass.
  RenderOptions timed = one;
  timed.timeout_seconds = 120;
  EXPECT_EQ(max_abs_diff(draw(text, *lfs_, timed).image, a.image), 0.0f);
}

TEST_F(GpuPasses, SlowFiniteGlslBodyStopsBetweenPassesNamingThePass) {
  // 128 x 128 pixels in 64 passes of 16 x 16, each some 40 ms on llvmpipe (2 cores).
  const std::string text = std::string(kDecl) + slow_apply(8000) +
                           "render apply(slow, project((0.01, 0, 0), st, S), project(S))\n";
  RenderOptions o = gpu_options(128, 128);
  o.max_glsl_pixels_per_pass = 256;
  o.timeout_seconds = 0.75;
  const auto t0 = Clock::now();
  std::string e;
  try {
    draw(text, *lfs_, o);
    // A fast GPU may draw it all in time: then there is nothing to stop.
    const double took = seconds_since(t0);
    ASSERT_LT(took, 0.75 + 1.0) << "finished after the deadline without an error";
    GTEST_SKIP() << "this device drew the 64 passes in " << took << " s, within the timeout";
  } catch (const Error& err) {
    e = err.what();
  }
  const double took = seconds_since(t0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      e, m,
      std::regex(R"(^/mem/t\.lfs: render did not finish within 0\.75 s \(pass ([0-9]+) of 64\); )"
                 R"(a GLSL body may loop without end$)")))
      << e;
  const int k = std::stoi(m[1]);
  EXPECT_GE(k, 1);
  EXPECT_LT(k, 64);             // it stopped before the end
  EXPECT_LT(took, 0.75 + 1.0);  // at the first pass after the deadline, not at the end
  std::printf("[ stopped  ] before pass %d of 64 after %.2f s\n", k, took);
}

// ---- the CPU backend stops between tiles -------------------------------------------------------

TEST(CpuTimeout, StopsBetweenTilesNamingTheTileAndOtherwiseChangesNothing) {
  LightFieldMap lfs = {{"/mem/s.lf", capture(5, 32)}};
  // 1024 lens samples a pixel of 512 x 512: some 2.7 10^8 rays, many seconds on two cores, in
  // 256 tiles of some 10^6 rays each.
  const std::string slow =
      std::string(kDecl) +
      "render sum(i in disk(center: (0, 0, 0), right: (0.04, 0, 0), up: (0, 0.04, 0), samples: "
      "1024)) project(i, st, S)\n";
  // One tile's time on this machine (a 32 x 32 render is one tile), so that "soon after the
  // deadline" holds on a slow or instrumented build too: the workers finish the tiles they hold.
  RenderOptions one;
  one.width = one.height = 32;
  one.backend = Backend::Cpu;
  const auto t1 = Clock::now();
  draw(slow, lfs, one);
  const double tile_s = seconds_since(t1);
  RenderOptions o;
  o.width = o.height = 512;
  o.backend = Backend::Cpu;
  o.timeout_seconds = 0.3;
  const auto t0 = Clock::now();
  const std::string e = error_of([&] { draw(slow, lfs, o); });
  const double took = seconds_since(t0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      e, m,
      std::regex(R"(^/mem/t\.lfs: render did not finish within 0\.3 s \(tile ([0-9]+) of 256\); )"
                 R"(a longer timeout \(0: none\) lets it finish$)")))
      << e;
  EXPECT_LT(std::stoi(m[1]), 256);            // before the end,
  EXPECT_LT(took, 0.3 + 2.0 * tile_s + 1.0);  // at the tiles after the deadline
  EXPECT_LT(took, 0.5 * 256.0 * tile_s / 2.0 + 1.0) << "one tile: " << tile_s << " s";
  // A render within its timeout is the render without one.
  const std::string quick = std::string(kDecl) + "render sum(i in cameras(S)) project(i, st, S)\n";
  RenderOptions a;
  a.width = a.height = 40;
  a.backend = Backend::Cpu;
  RenderOptions b = a;
  b.timeout_seconds = 120;
  EXPECT_EQ(max_abs_diff(draw(quick, lfs, a).image, draw(quick, lfs, b).image), 0.0f);
  // Bad values are refused.
  RenderOptions bad = a;
  bad.timeout_seconds = -1;
  EXPECT_NE(error_of([&] { draw(quick, lfs, bad); }).find("timeout"), std::string::npos);
}

// ---- lfedit render --timeout ------------------------------------------------------------------

struct BoundedRun {
  int exit_code = -1;  // -1: ended by a signal
  std::string output;
  double seconds = 0.0;
};

// Runs the built lfedit under a 60 s backstop (SIGKILL: exit code 137), so that a watchdog that
// failed shows as a failure rather than a hung test.
BoundedRun run_bounded(const std::string& args) {
  const std::string cmd = std::string("timeout -s KILL 60 '") + LFEDIT_EXE + "' " + args + " 2>&1";
  BoundedRun r;
  const auto t0 = Clock::now();
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.seconds = seconds_since(t0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::filesystem::path write_file(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

std::filesystem::path lightfield_on_disk(const std::filesystem::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 3;
  c.width = c.height = 16;
  Capture cap = render_capture(synth_spheres(), c);
  write_lightfield(dir / "s.lf", cap.info, cap.views);
  return dir / "s.lf";
}

// The names in `dir` (hidden ones too: a temporary output is ".NAME.tmp-PID-N.EXT").
std::set<std::string> names_in(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

const char* kDiskDecl =
    "lightfield S = load(\"s.lf\")\n"
    "plane st = plane(center: (0, 0, -0.9), right: (0.45, 0, 0), up: (0, 0.45, 0))\n";

TEST(CliTimeout, GlslLoopWithoutEndExitsWithCodeOneTheMessageAndNoOutput) {
  const auto dir = scratch_dir();
  lightfield_on_disk(dir);
  // The loop's condition holds for every texel (alpha <= 1, n >= 0) but the compiler cannot
  // know it, and its result is used. (llvmpipe stops any shader's loops after 65535 rounds in
  // all; each round here is heavy enough that a pixel would take minutes all the same.)
  std::string body =
      "glsl apply spin(vec4 a, vec4 b) {\n  vec4 c = a + b;\n  float n = 0.0;\n"
      "  while (n >= a.a - 1.0) {\n";
  for (int k = 0; k < 16; ++k)
    body += "    c = sin(c * 1.3" + std::to_string(k % 10) + " + 0.1);\n";
  body += "    n += 1.0;\n  }\n  return c;\n}\n";
  const auto scene = write_file(dir / "loop.lfs",
                                std::string(kDiskDecl) + body +
                                    "render apply(spin, project((0, 0, 0), st, S), project(S))\n");
  const auto out = dir / "out.png";
  const auto before = names_in(dir);
  const BoundedRun r = run_bounded("render " + quoted(scene) + " -o " + quoted(out) +
                                   " --size 512x256 --timeout 2 --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // not a signal, not the backstop's kill
  EXPECT_LT(r.seconds, 10.0) << r.output;
  EXPECT_NE(r.output.find("lfedit render: " + scene.string() +
                          ": render did not finish within 2 s (pass 1 of 2); a GLSL body may "
                          "loop without end"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(names_in(dir), before);  // no temporary file either
}

TEST(CliTimeout, LongFiniteRenderWithATinyTimeoutStopsBetweenPasses) {
  const auto dir = scratch_dir();
  lightfield_on_disk(dir);
  // 1024 x 1024 pixels of a slow GLSL body: 16 passes of 256 x 256 by default, each about 0.2 s
  // on llvmpipe (2 cores, quiet), less than the watchdog's grace (1 s), and some 3 s in all: the
  // render stops between two passes, before the last has begun or before it has started the
  // one after it. Start-up takes some 0.4 s of the second.
  const std::string text = std::string(kDiskDecl) + slow_apply(120) +
                           "render apply(slow, project((0.01, 0, 0), st, S), project(S))\n";
  const auto scene = write_file(dir / "slow.lfs", text);
  const auto out = dir / "out.png";
  const auto before = names_in(dir);
  const BoundedRun r = run_bounded("render " + quoted(scene) + " -o " + quoted(out) +
                                   " --size 1024x1024 --timeout 1 --quiet");
  if (r.exit_code == 0) GTEST_SKIP() << "this device drew it within 1 s";
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.output, m,
      std::regex(R"(slow\.lfs: render did not finish within 1 s \(pass ([0-9]+) of 16\); )"
                 R"(a GLSL body may loop without end)")))
      << r.output;
  EXPECT_LE(std::stoi(m[1]), 16) << r.output;  // pass K had not started
  std::printf("[ stopped  ] before pass %s of 16, %.2f s in all\n", m[1].str().c_str(), r.seconds);
  EXPECT_LT(r.seconds, 10.0);
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(names_in(dir), before);
}

TEST(CliTimeout, RenderWithinItsTimeoutEqualsTheRenderWithout) {
  const auto dir = scratch_dir();
  lightfield_on_disk(dir);
  const auto scene =
      write_file(dir / "ok.lfs", std::string(kDiskDecl) + slow_apply(2) +
                                     "render apply(slow, sum(i in cameras(S)) project(i, st, S), "
                                     "project(S))\n");
  const std::string base = "render " + quoted(scene) + " --size 64x48 --quiet -o ";
  const BoundedRun plain = run_bounded(base + quoted(dir / "plain.exr"));
  const BoundedRun timed = run_bounded(base + quoted(dir / "timed.exr") + " --timeout 30");
  const BoundedRun none = run_bounded(base + quoted(dir / "none.exr") + " --timeout 0");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  ASSERT_EQ(timed.exit_code, 0) << timed.output;
  ASSERT_EQ(none.exit_code, 0) << none.output;
  const Image a = read_image(dir / "plain.exr");
  EXPECT_EQ(max_abs_diff(a, read_image(dir / "timed.exr")), 0.0f);
  EXPECT_EQ(max_abs_diff(a, read_image(dir / "none.exr")), 0.0f);
  // A bad value names the option (parse_number refuses text and infinities for every option).
  const BoundedRun bad = run_bounded(base + quoted(dir / "bad.exr") + " --timeout -1");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("--timeout: expected seconds, 0 or more (0: no limit), got '-1'"),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.exr"));
}

}  // namespace
}  // namespace lf::test
