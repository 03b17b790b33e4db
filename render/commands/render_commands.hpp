// The commands of the renderer's libraries, for the lfedit program's table (render/app/).
#pragma once

#include <string>
#include <vector>

#include "args.hpp"

namespace lf {

// info, render, bench.
std::vector<Command> render_commands();

int run_render(const std::vector<std::string>& args);  // render/commands/render_command.cpp
int run_info(const std::vector<std::string>& args);    // render_command.cpp (light field + GPU)
int run_bench(const std::vector<std::string>& args);   // bench.cpp

}  // namespace lf
