// The lfedit program end to end: bad input gives a clear error, a non-zero exit and no output;
// the demo's pictures have the known answer of their synthetic capture.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <sstream>
#include <vector>

#include "lf/lightfield.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

std::filesystem::path write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

// A small light field on disk, for scenes to load.
std::filesystem::path small_lf(const std::filesystem::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 3;
  c.width = c.height = 8;
  Capture cap = render_capture(synth_spheres(), c);
  write_lightfield(dir / "s.lf", cap.info, cap.views);
  return dir / "s.lf";
}

TEST(Cli, SceneWithAnUndefinedNameFailsWithItsPlaceAndWritesNothing) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "bad.lfs", "lightfield s = load(\"s.lf\")\nrender project(flowr)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.lfs:2:16: error:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("flowr"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("^"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, SceneWithATypeErrorFailsAndWritesNothing) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "type.lfs", "lightfield s = load(\"s.lf\")\nrender project(s) over s\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("type.lfs:2:"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, ManifestWithAWrongGridFailsNamingTheFileAndField) {
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  std::string json;
  {
    std::ifstream in(lf / "lightfield.json");
    json.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto pos = json.find("\"rows\": 3");
  ASSERT_NE(pos, std::string::npos) << json.substr(0, 200);
  json.replace(pos, 9, "\"rows\": 4");
  write(lf / "lightfield.json", json);
  auto scene = write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nrender project(s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("lightfield.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("s.lfs:1:"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
  // lfedit info names it too.
  auto info = run_lfedit("info '" + lf.string() + "'");
  EXPECT_NE(info.exit_code, 0);
  EXPECT_NE(info.output.find("grid"), std::string::npos) << info.output;
}

TEST(Cli, MissingViewFileFailsNamingTheViewAndWritesNothing) {
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  std::filesystem::remove(lf / "views" / "r001_c001.png");
  auto scene = write(dir / "s.lfs",
                     "lightfield s = load(\"s.lf\")\nrender sum(i in cameras(s)) project(i, "
                     "plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0)), s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("r001_c001.png"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, AnUnusedLightFieldIsNeverOpened) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "s.lfs",
                     "lightfield s = load(\"s.lf\")\nlightfield gone = load(\"missing.lf\")\n"
                     "render project(s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() +
                      "' --size 8x8 --explain --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("never opened"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, GlslBodiesAreReportedAsUnsupportedOnTheCpuAtTheirPlace) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "g.lfs",
                     "lightfield s = load(\"s.lf\")\n"
                     "glsl apply screen2(vec4 a, vec4 b) { return a + b - a * b; }\n"
                     "render project(apply(screen2, s, s))\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() +
                      "' --backend cpu");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("g.lfs:3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPU"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, BadOptionsAreErrorsThatSayWhatIsWrong) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "s.lfs",
                     "lightfield s = load(\"s.lf\")\nparam z = 1 in [0.5, 2]\nrender project(s)\n");
  const struct {
    const char* options;
    const char* message;
  } cases[] = {
      {"--size 512", "lfedit render: --size: expected WxH such as 512x512, got '512'"},
      {"--set q=1",
       "s.lfs: error: cannot set 'q': there is no param of that name (the scene's "
       "params are z)"},
      {"--set z=9",
       "s.lfs:2:7: error: cannot set param 'z' to 9: it is outside its range [0.5, 2]"},
      {"--set z", "s.lfs: error: cannot set 'z': expected NAME=VALUE, found no '='"},
      {"--backend vulkan", "lfedit render: --backend: expected cpu or gpu, got 'vulkan'"},
      {"--repeat 0", "lfedit render: --repeat: expected a positive whole number, got '0'"},
      {"--frobnicate",
       "lfedit render: unknown option '--frobnicate' (options here: -o VALUE, --size VALUE, "
       "--set VALUE, --backend VALUE, --max-layers VALUE, --repeat VALUE, --timeout VALUE, "
       "--lens-samples VALUE, --explain, -q/--quiet, -h/--help)"},
      {"--lens-samples 0",
       "lfedit render: --lens-samples: expected a positive whole number, got '0'"},
      {"--explain=yes", "lfedit render: option --explain takes no value"},
      {"--size", "lfedit render: option --size needs a value"},
      {"--size 8x8 --size 4x4", "lfedit render: option --size is given more than once"},
  };
  for (const auto& c : cases) {
    auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "' " +
                        c.options);
    EXPECT_EQ(r.exit_code, 1) << c.options;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.options << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.png")) << c.options;
  }
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.jpg2").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unsupported output format '.jpg2'"), std::string::npos) << r.output;
}

