// gnuplot_png and on_path (plot.hpp).
#include "plot.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "files.hpp"

namespace lf::detail {

namespace fs = std::filesystem;

namespace {

// `s` as a single-quoted gnuplot string ('' stands for a quote inside).
std::string gnuplot_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// `s` as a single-quoted shell word.
std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream dirs(path);
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (!d.empty() && ::access((fs::path(d) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::string gnuplot_png(const fs::path& png, const std::string& data, const std::string& commands,
                        int width, int height) {
  if (!on_path("gnuplot")) return "plot skipped: gnuplot is not on PATH";
  const fs::path target = without_trailing_slash(png);
  remove_stale_temporaries(target);  // what a killed plot left
  const fs::path data_file = temp_sibling(target, /*keep_extension=*/false).string() + ".dat";
  const fs::path script = temp_sibling(target, /*keep_extension=*/false).string() + ".gp";
  const fs::path tmp_png = temp_sibling(target, /*keep_extension=*/true);
  std::error_code ec;
  {
    std::ofstream d(data_file);
    d << data;
    std::ofstream g(script);
    g << "set terminal pngcairo size " << width << "," << height << "\n"
      << "set output " << gnuplot_quoted(tmp_png.string()) << "\n"
      << "datafile = " << gnuplot_quoted(data_file.string()) << "\n"
      << commands << "\nunset output\n";
    if (!d || !g) {
      d.close();
      g.close();
      fs::remove(data_file, ec);
      fs::remove(script, ec);
      return "plot failed: cannot write scratch files beside " + target.string();
    }
  }
  const std::string command = "gnuplot " + shell_quoted(script.string()) + " 2>&1";
  const int rc = std::system(command.c_str());
  fs::remove(data_file, ec);
  fs::remove(script, ec);
  if (rc != 0 || !fs::is_regular_file(tmp_png, ec) || fs::file_size(tmp_png, ec) == 0) {
    fs::remove(tmp_png, ec);
    return "plot failed: gnuplot exited with status " + std::to_string(rc);
  }
  fs::rename(tmp_png, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp_png, ignored);
    return "plot failed: cannot rename the plot to " + target.string() + ": " + ec.message();
  }
  return "plot: " + target.string();
}

}  // namespace lf::detail
