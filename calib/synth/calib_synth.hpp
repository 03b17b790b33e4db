// A synthetic camera array with a known answer, for calibration's tests and demo: a ROWS x COLS
// grid of cameras with known intrinsics, distortion and (slightly wrong) poses, checkerboard
// shots rendered as real 8-bit images, and scene shots of a textured photo lying on a plane.
//
// The generator's rig frame is that of RIG.json's convention: x right, y up, cameras near z = 0
// looking toward -z; camera (row, col) nominally at x = (col - (cols-1)/2) * pitch,
// y = ((rows-1)/2 - row) * pitch, then moved and tilted by small random errors.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lf/calib.hpp"
#include "lf/camera.hpp"
#include "lf/image.hpp"

namespace lf::synth {

struct SynthRigSpec {
  int rows = 3, cols = 3;
  double pitch = 0.08;            // metres between neighbouring cameras
  int width = 480, height = 360;  // image size, pixels
  double focal = 420.0;           // pixels (fx; fy = focal * 1.002)
  Distortion distortion{{-0.1, 0.02, 0.0005, -0.0003, 0.0}};
  double tilt_deg = 2.0;          // largest random tilt of a camera about each axis
  double position_error = 0.002;  // largest random offset of a camera centre per axis, metres
  BoardSpec board{9, 6, 0.04};
  int shots = 8;
  double board_depth = 0.9;                 // metres in front of the rig (mean, +- 15%)
  double spread_x = 0.08, spread_y = 0.05;  // board centres within +- these of the axis, metres
  double noise_sigma = 2.0;                 // Gaussian noise of the 8-bit board images, grey levels
  double scene_noise_sigma = 0.0;           // Gaussian noise of the scene shots, 8-bit sRGB levels
  // Shots placed off to the side so that some cameras do not see the whole board.
  bool partial_shots = true;
  unsigned seed = 1;
};

struct SynthRig {
  SynthRigSpec spec;
  std::vector<CameraModel> cameras;  // truth, rig frame, row-major (row 0 the top)
  std::vector<std::string> names;    // camera folder names: "cam_RR_CC"
  std::vector<std::string> shots;    // shot file names: "shot_NN.png"
  std::vector<Pose> boards;          // per shot: board frame -> rig frame
};

SynthRig make_synth_rig(const SynthRigSpec& spec);

// The true projections of shot `shot`'s board corners in camera `camera` (OpenCV pixels,
// row-major board order), and whether all of them lie at least `margin` pixels inside the image.
std::vector<Vec2> true_corners(const SynthRig& rig, int camera, int shot);
bool sees_whole_board(const SynthRig& rig, int camera, int shot, double margin);

// The 8-bit grey checkerboard image camera `camera` takes of shot `shot` (anti-aliased 4x4 per
// pixel, distortion applied, noise added), as an lf::Image whose colour decodes to exactly those
// 8-bit codes when written as PNG. The board has a white margin of one square around it; outside
// it the background is mid grey.
Image render_board_shot(const SynthRig& rig, int camera, int shot);

// Writes every camera's board shots as DIR/<camera name>/<shot name> (a camera that does not
// see the whole board of a shot still gets the image, unless `skip_unseen`). Returns the number
// of images written.
int write_board_shots(const SynthRig& rig, const std::filesystem::path& dir, bool skip_unseen);

// The colour (linear) of the synthetic photo at a point (x, y) of its plane, metres: smooth,
// band-limited colour texture.
Rgba photo_colour(double x, double y);
// Camera `camera`'s image of the photo lying on the plane z = -depth of the rig frame.
Image render_scene_shot(const SynthRig& rig, int camera, double depth);
// Writes every camera's scene shot as DIR/<camera name>.png.
void write_scene_shots(const SynthRig& rig, const std::filesystem::path& dir, double depth);

// The true solution in the rig frame as calib's rig-frame fit expects a solver's answer.
CalibSolution true_solution(const SynthRig& rig);

}  // namespace lf::synth
