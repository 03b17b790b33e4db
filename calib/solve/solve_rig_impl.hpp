// solve_rig with a choice of how the uncertainties are computed, for the tests: solve_rig uses
// the Schur-complement covariance (exact, fast on large rigs); ceres_covariance = true takes
// them from ceres::Covariance (dense SVD of the whole Jacobian, small rigs only) instead, the
// reference the tests compare with.
#pragma once

#include "lf/calib.hpp"

namespace lf::calib {

CalibSolution solve_rig_impl(const CalibProblem& problem, const CalibSolveOptions& options,
                             bool ceres_covariance);

}  // namespace lf::calib
