// Shared helpers for the test suites: where the real data is, scratch folders, running the
// lfedit program, and image comparisons.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lf/error.hpp"
#include "lf/image.hpp"

namespace lf::test {

// ../shared/data beside the source tree, or empty when absent.
std::filesystem::path shared_data();
// A fresh, empty scratch folder under the build tree, unique per test.
std::filesystem::path scratch_dir();

struct CommandResult {
  int exit_code = 0;
  std::string output;  // stdout and stderr together
};
// Runs the built lfedit with `args` (a shell-quoted string) and captures its output.
CommandResult run_lfedit(const std::string& args);

// How a child process ended, with its output kept apart and what it cost.
struct ProcessResult {
  bool exited = false;     // it returned from main or called exit (not ended by a signal)
  int exit_code = -1;      // when exited
  int signal = 0;          // the signal that ended it, when not exited
  bool timed_out = false;  // killed (SIGKILL) by run_process after its time limit
  std::string out, err;    // stdout, stderr
  double wall_s = 0.0;     // from spawn to reaping
  // ru_maxrss from wait4, in bytes. Linux carries the parent's high-water mark into the child
  // at fork and exec, so this is an upper bound on the child's own peak (this test process is
  // small); peak_bytes is the child's own VmHWM where lfedit wrote it (LFEDIT_PEAK_FILE), else 0.
  uint64_t maxrss_bytes = 0;
  uint64_t peak_bytes = 0;
  // "exit 1", "signal 11 (Segmentation fault)", "killed after 60 s": for failure messages.
  std::string how() const;
};
// Runs the built lfedit with `args` (one argument each, no shell) by posix_spawn, reading its
// stdout and stderr apart and reaping it with wait4; SIGKILL after `timeout_s`. `env` adds
// NAME=VALUE entries to this process's environment for the child alone.
ProcessResult run_lfedit_argv(const std::vector<std::string>& args, double timeout_s = 60.0,
                              const std::vector<std::string>& env = {});

// Largest absolute difference over all channels.
float max_abs_diff(const Image& a, const Image& b);
// True when no channel of any pixel is NaN or Inf.
bool all_finite(const Image& img);
// PSNR over alpha alone (peak 1); infinite when every alpha is equal.
double psnr_alpha(const Image& a, const Image& b);
// The lower of psnr_srgb (colour) and psnr_alpha: what a comparison of two backends asserts, so
// that a wrong output alpha fails it as a wrong colour does.
double psnr_rgba(const Image& a, const Image& b);

// Sets an environment variable (LFEDIT_EGL_PLATFORM, LFEDIT_MEMORY_LIMIT, ...) for its scope,
// restoring what was there, set or not.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// The message of the lf::Error that `f` throws, or "" (and a test failure) when it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an lf::Error";
  return "";
}

}  // namespace lf::test

// Skips the current test when ../shared/data/<sub> is absent (a user's fresh clone).
#define LF_REQUIRE_DATA(sub)                                                         \
  do {                                                                               \
    if (::lf::test::shared_data().empty() ||                                         \
        !std::filesystem::exists(::lf::test::shared_data() / (sub)))                 \
      GTEST_SKIP() << "real data ../shared/data/" << (sub) << " is absent; skipped"; \
  } while (0)
