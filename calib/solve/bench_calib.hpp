// The calibration benchmark (`lfedit bench calib`): synthetic square rigs of several sizes
// solved with each linear solver, against the known truth.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lf/calib.hpp"

namespace lf {

struct BenchCalibOptions {
  std::vector<int> sizes{4, 8, 16};  // n: an n x n rig
  std::vector<CalibSolver> solvers{CalibSolver::DenseSchur, CalibSolver::SparseSchur,
                                   CalibSolver::IterativeSchur};
  int shots = 20;
  double noise_px = 0.05;
  int threads = 2;
  bool covariance = false;  // time the covariance too
  unsigned seed = 1;
  std::filesystem::path csv;   // where to write the rows as CSV; empty: none
  std::filesystem::path plot;  // PNG of the errors against seconds via gnuplot; empty: beside csv
};

// A table, one row per rig size and solver: cameras, detections, reprojection RMS (px), the
// largest camera-centre error (mm) and focal error (%) against the truth, seconds, iterations.
// With options.csv the rows are also written (atomically) as CSV, and with options.plot (or
// beside the CSV) a PNG of the worst camera-centre error and the reprojection RMS against
// seconds, one series per solver, each point labelled by its rig; the plot is skipped (said in
// the table's last line) when gnuplot is not on PATH.
std::string bench_calib(const BenchCalibOptions& options = {});

}  // namespace lf