const char* kCommands[] = {"ingest", "pack",  "info",  "render", "lut",
                           "demo",   "bench", "calib", "matte",  "view"};

TEST(Cli, HelpListsEveryCommandAndEachCommandsUsage) {
  auto top = run_lfedit("--help");
  EXPECT_EQ(top.exit_code, 0) << top.output;
  EXPECT_EQ(top.output.rfind("usage: lfedit COMMAND", 0), 0u) << top.output;
  for (const char* c : kCommands)
    EXPECT_NE(top.output.find(std::string("\n  ") + c + " "), std::string::npos)
        << c << ": " << top.output;
  // kCommands is every command: the list has as many lines as it names.
  const size_t list = top.output.find("commands:\n"), end = top.output.find("\n\n", list);
  ASSERT_NE(list, std::string::npos) << top.output;
  const std::string listed = top.output.substr(list, end - list);
  EXPECT_EQ(size_t(std::count(listed.begin(), listed.end(), '\n')), std::size(kCommands)) << listed;
  EXPECT_EQ(run_lfedit("help").output, top.output);
  for (const char* c : kCommands) {
    auto help = run_lfedit(std::string("help ") + c);
    EXPECT_EQ(help.exit_code, 0) << c;
    EXPECT_EQ(help.output.rfind(std::string("usage: lfedit ") + c + " ", 0), 0u)
        << c << ": " << help.output;
    // `lfedit COMMAND --help` and -h print the same usage, whatever else is on the line.
    for (const char* h : {" --help", std::string(c) == "render" ? " x --bogus -h" : " -h"}) {
      auto r = run_lfedit(std::string(c) + h);
      EXPECT_EQ(r.exit_code, 0) << c << h;
      EXPECT_EQ(r.output, help.output) << c << h;
    }
  }
  auto render = run_lfedit("help render");
  EXPECT_NE(render.output.find("--repeat N        draw N more frames"), std::string::npos)
      << render.output;
}

TEST(Cli, UnknownCommandExitsTwoAndEveryCommandTakesQuiet) {
  auto r = run_lfedit("frobnicate --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("lfedit: unknown command 'frobnicate'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("usage: lfedit COMMAND"), std::string::npos) << r.output;
  EXPECT_EQ(run_lfedit("help frobnicate").exit_code, 2);
  EXPECT_EQ(run_lfedit("").exit_code, 2);
  // -q and --quiet are options of every command: they are never 'unknown', and a command line
  // that is otherwise wrong fails for its own reason.
  for (const char* c : kCommands)
    for (const char* q : {std::string(c) == "render" ? "--quiet" : "-q"}) {
      auto e = run_lfedit(std::string(c) + " " + q + " --bogus");
      EXPECT_EQ(e.exit_code, 1) << c << " " << q << ": " << e.output;
      EXPECT_NE(e.output.find("unknown option '--bogus'"), std::string::npos)
          << c << ": " << e.output;
      EXPECT_EQ(e.output.find("unknown option '" + std::string(q) + "'"), std::string::npos)
          << e.output;
    }
  // And runs that succeed with it.
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  auto scene = write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nrender project(s)\n");
  auto info = run_lfedit("info '" + lf.string() + "' -q");
  EXPECT_EQ(info.exit_code, 0) << info.output;
  auto render = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "q.png").string() +
                           "' --size 8x8 -q");
  EXPECT_EQ(render.exit_code, 0) << render.output;
  EXPECT_EQ(render.output, "");  // quiet: not even the 'wrote' line
  auto loud = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "l.png").string() +
                         "' --size 8x8");
  EXPECT_NE(loud.output.find("wrote "), std::string::npos) << loud.output;
}

// The numbers after `key=` in `line`, in order.
std::vector<double> numbers_after(const std::string& line, const std::vector<std::string>& keys) {
  std::vector<double> out;
  for (const auto& k : keys) {
    const size_t at = line.find(k + "=");
    if (at == std::string::npos) {
      ADD_FAILURE() << "no " << k << "= in: " << line;
      out.push_back(NAN);
      continue;
    }
    out.push_back(std::strtod(line.c_str() + at + k.size() + 1, nullptr));
  }
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
}

