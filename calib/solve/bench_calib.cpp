// bench_calib (bench_calib.hpp).
#include "bench_calib.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "synthetic_rig.hpp"

namespace lf {

std::string bench_calib(const BenchCalibOptions& options) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-7s %7s %10s %-15s %9s %11s %9s %8s %5s\n", "rig", "cameras",
                "detections", "solver", "rms px", "centre mm", "focal %", "seconds", "iter");
  out += line;
  for (int n : options.sizes) {
    SyntheticRigOptions o;
    o.cols = o.rows = n;
    o.shots = options.shots;
    o.noise_px = options.noise_px;
    o.depth_min = 1.0;  // far enough that boards reach across the larger rigs
    o.depth_max = 1.8;
    o.seed = options.seed;
    const SyntheticRig rig = make_synthetic_rig(o);
    for (CalibSolver s : options.solvers) {
      CalibSolveOptions so;
      so.solver = s;
      so.threads = options.threads;
      so.covariance = options.covariance;
      const CalibSolution sol = solve_rig(rig.problem, so);
      double centre = 0.0, focal = 0.0;
      for (size_t c = 0; c < rig.truth.size(); ++c) {
        const CameraModel& m = sol.cameras[c].model;
        const CameraModel& t = rig.truth[c];
        centre = std::max(centre, glm::length(m.center - t.center));
        focal = std::max({focal, std::abs(m.intrinsics.fx / t.intrinsics.fx - 1.0),
                          std::abs(m.intrinsics.fy / t.intrinsics.fy - 1.0)});
      }
      char rig_name[32];
      std::snprintf(rig_name, sizeof rig_name, "%dx%d", n, n);
      std::snprintf(line, sizeof line, "%-7s %7zu %10zu %-15s %9.4f %11.4f %9.4f %8.2f %5d\n",
                    rig_name, rig.truth.size(), rig.problem.detections.size(),
                    calib_solver_name(sol.solver_used), sol.rms_px, centre * 1e3, focal * 100.0,
                    sol.seconds, sol.iterations);
      out += line;
    }
  }
  return out;
}

}  // namespace lf
