// Plane + parallax calibration of a camera array (calib/parallax/), after Vaish, Wilburn, Joshi
// and Levoy, "Using plane + parallax for calibrating dense camera arrays" (CVPR 2004).
//
// For arrays where only a reference plane is known: every camera i sees a planar target (the
// reference plane) and a set of points off that plane. The homography H_i maps camera i's image
// onto the reference camera's image for points of the plane. A point j off the plane, seen by
// camera i at x_ij and by the reference camera at x_rj, keeps a residual parallax after the warp:
//
//     p_ij = H_i(x_ij) - x_rj = dx_i * d_j
//
// when the camera centres lie on a plane parallel to the reference plane and to the reference
// camera's image plane (rotations of the cameras about their centres are absorbed by H_i): dx_i
// is camera i's displacement from the reference camera in that plane (in the reference image's
// axes, scaled by its focal lengths), d_j = (1 / Z0 - 1 / Z_j) with Z0 the plane's depth and Z_j
// the point's depth. The 2N x P matrix of parallax components (rows 2i, 2i+1: x and y of camera
// i; one column per point) is therefore rank 1; its SVD gives the camera displacements and the
// relative depths up to one global scale (and a common sign).
//
// Points are in OpenCV's pixel convention (pixel centres at integers), lf/camera.hpp; every
// figure is double precision.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lf/camera.hpp"