TEST(Cli, RepeatPrintsDrawTimesLastAndStartUpBeforeOnTheGpu) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nrender project(s)\n");
  for (const char* backend : {"gpu", "cpu"}) {
    // No -o: --repeat alone renders and times, writing nothing.
    auto r = run_lfedit("render '" + scene.string() +
                        "' --repeat 4 --size 16x16 --quiet --backend " + backend);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto lines = lines_of(r.output);
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines.back().rfind("draw_ms median=", 0), 0u) << r.output;
    const auto ms = numbers_after(lines.back(), {"median", "min"});
    EXPECT_TRUE(std::isfinite(ms[0]) && std::isfinite(ms[1])) << lines.back();
    EXPECT_GT(ms[1], 0.0) << lines.back();
    EXPECT_LE(ms[1], ms[0]) << lines.back();
    if (std::string(backend) == "gpu") {
      ASSERT_GE(lines.size(), 2u) << r.output;
      const std::string& startup = lines[lines.size() - 2];
      EXPECT_EQ(startup.rfind("startup_ms context=", 0), 0u) << r.output;
      const auto st = numbers_after(startup, {"context", "upload", "compile", "passes"});
      for (double v : st) EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << startup;
      EXPECT_EQ(st[3], 1.0) << startup;
    } else {
      EXPECT_EQ(r.output.find("startup_ms"), std::string::npos) << r.output;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, InfoGpuDescribesTheDeviceAloneOrAfterALightField) {
  auto r = run_lfedit("info --gpu");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("GPU: ", 0), 0u) << r.output;
  for (const char* part :
       {"OpenGL:       4.", "GLSL:         4.", "reached via:  ", "array layers", "memory:"})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << ": " << r.output;
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  auto both = run_lfedit("info '" + lf.string() + "' --gpu");
  ASSERT_EQ(both.exit_code, 0) << both.output;
  auto alone = run_lfedit("info '" + lf.string() + "'");
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  EXPECT_EQ(both.output, alone.output + "\n" + r.output);
}

TEST(Cli, ExplainOnTheGpuReportsDeviceUploadsOperatorsShaderAndDraws) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene =
      write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nrender project(s) over project(s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() +
                      "' --size 8x8 --explain --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // A pinhole at the centre camera of 3x3 views of 8x8 reads one view: 8 x 8 sRGB texels, 4
  // bytes each (8 on a software rasterizer, decoded to 16 bits a channel).
  const bool software = r.output.find("rgba16: 8-bit sRGB decoded") != std::string::npos;
  for (const std::string& part :
       {std::string("backend: gpu\ngpu:\n  GPU: "), std::string("\n    reached via:  "),
        std::string("\n  texture of s: 1 of 9 views uploaded, 1 layers of 8x8") +
            (software ? " (rgba16: 8-bit sRGB decoded for a software rasterizer), 512 B\n"
                      : ", 256 B\n"),
        std::string("\n  bytes uploaded: ") + (software ? "512 B\n" : "256 B\n"),
        std::string("\n  operators compiled in: over project\n"),
        std::string("\n  draw calls per frame: 1\n")})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << " not in: " << r.output;
  const size_t shader = r.output.find("\n  shader: ");
  ASSERT_NE(shader, std::string::npos) << r.output;
  EXPECT_GT(std::strtol(r.output.c_str() + shader + 11, nullptr, 10), 500) << r.output;
  EXPECT_NE(r.output.find(" lines\n", shader), std::string::npos) << r.output;
  // On the CPU there is no GPU part.
  auto cpu = run_lfedit("render '" + scene.string() + "' --size 8x8 --explain --backend cpu");
  ASSERT_EQ(cpu.exit_code, 0) << cpu.output;
  EXPECT_EQ(cpu.output.find("gpu:"), std::string::npos) << cpu.output;
  EXPECT_NE(cpu.output.find("backend: cpu"), std::string::npos) << cpu.output;
}

