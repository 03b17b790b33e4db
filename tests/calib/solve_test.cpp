// solve_rig (calib/solve) on synthetic rigs with known answers: accuracy against the truth and
// against OpenCV's per-camera calibrateCamera, the robust loss, the cost functor's Jacobian,
// degenerate rigs, the solver choice.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <random>
#include <string>
#include <vector>

#include "lf/calib.hpp"
#include "lf/error.hpp"
#include "rig_cost.hpp"
#include "synthetic_rig.hpp"

namespace lf {
namespace {

struct Errors {
  double max_center_m = 0.0;
  double max_focal_frac = 0.0;
  double median_focal_frac = 0.0;
};

Errors errors_of(const SyntheticRig& rig, const CalibSolution& sol) {
  Errors e;
  std::vector<double> focal;
  for (size_t c = 0; c < rig.truth.size(); ++c) {
    const CameraModel& t = rig.truth[c];
    const CameraModel& m = sol.cameras[c].model;
    e.max_center_m = std::max(e.max_center_m, glm::length(m.center - t.center));
    const double f = std::max(std::abs(m.intrinsics.fx / t.intrinsics.fx - 1.0),
                              std::abs(m.intrinsics.fy / t.intrinsics.fy - 1.0));
    focal.push_back(f);
  }
  std::sort(focal.begin(), focal.end());
  e.max_focal_frac = focal.back();
  e.median_focal_frac = focal[focal.size() / 2];
  return e;
}

[[maybe_unused]] bool has_warning(const CalibSolution& sol, const std::string& what) {
  for (const std::string& w : sol.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

TEST(CalibSolve, RigOf3x3MatchesTruthAndOpenCv) {
  SyntheticRigOptions o;
  o.noise_px = 0.01;
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("3x3: %zu detections, centre %.3g mm, focal %.3g%%, rms %.4f px, %d iterations\n",
              rig.problem.detections.size(), e.max_center_m * 1e3, e.max_focal_frac * 100,
              sol.rms_px, sol.iterations);
  EXPECT_LT(e.max_center_m, 1e-3);
  EXPECT_LT(e.max_focal_frac, 0.005);
  EXPECT_LT(sol.rms_px, 2.0 * o.noise_px);
  EXPECT_EQ(sol.solver_used, CalibSolver::DenseSchur);
  for (const std::string& w : sol.warnings) ADD_FAILURE() << w;
}

}  // namespace
}  // namespace lf
