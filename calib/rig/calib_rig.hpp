// The rig frame and RIG.json (calib/rig/): moves a solved calibration (solver frame) into the
// frame RIG.json and `lfedit ingest rig` use, chooses the ST plane and its rectangle, computes
// each camera's rectifying homography, and writes RIG.json.
//
// Rig frame: origin at the centroid of the camera centres; z the normal of the plane fitted to
// the centres (least squares, SVD), oriented so that the cameras look toward -z; x along the
// grid's columns (col increasing), y = z x x (up when row 0 is the top row); metres (the board's
// square sets the scale). A collinear rig (one row or one column) takes z from the cameras' mean
// viewing direction (made orthogonal to the line); one camera takes its own axes.
// ST plane: z = -st_depth (default: the median depth of the board centres over all detections).
// ST rectangle: centred on the z axis, with the view size's aspect (square texels), the largest
// such that every camera sees all of it through its undistorted image bounds.
//
// RIG.json: the fields `lfedit ingest rig` reads (lf/readers.hpp) plus the calibration:
//   {
//     "format": "lfedit-rig",
//     "grid": {"rows": R, "cols": C},
//     "st": {"depth": D, "half_width": HW, "half_height": HH},   // metres, rig frame
//     "view_size": {"width": W, "height": H},                     // texels of the ST rectangle
//     "calibration_rms_px": 0.21,      // reprojection RMS over every corner, pixels
//     "board": {"cols": 9, "rows": 6, "square": 0.025},           // inner corners, metres
//     "cameras": [{                    // row-major, row 0 the top row
//       "name": "cam_00_00",           // the camera's folder name
//       "image": "cam_00_00.png",      // its scene image in IMAGES_DIR: "<name>.png"
//       "row": 0, "col": 0,
//       "position": [x, y],            // centre's x, y in the rig frame, metres
//       "homography": [[..], [..], [..]],  // undistorted image point -> ST texel, both in the
//                                      //   CORNER convention (pixel centres at +0.5), row-major
//       "intrinsics": {"fx": .., "fy": .., "cx": .., "cy": ..},  // pixels, OpenCV convention
//                                      //   (pixel centres at integers)
//       "distortion": [k1, k2, p1, p2, k3],  // OpenCV's radial-tangential model (lf/camera.hpp)
//       "center": [x, y, z],           // camera centre, rig frame, metres
//       "rotation": [[..], [..], [..]],  // rig frame -> camera frame (rows = camera axes x
//                                      //   right, y down, z forward, in rig coordinates)
//       "rms_px": 0.2,                 // this camera's reprojection RMS, pixels
//       "detections": 7,               // shots it saw the whole board in
//       "sigma": {"fx": .., "fy": .., "cx": .., "cy": .., "center_m": ..}  // one-sigma, from
//     }, ...]                          //   the solver's covariance (pixels; metres)
//   }
// The homography H is K-based: an ideal (undistorted) camera pixel p (OpenCV convention) maps
// to the plane point where its ray meets z = -D, then to the texel
// s = (x + HW) / (2 HW) * W, t = (HH - y) / (2 HH) * H; H = A * inverse(K R [e1 e2 -D e3 - C])
// * T(-0.5), A that plane-to-texel map, T the shift from the corner to the OpenCV convention.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lf/calib.hpp"

namespace lf {

struct RigFrameOptions {
  double st_depth = 0.0;                // metres; 0: the median board depth
  int view_width = 0, view_height = 0;  // 0: the first camera's image size
};

struct RigCameraEntry {
  std::string name;
  int row = 0, col = 0;
  int width = 0, height = 0;  // image size
  CameraModel model;          // rig frame
  double homography[3][3] = {};
  double rms_px = 0.0;
  int detections = 0;
  double sigma_fx = 0.0, sigma_fy = 0.0, sigma_cx = 0.0, sigma_cy = 0.0, sigma_center_m = 0.0;
  LensModel lens = LensModel::K1K2P;  // the distortion terms fitted, and why
  std::string lens_reason;
};

struct RigFrame {
  int rows = 0, cols = 0;
  Vec3 origin{0.0};  // solver frame
  Mat3 axes{1.0};    // solver -> rig rotation (rows: the rig's x, y, z in solver coordinates)
  double st_depth = 0.0, half_width = 0.0, half_height = 0.0;
  int view_width = 0, view_height = 0;
  double rms_px = 0.0;
  BoardSpec board;
  std::vector<RigCameraEntry> cameras;  // row-major
  std::vector<Pose> boards;             // per shot: board frame -> rig frame
  std::vector<std::string> warnings;
};

// The rig frame of a solution. problem.cameras are row-major over a rows x cols grid. lf::Error
// when the grid does not match the camera count, or when no ST rectangle is seen by every
// camera (naming the camera that does not see the plane's centre).
RigFrame fit_rig_frame(const CalibProblem& problem, const CalibSolution& solution, int rows,
                       int cols, const RigFrameOptions& options = {});

// The homography of one camera (rig frame) onto the ST rectangle, as RIG.json holds it.
void st_homography(const CameraModel& camera, double st_depth, double half_width,
                   double half_height, int view_width, int view_height, double h[3][3]);

// RIG.json's text, and writing it atomically. Non-finite values are an internal error.
std::string rig_json_text(const RigFrame& rig);
void write_rig_json(const std::filesystem::path& file, const RigFrame& rig);

}  // namespace lf
