// `lfedit bench render`: rendering time against error on both backends. Private to the render
// commands; not part of the public API.
#pragma once

#include <string>

namespace lf {

struct BenchOptions {
  bool quick = false;  // small sizes, for a smoke run
  std::string csv;     // also write the table here when set
  bool quiet = false;
  std::string backend = "both";  // cpu, gpu or both (side by side, with their ratio)
  bool paper_sizes = true;       // also the paper's light field sizes
  std::string hci;               // an HCI cotton folder, for the OpenCV shift-and-sum peer
};
// `lfedit bench render`: rendering time against error on both backends; returns the table.
std::string bench_render(const BenchOptions& options);

}  // namespace lf
