// `lfedit view`, for the lfedit program's table (render/app/).
#pragma once

#include <vector>

#include "args.hpp"

namespace lf {

std::vector<Command> view_commands();  // render/view/view_command.cpp

}  // namespace lf
