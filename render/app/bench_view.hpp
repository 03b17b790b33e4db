// `lfedit bench view` (bench_view.cpp): lfedit view's frame time while dragging and when still,
// on the figure scenes.
#pragma once

#include <string>
#include <vector>

namespace lf {

extern const char* const kBenchViewUsageText;
int run_bench_view(const std::vector<std::string>& args);

}  // namespace lf
