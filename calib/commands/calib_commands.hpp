// The calibration commands, for the lfedit program's table (render/app/): `lfedit calib`, and
// `lfedit bench calib` (the program routes `bench calib` here: the bench command belongs to the
// render commands, which do not depend on calibration).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "args.hpp"
#include "calib_rig.hpp"
#include "lf/calib.hpp"

namespace lf {

std::vector<Command> calib_commands();

// What `lfedit calib` does, for the command and the demo: detect the boards in SHOTS_DIR (one
// folder per camera, rows x cols of them), initialise, solve, fit the rig frame and write
// RIG.json. Every warning of every stage is in `warnings`.
struct CalibRun {
  CalibProblem problem;
  CalibSolution solution;
  RigFrame rig;
  std::vector<std::string> warnings;
};
CalibRun calibrate_shots(const std::filesystem::path& shots_dir, const BoardSpec& board, int rows,
                         int cols, const RigFrameOptions& frame, const CalibSolveOptions& solve,
                         const std::filesystem::path& rig_json, bool quiet);

// lfedit bench calib [...]: the arguments after "calib".
int run_bench_calib(const std::vector<std::string>& args);
extern const char* const kBenchCalibUsageText;

}  // namespace lf