TEST(Cli, APackedTiledLightFieldUploadsOnlyTheLayersTheSceneReads) {
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  // 9 views in at most 3 layers: 2x2 tiles, four views a layer.
  auto p = run_lfedit("pack '" + lf.string() + "' --format rgba8 --max-layers 3 --quiet");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  auto scene = write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nrender project(s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() +
                      "' --size 8x8 --explain --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t at = r.output.find("texture of s: ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  // The pinhole reads the centre view: its layer goes up, with the three views beside it, and
  // no other layer.
  EXPECT_NE(line.find("texture of s: 4 of 9 views uploaded, 3 layers of "), std::string::npos)
      << line;
  EXPECT_NE(line.find("(2x2 tiles, gutter "), std::string::npos) << line;
  EXPECT_NE(line.find("packed rgba8, uploaded as stored"), std::string::npos) << line;
  const size_t x = line.find(" layers of ") + 11;
  const long lw = std::strtol(line.c_str() + x, nullptr, 10);
  const long lh = std::strtol(line.c_str() + line.find('x', x) + 1, nullptr, 10);
  ASSERT_GT(lw * lh, 0) << line;
  const size_t up = r.output.find("bytes uploaded: ");
  ASSERT_NE(up, std::string::npos) << r.output;
  const std::string uploaded = r.output.substr(up + 16, r.output.find('\n', up) - up - 16);
  const long layer_bytes = 4 * lw * lh;
  EXPECT_EQ(uploaded, layer_bytes < 1024
                          ? std::to_string(layer_bytes) + " B"
                          : (std::ostringstream() << std::fixed << std::setprecision(1)
                                                  << layer_bytes / 1024.0 << " KiB")
                                .str())
      << r.output;
  // The whole refocus reads every layer.
  auto all = write(dir / "all.lfs",
                   "lightfield s = load(\"s.lf\")\nrender sum(i in cameras(s)) "
                   "project(i, plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0)), s)\n");
  r = run_lfedit("render '" + all.string() + "' -o '" + (dir / "all.png").string() +
                 "' --size 8x8 --explain --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("texture of s: 9 of 9 views uploaded"), std::string::npos) << r.output;
}

// A CSV line's fields, a quoted one holding commas ("refocus, disk aperture").
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      f.emplace_back();
    } else {
      f.back() += ch;
    }
  }
  return f;
}

TEST(Bench, ViewTimesEveryFigureStillAndDraggedWithFewerSamples) {
  auto dir = scratch_dir();
  auto r = run_lfedit("bench view --size 32 --frames 1 --quiet --csv '" + (dir / "v.csv").string() +
                      "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream csv(dir / "v.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "figure,lens_samples,views,still_ms,drag_samples,drag_ms,drag_psnr_db,drag8_samples,"
            "drag8_ms,drag8_psnr_db");
  int rows = 0, sums = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> f = csv_fields(line);
    ASSERT_EQ(f.size(), 10u) << line;
    ++rows;
    const long long samples = std::atoll(f[1].c_str()), drag = std::atoll(f[4].c_str());
    EXPECT_GT(std::atoi(f[2].c_str()), 0) << line;  // views uploaded
    for (int k : {3, 5}) EXPECT_GT(std::strtod(f[size_t(k)].c_str(), nullptr), 0.0) << line;
    if (samples == 1) {
      // A pinhole draws the same frame dragged.
      EXPECT_EQ(drag, 1) << line;
      EXPECT_EQ(f[6], "inf") << line;
    } else {
      ++sums;
      EXPECT_GE(drag, 1) << line;
      EXPECT_LE(drag, samples) << line;
      const double db = std::strtod(f[6].c_str(), nullptr);
      EXPECT_TRUE((std::isfinite(db) && db > 15.0) || f[6] == "inf") << line;
    }
  }
  EXPECT_EQ(rows, 10);  // the paper's figures lfedit makes
  EXPECT_GE(sums, 4);
}

