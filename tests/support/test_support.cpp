#include "test_support.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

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
