// The calibration commands, for the lfedit program's table (render/app/): `lfedit calib`, and
// `lfedit bench calib` (the program routes `bench calib` here: the bench command belongs to the
// render commands, which do not depend on calibration).
#pragma once

#include <string>
#include <vector>

#include "args.hpp"

namespace lf {

std::vector<Command> calib_commands();

// lfedit bench calib [...]: the arguments after "calib".
int run_bench_calib(const std::vector<std::string>& args);
extern const char* const kBenchCalibUsageText;

}  // namespace lf