TEST(Bench, QuickRenderPrintsRowsWithFiniteDecibelsAndTimes) {
  auto dir = scratch_dir();
  auto r = run_lfedit("bench render --quick --quiet --csv '" + (dir / "b.csv").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("lfedit bench render: "), std::string::npos) << r.output;
  std::ifstream csv(dir / "b.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "lightfield,case,samples,taps,cpu_ms,gpu_ms,cpu_over_gpu,limit_ms,gpu_over_limit,"
            "opencv_ms,opencv_over_gpu,cpu_psnr_db,gpu_psnr_db,opencv_psnr_db,against");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) {
    const std::vector<std::string> f = csv_fields(line);
    ASSERT_EQ(f.size(), 15u) << line;
    ++rows;
    auto number = [&](int k) { return std::strtod(f[size_t(k)].c_str(), nullptr); };
    // Times and their ratios: cpu, gpu, cpu/gpu, tap limit, gpu/limit, OpenCV, OpenCV/gpu.
    for (int k : {4, 5, 6, 7, 8, 9, 10})
      EXPECT_TRUE(std::isfinite(number(k)) && number(k) > 0.0) << line;
    for (int k : {11, 12}) EXPECT_TRUE(std::isfinite(number(k)) && number(k) > 20.0) << line;
    // Both backends agree on the error they make.
    EXPECT_NEAR(number(11), number(12), 3.0) << line;
    // The OpenCV shift-and-sum computes the same refocus as lfedit.
    EXPECT_GT(number(13), 40.0) << line;
    // A tap per sample at least (four at most), with its sample count.
    EXPECT_GE(number(3), number(2)) << line;
    EXPECT_LE(number(3), 4 * number(2)) << line;
    // The printed table has the row too.
    EXPECT_NE(r.output.find(f[1]), std::string::npos) << line;
  }
  // Two pinholes (at a camera, between cameras), three disk refocus rows, every camera.
  EXPECT_EQ(rows, 6);
}

