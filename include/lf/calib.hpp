// Calibration of camera arrays from checkerboard shots (calib/): the problem the bundle
// adjustment solves and what it returns. Shared by board detection and initialisation, the Ceres
// solver, the rig-frame fit, RIG.json and `lfedit calib`.
//
// Frames: a board's own frame has its inner corner (i, j) (i along the board's columns, j along
// its rows, as OpenCV orders detected corners: row-major, `cols` per row) at
// (i * square, j * square, 0). The solver's frame is arbitrary (the gauge is fixed by holding one
// camera's pose); calib's rig-frame fit moves the solution into the rig frame of RIG.json.
// Image points are in OpenCV's pixel convention (pixel centres at integers), lf/camera.hpp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lf/camera.hpp"

namespace lf {

struct BoardSpec {
  int cols = 0, rows = 0;  // inner corners per row and per column (OpenCV's patternSize)
  double square = 0.0;     // side of one square, metres
  int corners() const { return cols * rows; }
  // Corner k (row-major) in the board's frame.
  Vec3 corner(int k) const { return Vec3((k % cols) * square, (k / cols) * square, 0.0); }
};

// A rigid transform: p' = rotation * p + translation.
struct Pose {
  Mat3 rotation{1.0};
  Vec3 translation{0.0};
  Vec3 apply(const Vec3& p) const { return rotation * p + translation; }
};

// One camera's view of the whole board in one shot.
struct BoardDetection {
  int camera = -1;           // index into CalibProblem::cameras
  int shot = -1;             // index into CalibProblem::shots
  std::vector<Vec2> points;  // board.corners() image points, row-major board order
};

struct CalibCamera {
  std::string name;           // for messages (the folder name)
  int width = 0, height = 0;  // image size in pixels
  CameraModel initial;        // initial intrinsics, distortion and pose (solver frame)
};

struct CalibProblem {
  BoardSpec board;
  std::vector<CalibCamera> cameras;
  std::vector<std::string> shots;    // shot names (file names), for messages
  std::vector<Pose> initial_boards;  // per shot: board frame -> solver frame
  std::vector<BoardDetection> detections;
};

enum class CalibSolver { Auto, DenseSchur, SparseSchur, IterativeSchur };

// Which of OpenCV's distortion coefficients a camera's fit moves (the others are held at 0):
// k1; k1, k2; k1, k2, p1, p2; or all five with k3. Auto chooses per camera from how far into
// the image its detected corners reach (the fraction of the half-diagonal): under 0.3, k1;
// from 0.5, k1 k2 p1 p2 (OpenCV's advice: k3 only for lenses whose edges the data reach);
// between, k1 k2 p1 p2 where they lower the camera's Bayesian information criterion, else k1;
// from 0.8, k3 too where it lowers that criterion. A chosen model
// that folds inside the image (distortion_folds) is replaced by the next simpler one that
// does not; a model the user forces may not fold (lf::Error naming the camera and the radius).
enum class LensModel { Auto, K1, K1K2, K1K2P, Full };
const char* lens_model_name(LensModel m);  // "auto", "k1", "k1k2", "k1k2p", "full"
// The model of a name as lens_model_name writes it; nothing for another word.
std::optional<LensModel> parse_lens_model(const std::string& name);

struct CalibSolveOptions {
  CalibSolver solver = CalibSolver::Auto;  // Auto: dense Schur up to ~40 cameras, else sparse
  int max_iterations = 100;
  double robust_scale_px = 1.0;  // Huber loss scale on reprojection residuals, pixels; 0 = none
  int gauge_camera = 0;          // the camera whose pose is held fixed (the gauge)
  int threads = 0;               // 0 = worker_count()
  bool quiet = true;
  double expected_noise_px = 0.5;  // detection noise; a warning when an RMS exceeds 3x this
  bool covariance = true;          // one-sigma uncertainties from ceres::Covariance
  LensModel lens = LensModel::Auto;
};

struct CalibCameraResult {
  CameraModel model;                      // solver frame
  double rms_px = 0.0;                    // reprojection RMS over this camera's corners
  int detections = 0;                     // shots it saw the whole board in
  double sigma_fx = 0.0, sigma_fy = 0.0;  // one-sigma uncertainties from the covariance, pixels
  double sigma_cx = 0.0, sigma_cy = 0.0;
  double sigma_center_m = 0.0;        // one-sigma of the camera centre (largest axis), metres
  LensModel lens = LensModel::K1K2P;  // the distortion terms fitted (never Auto)
  std::string lens_reason;            // why that model: the reach, the criterion, a fold
  double reach = 0.0;  // the detected corners' farthest distance from the image centre, in
                       // half-diagonals
};

struct CalibSolution {
  std::vector<CalibCameraResult> cameras;
  std::vector<Pose> boards;  // per shot: board frame -> solver frame
  double rms_px = 0.0;       // over every corner
  int iterations = 0;
  double seconds = 0.0;
  CalibSolver solver_used = CalibSolver::DenseSchur;
  std::vector<std::string> warnings;  // named diagnostics ("calib: ...")
};

// One Ceres bundle adjustment of the whole rig (calib/solve/). Throws lf::Error naming the
// camera or shot when the problem is degenerate (a camera with no detection or with fewer than 3
// shots — its 9 intrinsics are always estimated —, a camera not connected to the gauge camera
// through shared shots, a detection with the wrong number of corners or a non-finite one, a
// camera or shot detected twice), and when a lens model forced by options.lens folds inside the
// image. Warnings ("calib: ..."): boards nearly fronto-parallel to a camera (all tilts under 10
// degrees), fewer than 5 shots for a camera, a reprojection RMS above 3x expected_noise_px,
// uncertainties that rest on a pseudo-inverse (the parameters the data leave undetermined
// named), a covariance that cannot be computed at all (the sigmas are then 0).
CalibSolution solve_rig(const CalibProblem& problem, const CalibSolveOptions& options = {});

const char* calib_solver_name(CalibSolver s);

// Whether the camera's distortion folds over inside its width x height image: the radial
// mapping r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing before the normalized radius of
// the image's corners and edge midpoints, or lf::undistort finds no inverse for one of them.
// A folding model cannot undistort the image; solve_rig never returns one.
bool distortion_folds(const CameraModel& camera, int width, int height);
// Where it folds: the normalized radius at which the radial mapping stops increasing, within
// the image's corner radius (or that radius itself when lf::undistort cannot reach a corner);
// nothing when it does not fold.
std::optional<double> distortion_fold_radius(const CameraModel& camera, int width, int height);

// The solver solve_rig uses for `requested` on a rig of `cameras` cameras: an explicit choice is
// kept (SparseSchur becomes IterativeSchur where the Ceres build has no sparse library); Auto is
// DenseSchur up to 40 cameras, SparseSchur (or IterativeSchur without one) beyond.
CalibSolver calib_solver_for(CalibSolver requested, int cameras);

}  // namespace lf
