// Synthetic calibration problems with known answers, for the tests and `bench calib`: a planar
// grid of cameras, checkerboard shots in front of it, corners projected with lf::project plus
// Gaussian noise, and initial values perturbed from the truth as a detection-and-initialisation
// stage would give them.
#pragma once

#include <array>
#include <vector>

#include "lf/calib.hpp"

namespace lf {

struct SyntheticRigOptions {
  int cols = 3, rows = 3;     // cameras per row and per column
  double pitch = 0.05;        // camera spacing on the rig plane (z = 0), metres
  double rotation_deg = 3.0;  // true cameras: random rotation up to this angle
  double position_m = 0.002;  // true cameras: centre offsets up to this, per axis
  int width = 1280, height = 960;
  double focal = 1100.0;  // true fx; fy = focal * 1.002
  std::array<double, 5> distortion{-0.1, 0.015, 0.0004, -0.0003, 0.0};
  BoardSpec board{9, 6, 0.035};
  int shots = 15;
  double tilt_min_deg = 15.0, tilt_max_deg = 45.0;  // board tilt against the rig plane
  double depth_min = 0.7, depth_max = 1.3;          // board centre depth, metres
  double spread = 1.0;     // board centres over the rig's extent times this (plus 0.15 m)
  double noise_px = 0.01;  // Gaussian corner noise, pixels
  // Initial values: focal x (1 +- focal_frac), principal point +- pp_px, zero distortion,
  // poses +- pose_m per axis and rotated by up to pose_deg (cameras other than camera 0, whose
  // pose is exact: it is the gauge, and every board).
  double focal_frac = 0.03, pp_px = 5.0, pose_m = 0.003, pose_deg = 1.0;
  unsigned seed = 1;
};

struct SyntheticRig {
  CalibProblem problem;
  std::vector<CameraModel> truth;  // per camera
  std::vector<Pose> true_boards;   // per shot
};

// Detections whose corners are not all inside the image (or are behind the camera) are left out;
// a camera may end up with few or none (solve_rig then says so).
SyntheticRig make_synthetic_rig(const SyntheticRigOptions& options);

}  // namespace lf