TEST(Demo, CompositeMatchesTheSyntheticGroundTruth) {
  auto dir = scratch_dir() / "demo";
  auto r = run_lfedit("demo '" + dir.string() + "' --size 96 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"composite.png", "twist.png", "aperture.png", "refocus_0.8.png",
                        "refocus_1.3.png", "refocus_2.0.png", "refocus_sweep.png", "composite.lfs",
                        "refocus.lfs", "backdrop.lf/lightfield.json", "spheres.lf/lightfield.json",
                        "matting/images/view_04_04.png", "matting/plates/view_04_04.png",
                        "matting/mattes/view_04_04.png", "matting/mattes/matte.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // The composite looks from the centre camera through the ST plane: it is the centre view of the
  // spheres over the centre view of the backdrop, each the exact radiance of the synthetic scene.
  // The demo's spheres come through matting (their shots before a studio wall, matted against
  // the wall's plates), so the composite also carries the matting's error.
  CaptureOptions c;
  c.rows = c.cols = 9;
  c.spacing = 0.02;
  c.width = c.height = 96;
  Capture spheres = render_capture(synth_spheres(), c);
  Capture backdrop = render_capture(synth_backdrop(), c);
  Image want(96, 96);
  for (size_t k = 0; k < want.pixels.size(); ++k) {
    Rgba a = spheres.views[40].pixels[k], b = backdrop.views[40].pixels[k];
    want.pixels[k] = a + b * (1.0f - a.a);
  }
  Image got = read_image(dir / "composite.png");
  // The demo packs its light fields (BC1 and BC3, stb_dxt high quality) before rendering, so the
  // composite carries the compression's error: about 4x4-texel blocks of 96x96 views.
  const double psnr = psnr_rgba(got, want);
  EXPECT_GE(psnr, 30.0);
  std::cerr << "demo composite against the exact scene: " << psnr << " dB\n";
  // Refocusing at different depths gives different pictures; the sweep holds all three.
  Image near = read_image(dir / "refocus_0.8.png"), far = read_image(dir / "refocus_2.0.png");
  EXPECT_LT(psnr_srgb(near, far), 35.0);
  EXPECT_EQ(read_image(dir / "refocus_sweep.png").width, 3 * 96);
  EXPECT_TRUE(std::filesystem::exists(dir / "spheres.lf" / "texture.ktx2"));
  EXPECT_TRUE(std::filesystem::exists(dir / "backdrop.lf" / "texture.ktx2"));
  // lfedit info shows the packed texture: BC3 for the spheres' alpha, BC1 for the opaque wall.
  auto info = run_lfedit("info '" + (dir / "spheres.lf").string() + "'");
  EXPECT_NE(info.output.find("packed        texture.ktx2: bc3 (stb-hq), 81 layers of 96 x 96"),
            std::string::npos)
      << info.output;
  info = run_lfedit("info '" + (dir / "backdrop.lf").string() + "'");
  EXPECT_NE(info.output.find("packed        texture.ktx2: bc1 (stb-hq)"), std::string::npos)
      << info.output;
  // The twisted and the aperture pictures (GPU) against the CPU reference rendering the scene
  // files the demo wrote beside them from the same packed light fields.
  for (const char* name : {"twist", "aperture"}) {
    const auto cpu_png = dir / (std::string(name) + "_cpu.png");
    auto cpu_run = run_lfedit("render '" + (dir / (std::string(name) + ".lfs")).string() +
                              "' -o '" + cpu_png.string() + "' --size 96x96 --backend cpu --quiet");
    ASSERT_EQ(cpu_run.exit_code, 0) << cpu_run.output;
    const Image gpu = read_image(dir / (std::string(name) + ".png")), cpu = read_image(cpu_png);
    const double db = psnr_rgba(gpu, cpu);
    std::cerr << "demo " << name << ": GPU against CPU " << db << " dB\n";
    // Measured 65.8 dB (twist) and 61.0 dB (aperture) on llvmpipe, 8-bit PNGs both.
    EXPECT_GE(db, std::string(name) == "twist" ? 64.8 : 60.0) << name;
  }
  // They are not the composite: the twist moved the spheres, the aperture blurred them.
  EXPECT_LT(psnr_srgb(read_image(dir / "twist.png"), got), 35.0);
  EXPECT_LT(psnr_srgb(read_image(dir / "aperture.png"), got), 35.0);

  // The capture side: the synthetic array was calibrated (rig/RIG.json) and its scene shots
  // undistorted and rectified into rig.lf, whose ST plane is the photo's plane. Refocused through
  // the nine cameras onto that plane the photo stays as sharp as from the centre of the array
  // (misregistered views would blur it); refocused 30 cm nearer it does not.
  for (const char* f : {"rig/RIG.json", "rig.lf/lightfield.json", "rig_centre.png",
                        "rig_refocus.png", "rig_refocus.lfs"})
    ASSERT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream rig_json(dir / "rig/RIG.json");
  const std::string rig_text((std::istreambuf_iterator<char>(rig_json)),
                             std::istreambuf_iterator<char>());
  const size_t rms_at = rig_text.find("\"calibration_rms_px\":");
  ASSERT_NE(rms_at, std::string::npos);
  const double rms = std::atof(rig_text.c_str() + rms_at + 21);
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 0.2);  // 8-bit shots with 2 grey levels of noise: about 0.05 px
  const Image centre = read_image(dir / "rig_centre.png");
  const double focused = psnr_srgb(read_image(dir / "rig_refocus.png"), centre);
  std::ofstream(dir / "rig_near.lfs")
      << "lightfield rig = load(\"rig.lf\")\n"
         "render sum(i in cameras(rig)) project(i, plane(center: (0, 0, -1.2), right: "
         "(0.36, 0, 0), up: (0, 0.36, 0)), rig)\n";
  auto near_run = run_lfedit("render '" + (dir / "rig_near.lfs").string() + "' -o '" +
                             (dir / "rig_near.png").string() + "' --size 96x96 --quiet");
  ASSERT_EQ(near_run.exit_code, 0) << near_run.output;
  const double defocused = psnr_srgb(read_image(dir / "rig_near.png"), centre);
  std::cerr << "demo rig: refocused on the photo against the centre " << focused
            << " dB, 30 cm nearer " << defocused << " dB\n";
  // Measured 49.6 and 17.9 dB (96x96, GPU backend on llvmpipe).
  EXPECT_GE(focused, 47.0);
  EXPECT_LT(defocused, focused - 20.0);

  // Then the paper's figures, at half the demo's size (test_figures tests what they show).
  for (const char* stem :
       {"fig1a_composite", "fig1b_selective_focus", "fig1c_glass_balls", "fig1d_soft_shadow",
        "fig2_operators", "fig4_refraction_highlight", "fig5_twist", "fig6_pose", "fig7_multifocal",
        "fig8_soft_shadows", "fig8_soft_shadows_hard"}) {
    const auto png = dir / "figures" / (std::string(stem) + ".png");
    ASSERT_TRUE(std::filesystem::exists(png)) << png;
    EXPECT_EQ(read_image(png).width, 48) << png;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "figures" / "fig4_refraction_highlight.lfs"));
  EXPECT_TRUE(std::filesystem::exists(dir / "figures" / "data" / "refr.lut"));
}

}  // namespace
}  // namespace lf::test
