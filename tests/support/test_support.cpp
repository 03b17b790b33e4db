#include "test_support.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

extern char** environ;

namespace lf::test {

std::filesystem::path shared_data() {
  std::filesystem::path p = std::filesystem::path(LF_SOURCE_DIR).parent_path() / "shared" / "data";
  if (std::filesystem::is_directory(p)) return p;
  return {};
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "misc";
  for (char& c : name)
    if (c == '/') c = '_';
  std::filesystem::path dir = std::filesystem::path(LF_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

CommandResult run_lfedit(const std::string& args) {
  std::string cmd = std::string("'") + LFEDIT_EXE + "' " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) {
    r.exit_code = -1;
    return r;
  }
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string ProcessResult::how() const {
  if (timed_out) return "killed after its time limit (" + std::to_string(wall_s) + " s)";
  if (exited) return "exit " + std::to_string(exit_code);
  return "signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
}

ProcessResult run_lfedit_argv(const std::vector<std::string>& args, double timeout_s,
                              const std::vector<std::string>& env) {
  ProcessResult r;
  // The child's own peak, written by lfedit as it exits (memory_budget.hpp, LFEDIT_PEAK_FILE).
  char peak_name[] = "/tmp/lfedit-peak-XXXXXX";
  const int peak_fd = ::mkstemp(peak_name);
  if (peak_fd >= 0) ::close(peak_fd);

  std::vector<std::string> argv_s{LFEDIT_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) env_s.emplace_back(*e);
  if (peak_fd >= 0) env_s.push_back(std::string("LFEDIT_PEAK_FILE=") + peak_name);
  for (const auto& e : env) env_s.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ADD_FAILURE() << "pipe: " << std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (rc != 0) {
    ADD_FAILURE() << "posix_spawn " << argv[0] << ": " << std::strerror(rc);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    return r;
  }
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  struct pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  while (open_fds > 0) {
    const double left = timeout_s - elapsed();
    if (left <= 0.0) {
      ::kill(pid, SIGKILL);
      r.timed_out = true;
      break;
    }
    const int n = ::poll(fds, 2, int(std::min(left, 1.0) * 1000.0) + 1);
    if (n < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t got = ::read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        sinks[i]->append(buf, size_t(got));
      } else if (got == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  struct rusage usage {};
  while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  r.wall_s = elapsed();
  r.maxrss_bytes = uint64_t(usage.ru_maxrss) * 1024;  // Linux reports KiB
  if (WIFEXITED(status)) {
    r.exited = true;
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  if (peak_fd >= 0) {
    std::ifstream in(peak_name);
    unsigned long long peak = 0;
    if (in >> peak) r.peak_bytes = peak;
    ::unlink(peak_name);
  }
  return r;
}

float max_abs_diff(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return INFINITY;
  float m = 0.0f;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(a.pixels[i][c] - b.pixels[i][c]));
  return m;
}

bool all_finite(const Image& img) {
  for (const auto& p : img.pixels)
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(p[c])) return false;
  return true;
}

double psnr_alpha(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return -INFINITY;
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = double(a.pixels[i].a) - b.pixels[i].a;
    sum += d * d;
  }
  if (sum == 0.0 || a.pixels.empty()) return INFINITY;
  return 10.0 * std::log10(double(a.pixels.size()) / sum);
}

double psnr_rgba(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return -INFINITY;
  return std::min(psnr_srgb(a, b), psnr_alpha(a, b));
}

}  // namespace lf::test
