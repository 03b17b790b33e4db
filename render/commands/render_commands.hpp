// The commands of the renderer's libraries, for the lfedit program's table (render/app/).
#pragma once

#include <string>
#include <vector>

#include "args.hpp"

namespace lf {

// info, render, lut, bench.
std::vector<Command> render_commands();

int run_render(const std::vector<std::string>& args);  // render/commands/render_command.cpp
int run_info(const std::vector<std::string>& args);    // render_command.cpp (light field + GPU)
int run_bench(const std::vector<std::string>& args);   // bench.cpp
int run_lut(const std::vector<std::string>& args);     // lut_command.cpp
// `lfedit bench lut` (bench_lut.cpp): the table against the direct trace, resolution by
// resolution; its usage is in the bench usage (render_command.cpp).
int run_bench_lut(const std::vector<std::string>& args);
extern const char* const kLutUsageText;  // lut_command.cpp

}  // namespace lf
