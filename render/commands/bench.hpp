// `lfedit bench render`: rendering time against error on both backends, and what the render
// commands' benchmarks share. Private to the render commands; not part of the public API.
#pragma once

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace lf {

struct BenchOptions {
  bool quick = false;  // small sizes, for a smoke run
  std::string csv;     // also write the table here when set
  bool quiet = false;
  std::string backend = "both";  // cpu, gpu or both (side by side, with their ratio)
  bool paper_sizes = true;       // also the paper's light field sizes
  std::string hci;               // an HCI cotton folder, for the OpenCV shift-and-sum peer
  bool scale = true;             // the scale table (bench_scale) at the end of a full run
  int scale_grid = 32;           // its capture: scale_grid^2 views of scale_view^2
  int scale_view = 1024;
  std::string program;  // the lfedit that bench_scale runs for each step; empty: this program
};

// The middle value (the upper of the two middle ones for an even count); NaN for none.
double median(std::vector<double> v);
// A table cell: fixed-point with `precision` digits, "-" for NaN (not measured), "inf".
std::string fmt(double v, int precision);

// A temporary folder of this process's own (two benchmarks at once do not share one), removed
// with everything in it when the run ends, by error or not.
class TempDir {
 public:
  explicit TempDir(const std::string& what) {
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() /
            ("lfedit-" + what + "-" + std::to_string(::getpid()) + "-" + std::to_string(stamp));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The scale table: a synthetic capture of scale_grid^2 views of scale_view^2 (32x32x1024²: 4 GiB
// as RGBA8) made, ingested (ingest grid), packed (pack --format bc1) and rendered (a 64-sample
// disk refocus, GPU at 512² where there is one, CPU at 128²), each step a child lfedit whose
// time and own peak resident memory are its row. Temporary files in a TempDir; skipped (said so)
// without the disk for them. (bench_scale.cpp)
std::string bench_scale(const BenchOptions& options);

// `lfedit bench render`: rendering time against error on both backends; returns the table.
std::string bench_render(const BenchOptions& options);

}  // namespace lf
