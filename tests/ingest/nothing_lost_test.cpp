// Nothing lost (issue 13): lfedit's writers killed with SIGKILL at moments spread over their run
// leave the previous output whole (a light field that opens and renders the old or the new
// picture, and holds only its own files); their temporaries lie beside the output, never in
// it, and the next run removes them; outputs that are a user's work are not replaced without
// --force. The programs are run through fork/exec so that they can be killed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "calib_synth.hpp"
#include "files.hpp"
#include "lf/lightfield.hpp"
#include "lf/pack.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "matting_capture.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string q(const fs::path& p) {
  std::string quoted(1, '\'');
  quoted.append(p.string()).push_back('\'');
  return quoted;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One run of lfedit with `args`, SIGKILLed `kill_after_s` seconds after the fork (never, when
// negative: it runs to its end). Output goes to /dev/null.
struct KilledRun {
  pid_t pid = 0;
  bool completed = false;  // it exited on its own before the kill
  int exit_code = -1;      // when completed
  double seconds = 0.0;
};
KilledRun run_killed(const std::vector<std::string>& args, double kill_after_s) {
  std::vector<std::string> argv = {LFEDIT_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (std::string& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  KilledRun r;
  const auto t0 = Clock::now();
  r.pid = ::fork();
  if (r.pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  EXPECT_GT(r.pid, 0);
  int status = 0;
  if (kill_after_s >= 0.0) {
    const auto deadline = t0 + std::chrono::duration<double>(kill_after_s);
    while (Clock::now() < deadline) {
      if (::waitpid(r.pid, &status, WNOHANG) == r.pid) {
        r.completed = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (!r.completed) {
      ::kill(r.pid, SIGKILL);
      ::waitpid(r.pid, &status, 0);
      // It may have finished between the last look and the kill.
      r.completed = WIFEXITED(status);
    }
  } else {
    ::waitpid(r.pid, &status, 0);
    r.completed = WIFEXITED(status);
  }
  if (r.completed) r.exit_code = WEXITSTATUS(status);
  r.seconds = seconds_since(t0);
  return r;
}

// Every file and folder under `dir`, relative, sorted.
std::set<std::string> files_under(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out.insert(e.path().lexically_relative(dir).string());
  return out;
}

// lfedit temporaries in `dir` (not below it).
std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (detail::is_lfedit_temporary(e.path())) out.push_back(e.path().filename().string());
  return out;
}

// The temporaries in `dir` are killed runs' only (a run killed before its start-up clean-up
// leaves the earlier ones' too); a run that went to its end leaves none and removes those of
// the killed ones.
void expect_temporaries_of(const fs::path& dir, const std::set<long>& killed) {
  for (const std::string& t : temporaries_in(dir))
    EXPECT_TRUE(killed.count(detail::lfedit_temporary_pid(t))) << t << " is not a killed run's";
}

std::string joined(const std::set<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The scene that looks at `lf` through its centre camera, and its CPU render, in this process
// (an lfedit process takes most of a second to start on a busy machine).
void write_view_scene(const fs::path& scene, const fs::path& lf) {
  std::ofstream(scene) << "lightfield a = load(\"" << lf.filename().string() << "\")\n"
                       << "render project((0, 0, 0), plane(center: (0, 0, -1), right: (0.5, 0, "
                          "0), up: (0, 0.5, 0)), a)\n";
}
Image render_view(const fs::path& scene) {
  RenderOptions options;
  options.width = options.height = 32;
  options.backend = Backend::Cpu;
  options.quiet = true;
  try {
    return render_scene_file(scene, options);
  } catch (const Error& e) {
    ADD_FAILURE() << "the render failed: " << e.what();
    return Image(32, 32);
  }
}

// The light field opens and describes itself, as `lfedit info` does.
void expect_opens(const fs::path& lf) {
  try {
    EXPECT_NE(describe_lightfield(*LightField::open(lf)).find("views"), std::string::npos);
  } catch (const Error& e) {
    ADD_FAILURE() << "the light field does not open: " << e.what();
  }
}

// Which reference `im` is: 0 or 1, or -1 for neither. Both renders run the same deterministic
// CPU evaluator over the same stored texels, so a match is exact.
int which_of(const Image& im, const Image& ref0, const Image& ref1) {
  if (max_abs_diff(im, ref0) == 0.0f) return 0;
  if (max_abs_diff(im, ref1) == 0.0f) return 1;
  return -1;
}

// A capture folder for `ingest grid`: the views of `scene` as PNGs and a capture.json.
fs::path write_grid_capture(const fs::path& dir, const SynthScene& scene, int n, int size) {
  CaptureOptions o;
  o.rows = o.cols = n;
  o.width = o.height = size;
  const Capture c = render_capture(scene, o);
  fs::create_directories(dir / "views");
  for (int r = 0; r < n; ++r)
    for (int k = 0; k < n; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "img_%02d_%02d.png", r, k);
      write_image(dir / "views" / name, c.views[size_t(c.info.view_index(r, k))]);
    }
  std::ofstream(dir / "capture.json")
      << R"({"images": "views/img_{row:02}_{col:02}.png", "grid": {"rows": )" << n
      << R"(, "cols": )" << n << R"(}, "spacing": )" << o.spacing
      << R"(, "st": {"depth": 1.0, "half_width": 0.5}, "alpha": "straight"})";
  return dir / "capture.json";
}

// ---------------------------------------------------------------------------------------------
// The naming and the clean-up of temporaries, in process.

pid_t a_dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(NothingLost, TemporaryNamesCarryTheProcessAndAreRecognised) {
  const fs::path t = detail::temp_beside("out/cotton.lf", "texture.ktx2");
  const std::string pid = std::to_string(::getpid());
  EXPECT_EQ(t.parent_path(), fs::path("out"));
  EXPECT_EQ(t.filename().string().rfind(".cotton.lf.texture.ktx2.tmp-" + pid + "-", 0), 0u) << t;
  EXPECT_EQ(detail::lfedit_temporary_pid(t.filename().string()), long(::getpid()));
  EXPECT_EQ(detail::temp_beside("a/x.lf/", "views/r000_c000.png")
                .filename()
                .string()
                .rfind(".x.lf.views.r000_c000.png.tmp-", 0),
            0u);
  EXPECT_EQ(detail::lfedit_temporary_pid(".view.tmp-123-4.png"), 123);
  EXPECT_EQ(detail::lfedit_temporary_pid(".x.lf.old-77-0"), 77);
  EXPECT_EQ(detail::lfedit_temporary_pid(".RIG.tmp-9-12.json"), 9);
  for (const char* not_one : {"view.tmp-123-4.png", ".view.tmp-12a-4.png", ".view.tmp--4.png",
                              ".view.tmp-123-.png", ".view.tmp-123-4x", ".hidden.png", ""})
    EXPECT_EQ(detail::lfedit_temporary_pid(not_one), 0) << not_one;
  EXPECT_FALSE(detail::process_gone(::getpid()));
  EXPECT_TRUE(detail::process_gone(a_dead_pid()));
}

TEST(NothingLost, AWriterRemovesOnlyTheStaleTemporariesOfItsTarget) {
  const fs::path dir = scratch_dir();
  const std::string dead = std::to_string(a_dead_pid());
  const std::string live = std::to_string(::getppid());  // the test runner's parent
  const std::vector<std::string> stale = {".x.json.tmp-" + dead + "-0",
                                          ".x.tmp-" + dead + "-3.json"};
  const std::vector<std::string> kept = {".x.json.tmp-" + live + "-0",  // a running process's
                                         ".y.json.tmp-" + dead + "-0",  // another target's
                                         "x.json.tmp-" + dead + "-0",   // not lfedit's name
                                         ".x.json.notes"};
  for (const auto& n : stale) std::ofstream(dir / n) << "partial";
  for (const auto& n : kept) std::ofstream(dir / n) << "keep";
  write_file_atomic(dir / "x.json", "{}\n");
  EXPECT_EQ(read_bytes(dir / "x.json"), "{}\n");
  for (const auto& n : stale) EXPECT_FALSE(fs::exists(dir / n)) << n;
  for (const auto& n : kept) EXPECT_TRUE(fs::exists(dir / n)) << n;
}

TEST(NothingLost, AnInterruptedSwapsBackupIsPutBackWhereItsTargetIsMissing) {
  // replace_folder, where the filesystem cannot swap, moves the old folder aside first: killed
  // between its two renames, the next writer puts it back (and removes it where the new one
  // made it to its place).
  const fs::path dir = scratch_dir();
  const std::string dead = std::to_string(a_dead_pid());
  fs::create_directories(dir / (".a.lf.old-" + dead + "-1"));
  std::ofstream(dir / (".a.lf.old-" + dead + "-1") / "lightfield.json") << "old";
  EXPECT_EQ(detail::remove_stale_temporaries(dir / "a.lf"), 1);
  EXPECT_EQ(read_bytes(dir / "a.lf" / "lightfield.json"), "old");
  fs::create_directories(dir / (".a.lf.old-" + dead + "-2"));
  EXPECT_EQ(detail::remove_stale_temporaries(dir / "a.lf"), 1);
  EXPECT_EQ(files_under(dir), (std::set<std::string>{"a.lf", "a.lf/lightfield.json"}));
}

// ---------------------------------------------------------------------------------------------
// pack

// A light field of 9x9 views with alpha (the spheres), packed as RGBA8.
fs::path small_lightfield(const fs::path& dir, int size) {
  CaptureOptions o;
  o.rows = o.cols = 9;
  o.width = o.height = size;
  write_synthetic_capture(dir / "lf.lf", synth_spheres(), o, /*opaque=*/false, /*quiet=*/true);
  return dir / "lf.lf";
}

// Killed between its texture's rename and its manifest's (a window too narrow to hit by
// chance), a pack leaves the new texture beside the old manifest: the light field is the new
// one, since the texture carries the manifest it was packed with.
TEST(NothingLost, TheNewTextureBesideTheOldManifestIsTheNewLightField) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lightfield(dir, 16);
  const std::string unpacked = read_bytes(lf / "lightfield.json");
  PackOptions rgba8;
  rgba8.format = PackFormat::Rgba8;
  rgba8.quiet = true;
  PackOptions bc1 = rgba8;
  bc1.format = PackFormat::Bc1;
  bc1.encoder = BlockEncoder::StbHq;

  // The new light field's views, for comparison.
  pack_lightfield(lf, bc1);
  auto packed = LightField::open(lf);
  ASSERT_TRUE(packed->packed());
  packed->load_all_views(Channels::Rgba);
  std::vector<Image> bc1_views;
  for (int v = 0; v < packed->info().view_count(); ++v) bc1_views.push_back(packed->view_image(v));

  struct Case {
    const char* what;
    std::string old_manifest;
  };
  pack_lightfield(lf, rgba8);
  const std::string rgba8_manifest = read_bytes(lf / "lightfield.json");
  for (const Case& c : {Case{"a first pack", unpacked}, Case{"a repack", rgba8_manifest}}) {
    pack_lightfield(lf, bc1);
    write_file_atomic(lf / "lightfield.json", c.old_manifest);  // the state the kill leaves
    auto opened = LightField::open(lf);
    ASSERT_TRUE(opened->info().texture) << c.what;
    EXPECT_EQ(opened->info().texture->layout.format, TextureFormat::Bc1Srgb) << c.what;
    EXPECT_EQ(opened->info().texture->encoder, "stb-hq") << c.what;
    opened->load_all_views(Channels::Rgba);
    for (int v = 0; v < opened->info().view_count(); ++v)
      ASSERT_EQ(max_abs_diff(opened->view_image(v), bc1_views[size_t(v)]), 0.0f)
          << c.what << ", view " << v;
    const CommandResult info = run_lfedit("info " + q(lf));
    EXPECT_EQ(info.exit_code, 0) << info.output;
    EXPECT_NE(info.output.find("bc1"), std::string::npos) << c.what << "\n" << info.output;
  }
  // The GPU backend uploads the texture by the description taken (llvmpipe where there is no
  // GPU): the same picture as from the light field with its own manifest.
  if (gpu_description().find("GPU: none") == std::string::npos) {
    write_view_scene(dir / "view.lfs", lf);
    RenderOptions gpu;
    gpu.width = gpu.height = 32;
    gpu.quiet = true;
    const Image interrupted = render_scene_file(dir / "view.lfs", gpu);
    pack_lightfield(lf, bc1);
    EXPECT_EQ(max_abs_diff(interrupted, render_scene_file(dir / "view.lfs", gpu)), 0.0f);
  }

  // A texture that another light field's pack made (its manifest is not this one's) is not
  // taken for this light field's: its manifest's "texture" object stays in force.
  const fs::path other = dir / "other";
  fs::create_directories(other);
  CaptureOptions o;
  o.rows = o.cols = 9;
  o.width = o.height = 16;
  o.spacing = 0.07;
  write_synthetic_capture(other / "lf.lf", synth_spheres(), o, false, true);
  pack_lightfield(other / "lf.lf", bc1);
  pack_lightfield(lf, rgba8);
  fs::copy_file(other / "lf.lf" / "texture.ktx2", lf / "texture.ktx2",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(LightField::open(lf)->info().texture->layout.format, TextureFormat::Rgba8Srgb);
}

// The pack kill test of the issue: 20 moments over a pack's run, from right after the fork to
// past its end.
TEST(NothingLost, APackKilledAtTwentyMomentsLeavesALightFieldThatRenders) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lightfield(dir, 80);
  const std::vector<std::string> to_old = {"pack", lf.string(), "--format", "rgba8", "--quiet"};
  const std::vector<std::string> to_new = {"pack",      lf.string(),      "--format", "bc1",
                                           "--encoder", "squish-cluster", "--quiet"};
  auto pack = [&](const std::vector<std::string>& args) {
    const KilledRun r = run_killed(args, -1.0);
    EXPECT_TRUE(r.completed && r.exit_code == 0) << "pack failed";
    return r.seconds;
  };
  write_view_scene(dir / "view.lfs", lf);
  pack(to_old);
  const Image ref_old = render_view(dir / "view.lfs");
  const std::set<std::string> own = files_under(lf);
  ASSERT_TRUE(own.count("texture.ktx2") && own.count("lightfield.json")) << joined(own);
  const double t_new = pack(to_new);
  const Image ref_new = render_view(dir / "view.lfs");
  ASSERT_EQ(files_under(lf), own);
  // The two textures render visibly apart (BC1 against the exact texels), so that every
  // picture below tells which texture it was read from.
  ASSERT_GT(max_abs_diff(ref_old, ref_new), 0.01f);
  std::printf("a pack to BC1 (squish-cluster) takes %.2f s here\n", t_new);

  int state = 1, olds = 0, news = 0, with_temporaries = 0;
  std::set<long> killed;
  std::map<std::string, int> left;  // what kills left beside the light field, by kind
  for (int k = 0; k < 20; ++k) {
    if (state == 1) {
      pack(to_old);  // back to the old texture, so that the kill has something to lose
      EXPECT_TRUE(temporaries_in(dir).empty()) << "a pack that ran to its end left temporaries";
    }
    // Moments 0 .. 18 spread from the fork to the measured run time; the 20th runs to its end.
    const double at = k < 19 ? t_new * k / 18.0 : -1.0;
    const KilledRun r = run_killed(to_new, at);
    SCOPED_TRACE("kill " + std::to_string(k) + " at " + std::to_string(at) + " s" +
                 (r.completed ? " (completed)" : ""));
    if (r.completed) {
      EXPECT_EQ(r.exit_code, 0);
    }
    expect_opens(lf);
    if (k % 5 == 0) {  // and through the program itself, now and then
      const CommandResult info = run_lfedit("info " + q(lf));
      EXPECT_EQ(info.exit_code, 0) << info.output;
    }
    state = which_of(render_view(dir / "view.lfs"), ref_old, ref_new);
    EXPECT_NE(state, -1) << "the render is neither the old light field's nor the new one's";
    if (state == -1) return;
    (state == 0 ? olds : news) += 1;
    EXPECT_EQ(files_under(lf), own) << "the light field holds other files than its own";
    const std::vector<std::string> temps = temporaries_in(dir);
    with_temporaries += !temps.empty();
    if (!r.completed) killed.insert(r.pid);
    expect_temporaries_of(dir, killed);
    for (const std::string& t : temps)  // what this run was writing when it was killed
      if (detail::lfedit_temporary_pid(t) == long(r.pid))
        left[t.find("texture") != std::string::npos ? "texture" : "manifest"] += 1;
    if (r.completed) {
      EXPECT_EQ(state, 1);
      EXPECT_TRUE(temps.empty());
    }
  }
  std::printf(
      "20 kills: %d left the old light field, %d the new one; %d left a temporary "
      "beside it (texture %d, manifest %d)\n",
      olds, news, with_temporaries, left["texture"], left["manifest"]);
  EXPECT_GE(olds, 1);
  EXPECT_GE(news, 1);
  EXPECT_GE(left["texture"], 1) << "no kill came while the texture was being written";
  // The last run went to its end: nothing of the killed ones is left.
  EXPECT_TRUE(temporaries_in(dir).empty());
  EXPECT_EQ(files_under(lf), own);
}

// ---------------------------------------------------------------------------------------------
// ingest --force, matte --force, calib --force

// Killed runs go from the old output toward the new one; the run that goes to its end comes
// last and gives the new output, which every state seen on the way must be, or the old one.
TEST(NothingLost, AnIngestForceKilledLeavesTheOldOrTheNewLightField) {
  const fs::path dir = scratch_dir();
  const fs::path a = write_grid_capture(dir / "a", synth_spheres(), 7, 64);
  const fs::path b = write_grid_capture(dir / "b", synth_backdrop(), 7, 64);
  const fs::path lf = dir / "lf.lf";
  auto ingest = [&](const fs::path& manifest, double at) {
    return run_killed(
        {"ingest", "grid", manifest.string(), "-o", lf.string(), "--force", "--quiet"}, at);
  };
  const KilledRun first = ingest(a, -1);
  ASSERT_EQ(first.exit_code, 0);
  write_view_scene(dir / "view.lfs", lf);
  const Image ref_a = render_view(dir / "view.lfs");
  const std::set<std::string> own = files_under(lf);
  std::printf("an ingest of 7x7 views of 64x64 takes %.2f s here\n", first.seconds);

  std::vector<Image> seen;
  std::set<long> killed;
  for (int k = 0; k < 5; ++k) {
    const double at = k < 4 ? first.seconds * k / 3.5 : -1.0;
    const KilledRun r = ingest(b, at);
    SCOPED_TRACE("kill " + std::to_string(k) + " at " + std::to_string(at) + " s");
    expect_opens(lf);
    seen.push_back(render_view(dir / "view.lfs"));
    EXPECT_EQ(files_under(lf), own);  // the same view names
    if (!r.completed) killed.insert(r.pid);
    expect_temporaries_of(dir, killed);
  }
  const Image& ref_b = seen.back();
  ASSERT_GT(max_abs_diff(ref_a, ref_b), 0.05f);
  for (size_t k = 0; k < seen.size(); ++k)
    EXPECT_NE(which_of(seen[k], ref_a, ref_b), -1) << "kill " << k << ": neither light field";
  const CommandResult info = run_lfedit("info " + q(lf));
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(NothingLost, AMatteForceKilledLeavesTheOldMattesOrTheNew) {
  const fs::path dir = scratch_dir();
  CaptureOptions o;
  o.rows = o.cols = 3;
  o.spacing = 0.03;
  o.width = o.height = 32;
  matting::write_matting_capture(
      matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(), o, 0.01, 5),
      dir / "capture");
  const fs::path out = dir / "capture" / "mattes";
  auto matte = [&](const char* method, double at) {
    return run_killed({"matte", (dir / "capture" / "images").string(), "--plates",
                       (dir / "capture" / "plates").string(), "-o", out.string(), "--method",
                       method, "--force", "--quiet"},
                      at);
  };
  // The mattes' bytes, matte.json left out (it holds the run's seconds).
  auto mattes = [&] {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::directory_iterator(out))
      if (e.path().filename() != "matte.json") m[e.path().filename().string()] = read_bytes(e);
    return m;
  };
  ASSERT_EQ(matte("difference", -1).exit_code, 0);
  const auto old_mattes = mattes();
  const std::set<std::string> own = files_under(out);
  std::vector<std::map<std::string, std::string>> seen;
  std::vector<std::string> methods;
  std::set<long> killed;
  double seconds = 0.0;
  for (int k = 0; k < 4; ++k) {
    // Spread over the run a bayes matte took the first time (about 1 s).
    const double at = k < 3 ? (k == 0 ? 0.0 : seconds * k / 2.5) : -1.0;
    const KilledRun r = matte("bayes", k == 1 ? -1 : at);
    if (k == 1) {
      seconds = r.seconds;  // the second run measures; the last goes to its end too
      std::printf("a matte of 9 views of 32x32 (bayes) takes %.2f s here\n", seconds);
      ASSERT_EQ(matte("difference", -1).exit_code, 0);  // back to the old mattes
      continue;
    }
    SCOPED_TRACE("kill " + std::to_string(k) + " at " + std::to_string(at) + " s");
    EXPECT_EQ(files_under(out), own);
    seen.push_back(mattes());
    methods.push_back(
        nlohmann::json::parse(read_bytes(out / "matte.json"))["method"].get<std::string>());
    if (!r.completed) killed.insert(r.pid);
    expect_temporaries_of(out.parent_path(), killed);
  }
  const auto& new_mattes = seen.back();
  ASSERT_NE(old_mattes, new_mattes);
  for (size_t k = 0; k < seen.size(); ++k) {
    EXPECT_TRUE(seen[k] == old_mattes || seen[k] == new_mattes) << k << ": a mix of mattes";
    EXPECT_EQ(methods[k], seen[k] == new_mattes ? "bayes" : "difference") << k;
  }
  EXPECT_TRUE(temporaries_in(out.parent_path()).empty());
}

fs::path small_shots(const fs::path& dir) {
  synth::SynthRigSpec spec;
  spec.rows = 1;
  spec.cols = 2;
  spec.shots = 4;
  spec.width = 320;
  spec.height = 240;
  spec.focal = 280;
  spec.partial_shots = false;
  synth::write_board_shots(synth::make_synth_rig(spec), dir / "shots", false);
  return dir / "shots";
}

TEST(NothingLost, ACalibForceKilledLeavesTheOldCalibrationOrTheNew) {
  const fs::path dir = scratch_dir();
  const fs::path shots = small_shots(dir);
  const fs::path rig = dir / "RIG.json";
  auto calib = [&](const char* depth, double at) {
    return run_killed({"calib", shots.string(), "-o", rig.string(), "--board", "9x6", "--square",
                       "0.04", "--grid", "1x2", "--st-depth", depth, "--force", "--quiet"},
                      at);
  };
  const KilledRun first = calib("1.5", -1);
  ASSERT_EQ(first.exit_code, 0);
  const std::string old_rig = read_bytes(rig);
  std::printf("a calib of 1x2 cameras, 4 shots takes %.2f s here\n", first.seconds);
  std::vector<std::string> seen;
  std::set<long> killed;
  for (int k = 0; k < 4; ++k) {
    const double at = k < 3 ? first.seconds * (k + 0.5) / 3.0 : -1.0;
    const KilledRun r = calib("2.5", at);
    SCOPED_TRACE("kill " + std::to_string(k) + " at " + std::to_string(at) + " s");
    seen.push_back(read_bytes(rig));
    EXPECT_EQ(files_under(dir).count("RIG.json"), 1u);
    if (!r.completed) killed.insert(r.pid);
    expect_temporaries_of(dir, killed);
  }
  // Old is byte for byte the old file; new is a whole calibration with the new ST plane (the
  // solve on two threads is not reproducible to the last bit, about 1e-11 here).
  auto depth = [](const std::string& text) {
    try {
      return nlohmann::json::parse(text)["st"]["depth"].get<double>();
    } catch (const std::exception&) {
      return -1.0;  // not a whole RIG.json
    }
  };
  ASSERT_EQ(depth(old_rig), 1.5);
  EXPECT_EQ(depth(seen.back()), 2.5);
  for (size_t k = 0; k < seen.size(); ++k)
    EXPECT_TRUE(seen[k] == old_rig || depth(seen[k]) == 2.5) << k << ": neither calibration";
  EXPECT_TRUE(temporaries_in(dir).empty());
}

// ---------------------------------------------------------------------------------------------
// --force

TEST(NothingLost, AUsersWorkIsReplacedOnlyWithForce) {
  const fs::path dir = scratch_dir();
  // calib: refused before the shots are read (there are none here).
  std::ofstream(dir / "RIG.json") << "{\"edited\": \"by hand\"}";
  CommandResult r = run_lfedit("calib " + q(dir / "no-shots") + " -o " + q(dir / "RIG.json") +
                               " --board 9x6 --square 0.04 --grid 1x2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(dir.string() + "/RIG.json exists; --force replaces it"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(read_bytes(dir / "RIG.json"), "{\"edited\": \"by hand\"}");
  r = run_lfedit("calib " + q(dir / "no-shots") + " -o " + q(dir / "RIG.json") +
                 " --board 9x6 --square 0.04 --grid 1x2 --force");
  EXPECT_NE(r.output.find("no-shots"), std::string::npos) << r.output;  // now the shots' error

  // lut: refused before tracing; replaced with --force.
  std::ofstream(dir / "glass.lut") << "a table";
  const std::string lut = "lut sphere --center 0,0,-2 --radius 0.4 --ior 1.5 --resolution 4 -o " +
                          q(dir / "glass.lut") + " --quiet";
  r = run_lfedit(lut);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("glass.lut exists; --force replaces it"), std::string::npos) << r.output;
  EXPECT_EQ(read_bytes(dir / "glass.lut"), "a table");
  r = run_lfedit(lut + " --force");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_bytes(dir / "glass.lut"), "a table");

  // matte: an existing folder of mattes is refused; an empty one is filled; a folder that is
  // not a matte folder is never replaced, even with --force.
  CaptureOptions o;
  o.rows = o.cols = 3;
  o.width = o.height = 16;
  matting::write_matting_capture(
      matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(), o, 0.01, 6),
      dir / "capture");
  const std::string matte = "matte " + q(dir / "capture/images") + " --plates " +
                            q(dir / "capture/plates") + " --method difference --quiet -o ";
  fs::create_directories(dir / "empty");
  r = run_lfedit(matte + q(dir / "empty"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(files_under(dir / "empty").size(), 10u);  // 9 mattes and matte.json
  const std::string touched_up = read_bytes(dir / "empty/view_01_01.png");
  r = run_lfedit(matte + q(dir / "empty"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("empty exists; --force replaces it"), std::string::npos) << r.output;
  EXPECT_EQ(read_bytes(dir / "empty/view_01_01.png"), touched_up);
  r = run_lfedit(matte + q(dir / "empty") + " --force");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "mine";
  r = run_lfedit(matte + q(dir / "mine") + " --force");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not a matte folder"), std::string::npos) << r.output;
  EXPECT_EQ(files_under(dir / "mine"), std::set<std::string>{"notes.txt"});
  EXPECT_TRUE(temporaries_in(dir).empty());
}

// Capture readers never take lfedit's temporaries (a killed run's, left in a capture folder)
// for views, nor mention them.
TEST(NothingLost, ReadersSkipTemporaries) {
  const fs::path dir = scratch_dir();
  write_grid_capture(dir, synth_backdrop(), 2, 8);
  std::ofstream(dir / "views" / "capture.json")
      << R"({"match": "img_(?<row>\\d+)_(?<col>\\d+)\\.png", "spacing": 0.05,)"
      << R"( "st": {"depth": 1.0, "half_width": 0.5}})";
  fs::copy_file(dir / "views/img_00_00.png", dir / "views/.img_00_00.tmp-4194000-0.png");
  const CommandResult r =
      run_lfedit("ingest grid " + q(dir / "views" / "capture.json") + " -o " + q(dir / "g.lf"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find(".tmp-"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace lf::test
