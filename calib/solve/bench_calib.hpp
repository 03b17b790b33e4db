// The calibration benchmark (`lfedit bench calib`): synthetic square rigs of several sizes
// solved with each linear solver, against the known truth.
#pragma once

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
};

// A table, one row per rig size and solver: cameras, detections, reprojection RMS (px), the
// largest camera-centre error (mm) and focal error (%) against the truth, seconds, iterations.
std::string bench_calib(const BenchCalibOptions& options = {});

}  // namespace lf
