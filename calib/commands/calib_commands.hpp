// The calibration commands, for the lfedit program's table (render/app/): `lfedit calib`.
#pragma once

#include <vector>

#include "args.hpp"

namespace lf {

std::vector<Command> calib_commands();

}  // namespace lf
