// `lfedit bench render`'s last table: the 32x32 capture of 1024x1024 views (1024 views, 4 GiB as
// RGBA8, 512 MiB as BC1) through every stage, each stage's time and peak resident memory.
//
// Each stage runs as a child lfedit (this program, /proc/self/exe) in a folder of the process's
// own, so that its peak is its own: the child writes its VmHWM as it exits (LFEDIT_PEAK_FILE,
// memory_budget.hpp). wait4's ru_maxrss would not do: the kernel carries the parent's high-water
// mark over fork and exec into the child's figure, and the benchmark's parent holds the other
// tables' light fields.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "bench.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"

extern char** environ;

namespace lf {

namespace {

namespace fs = std::filesystem;

struct StepResult {
  std::string name;
  double seconds = 0.0;
  uint64_t peak = 0;  // bytes; 0 when the child did not say
  int status = 0;     // the child's exit status (0 = fine)
  std::string log;    // its output's last lines when it failed
};

std::string tail_of(const fs::path& file, size_t chars) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  return text.size() > chars ? "..." + text.substr(text.size() - chars) : text;
}

// Runs `program args...` with stdout and stderr to `log`, its peak to `peak_file`.
StepResult run_step(const std::string& name, const std::string& program,
                    const std::vector<std::string>& args, const fs::path& dir) {
  StepResult r;
  r.name = name;
  const fs::path log = dir / "step.log", peak_file = dir / "step.peak";
  std::error_code ec;
  fs::remove(peak_file, ec);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind(std::string(kPeakFileVariable) + "=", 0) != 0) env_text.push_back(*e);
  env_text.push_back(std::string(kPeakFileVariable) + "=" + peak_file.string());
  std::vector<char*> envp, argv;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> all = {program};
  all.insert(all.end(), args.begin(), args.end());
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error("bench scale: cannot run " + program + ": " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.seconds = seconds_since(start);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream peak(peak_file);
  unsigned long long bytes = 0;
  if (peak >> bytes) r.peak = bytes;
  if (r.status != 0) r.log = tail_of(log, 600);
  return r;
}

}  // namespace

std::string bench_scale(const BenchOptions& options) {
  const int grid = options.scale_grid, res = options.scale_view;
  if (grid < 1 || res < 4)
    throw Error(
        "--scale-size: expected GRIDxRES with a grid of at least 1 and views of at least 4 "
        "texels, got " +
        std::to_string(grid) + "x" + std::to_string(res));
  const std::string name =
      std::to_string(grid) + "x" + std::to_string(grid) + "x" + std::to_string(res) + "²";
  std::ostringstream t;
  const uint64_t rgba = uint64_t(grid) * grid * res * res * 4;
  t << "\nScale: " << name << " (" << grid * grid << " views, " << gib_text(rgba) << " as RGBA8, "
    << gib_text(rgba / 8)
    << " as BC1), synthetic backdrop; each step a child lfedit, its own "
       "peak resident memory (VmHWM)\n";
  std::string program = options.program;
  if (program.empty()) {
    std::error_code ec;
    program = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec) return t.str() + "  skipped: cannot find this program (/proc/self/exe)\n";
  }
  const TempDir scratch("bench-scale");
  const fs::path dir = scratch.path();
  // The capture (PNG), its ingested copy and the BC1 texture: about 1.2 bytes a texel.
  const uint64_t disk_need = uint64_t(grid) * grid * res * res * 3 / 2;
  std::error_code ec;
  const fs::space_info space = fs::space(dir, ec);
  if (!ec && space.available < disk_need)
    return t.str() + "  skipped: " + gib_text(disk_need) + " of disk needed in " +
           dir.parent_path().string() + ", " + gib_text(space.available) + " free\n";

  const bool gpu = gpu_description().rfind("GPU: none", 0) != 0;
  const std::string quiet = "--quiet";
  const std::string size = std::to_string(grid) + "x" + std::to_string(grid);
  const std::string view = std::to_string(res) + "x" + std::to_string(res);
  // make_bench_capture's geometry: spacing 5 cm, the ST plane 1 m away, 1 m square.
  const double spacing = 0.05, radius = 0.4 * spacing * grid;
  {
    std::ofstream m(dir / "capture.json");
    m << "{\"format\": \"lfedit-grid\", \"folder\": \"synthetic.lf/views\", \"images\": "
         "\"r{row:03}_c{col:03}.png\", \"grid\": {\"rows\": "
      << grid << ", \"cols\": " << grid << "}, \"spacing\": " << spacing
      << ", \"st\": {\"depth\": 1.0, \"half_width\": 0.5, \"half_height\": 0.5}}\n";
    std::ofstream s(dir / "refocus.lfs");
    s << std::setprecision(17) << "lightfield L = load(\"" << (dir / "capture.lf").string()
      << "\")\nrender sum(i in disk(center: (0, 0, 0), right: (" << radius << ", 0, 0), up: (0, "
      << radius << ", 0), samples: 64)) project(i, plane(center: (0, 0, -1), right: (0.5, 0, 0), "
      << "up: (0, 0.5, 0)), L)\n";
  }
  struct Step {
    std::string name;
    std::vector<std::string> args;
  };
  std::vector<Step> steps = {
      {"make the capture (synthetic)",
       {"bench", "pack", "--make-capture", (dir / "synthetic.lf").string(), "--grid", size,
        "--view-size", view, quiet}},
      {"ingest grid",
       {"ingest", "grid", (dir / "capture.json").string(), "-o", (dir / "capture.lf").string(),
        "--quiet"}},
      {"pack --format bc1",
       {"pack", (dir / "capture.lf").string(), "--format", "bc1", "--encoder", "stb-hq", quiet}},
  };
  if (gpu) {
    steps.push_back({"render gpu 512x512, 64-sample disk",
                     {"render", (dir / "refocus.lfs").string(), "-o", (dir / "out.png").string(),
                      "--size", "512x512", "--backend", "gpu", quiet}});
  }
  steps.push_back({"render cpu 128x128, 64-sample disk",
                   {"render", (dir / "refocus.lfs").string(), "-o", (dir / "out_cpu.png").string(),
                    "--size", "128x128", "--backend", "cpu", quiet}});

  t << "  " << std::left << std::setw(36) << "step" << std::right << std::setw(10) << "seconds"
    << std::setw(14) << "peak RSS\n";
  for (const Step& step : steps) {
    if (!options.quiet) std::fprintf(stderr, "bench scale: %s ...\n", step.name.c_str());
    const StepResult r = run_step(step.name, program, step.args, dir);
    t << "  " << std::left << std::setw(36) << r.name << std::right << std::setw(10)
      << fmt(r.seconds, 1) << std::setw(14) << (r.peak ? gib_text(r.peak) : std::string("-"));
    if (r.status != 0) {
      t << "  failed (exit " << r.status << "): " << r.log << "\n";
      // A later step reads what this one should have written.
      if (step.name != steps.back().name && step.args[0] != "render") break;
      continue;
    }
    t << "\n";
  }
  if (!gpu) t << "  (no GPU here: " << gpu_description() << "; the GPU render row is left out)\n";
  t << "  threads: " << worker_count() << "\n";
  return t.str();
}

}  // namespace lf