namespace lf {

// The homography mapping `from` onto `to` (to ~ H from, homogeneous, H normalized to unit
// Frobenius norm with H[2][2] >= 0) by the direct linear transform: the null vector of the 2n x 9
// system, by SVD, in double precision. With `normalize` (the default), Hartley's normalization is
// applied first: each point set is translated to its centroid and scaled to a mean distance of
// sqrt(2), the DLT is solved there and the result is de-normalized; without it the raw
// coordinates go into the system (ill-conditioned for pixel coordinates far from the origin; for
// comparison only).
// Throws lf::Error when there are fewer than 4 correspondences, the two lists differ in length, a
// point is not finite, or the fit is singular (the points coincide or are collinear, so the null
// space has more than one dimension, or the resulting H is singular).
Mat3 fit_homography(const std::vector<Vec2>& from, const std::vector<Vec2>& to,
                    bool normalize = true);

// x' = H x in inhomogeneous coordinates (H column-major, glm). Non-finite where the point maps to
// infinity.
Vec2 apply_homography(const Mat3& h, const Vec2& x);

// RMS over the points of |H(from_k) - to_k| (pixels, 2D distance).
double homography_rms_px(const Mat3& h, const std::vector<Vec2>& from, const std::vector<Vec2>& to);

// Fixes the global scale of the positions: the distance between cameras a and b (e.g. two
// neighbours of a grid, `distance` = the pitch in the unit wanted). Unset (a < 0): positions are
// normalized so that their RMS distance from the reference camera is 1.
struct PlaneParallaxScale {
  int camera_a = -1;
  int camera_b = -1;
  double distance = 0.0;
};

struct PlaneParallaxInput {
  // Per camera, the image points of the reference plane's target, in the same order in every
  // camera (at least 4, not collinear).
  std::vector<std::vector<Vec2>> plane_points;
  // Per camera, the image points off the plane, the same points in the same order in every
  // camera (at least 2).
  std::vector<std::vector<Vec2>> offplane_points;
  int reference = 0;                      // the reference camera's index
  std::vector<std::string> camera_names;  // for messages and the report; empty: "camera i"
  PlaneParallaxScale scale;
};

// The rank-1 factorization of a parallax matrix (see factor_parallax).
struct ParallaxFactorization {
  std::vector<Vec2> positions;          // per camera: its displacement from the reference
  std::vector<double> relative_depths;  // per point: its relative depth term d_j
  double rank1_residual_px = 0.0;       // RMS over all components of the parallax the rank-1 part
                                        // does not explain (pixels)
  double parallax_rms_px = 0.0;         // RMS over all components of the parallax itself (pixels)
  double singular_ratio = 0.0;          // second / first singular value (0 for an ideal array)
  double first_singular = 0.0, second_singular = 0.0;
};

struct PlaneParallaxResult {
  std::vector<Mat3> homographies;         // per camera: its image -> the reference image
  std::vector<double> homography_rms_px;  // per camera: the fit's RMS residual on the plane
  // Per camera: its displacement from the reference camera, in the reference image's axes (x
  // right, y down; each axis scaled by that axis's focal length, so with square pixels simply the
  // camera centre's offset), up to the global scale fixed by PlaneParallaxInput::scale. The sign
  // is chosen so that the mean relative depth is >= 0 (most points beyond the plane); where most
  // points are nearer than the plane, the true positions are the negatives (both signs explain
  // the parallax equally).
  std::vector<Vec2> positions;
  // Per off-plane point: d_j with positions[i] * d_j = the parallax in pixels. When the scale is
  // the true distance between cameras (metres) and the pixels are square, d_j = f (1/Z0 - 1/Z_j)
  // in pixels per metre, f the reference camera's focal length.
  std::vector<double> relative_depths;
  double rank1_residual_px = 0.0;  // RMS (per component, pixels) of the parallax not explained
  double parallax_rms_px = 0.0;    // RMS (per component, pixels) of the parallax itself
  double singular_ratio = 0.0;     // second / first singular value of the parallax matrix
  int reference = 0;
  double scale_factor = 1.0;  // positions = scale_factor * unit-RMS positions
};

// The homographies of every camera to the reference camera, fitted from the plane points
// (Hartley-normalized DLT; the reference camera's is the identity), and their RMS residuals.
// Throws lf::Error naming the camera for a missing or non-finite point or a singular fit.
void fit_plane_homographies(const PlaneParallaxInput& input, std::vector<Mat3>& homographies,
                            std::vector<double>& rms_px);

// The rank-1 factorization by SVD of a parallax matrix given per camera per point (2D vectors,
// every camera the same number of points, >= 1 camera, >= 1 point). No check that the parallax
// stands out of the noise: also usable to describe residuals (e.g. of points on the plane).
// Positions are normalized to RMS length 1 and the sign chosen so that the mean depth is >= 0.
// The rows of camera `reference` (>= 0; its parallax is zero by construction) are left out of
// the RMS figures.
ParallaxFactorization factor_parallax(const std::vector<std::vector<Vec2>>& parallax,
                                      int reference = -1);

// The whole method: homographies, the parallax of the off-plane points, its factorization and
// the scale fix. Throws lf::Error naming what is degenerate: fewer than 4 plane points or 2
// off-plane points, a camera with a missing (or non-finite) point, a singular homography fit,
// or off-plane points with no parallax (every one on the reference plane: the parallax matrix's
// largest singular value is not above 3 sigma (sqrt(2 (N - 1)) + sqrt(P)), three times what a
// matrix of pure noise would reach, sigma the per-coordinate noise of the plane fit's residuals
// over their degrees of freedom; or the parallax is zero to 1e-9 of the coordinates), or a bad
// reference or scale camera index.
PlaneParallaxResult solve_plane_parallax(const PlaneParallaxInput& input);

// A text report, one line per camera (name, homography, its RMS residual, position) and the
// overall figures (rank-1 residual, singular ratio). `camera_names` may be empty ("camera i").
std::string plane_parallax_report(const PlaneParallaxResult& result,
                                  const std::vector<std::string>& camera_names);

// The inner corners of a checkerboard (cols x rows inner corners, OpenCV's patternSize) in an
// image file, by cv::findChessboardCorners then cv::cornerSubPix (11 x 11 window), row-major in
// OpenCV's order. Throws lf::Error naming the file when it cannot be read or the board is not
// found.
std::vector<Vec2> detect_checkerboard(const std::filesystem::path& image, int cols, int rows);

// Builds the input from images, one file per camera per shot:
//  - plane_shots: the reference plane, a checkerboard of cols x rows inner corners seen whole
//    by every camera; its corners are the plane points;
//  - offplane_shots: a second shot per camera of the same board at another depth (moved along
//    the viewing direction); its corners are the off-plane points. Empty: the off-plane points
//    are left empty for the caller to fill in (any points seen by all cameras will do).
// Corner order is made consistent with the reference camera's: OpenCV may number a board from
// either end (or, for a square board, from any corner), so each camera's corners are reordered
// by the board symmetry that best matches the reference camera's corners (align_board_order;
// valid as long as no camera is rolled by 45 degrees or more relative to the reference).
// Throws lf::Error naming the file where a board is not found, and for mismatched list lengths.
struct PlaneParallaxImages {
  std::vector<std::filesystem::path> plane_shots;
  std::vector<std::filesystem::path> offplane_shots;
  int cols = 0, rows = 0;
  int reference = 0;
  std::vector<std::string> camera_names;
};
PlaneParallaxInput plane_parallax_input_from_images(const PlaneParallaxImages& images);

// Reorders `corners` (cols x rows, row-major) by the board symmetry (identity, 180 degree turn,
// and for square boards the 90 degree turns) that best matches `reference_corners`: the least
// sum of squared differences once each set's centroid is removed. Exposed for tests.
std::vector<Vec2> align_board_order(const std::vector<Vec2>& corners,
                                    const std::vector<Vec2>& reference_corners, int cols, int rows);

}  // namespace lf
