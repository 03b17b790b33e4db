// The reprojection residual of one board corner in one camera, for Ceres's automatic
// differentiation (solve_rig.cpp; the tests compare its Jacobian with central differences).
//
// Parameter blocks:
//  - camera (16): unit quaternion rig -> camera (Ceres order w, x, y, z), centre C (3), then
//    fx, fy, cx, cy, k1, k2, p1, p2, k3 — one block, so that the Schur solvers can eliminate the
//    cameras and keep the small system of board poses;
//  - the gauge camera's pose is held constant: its residuals take the 9 intrinsics alone;
//  - board (7): unit quaternion board -> solver frame, translation (3).
// The residual is the projected pixel (lf::project's model: Xc = R (X - C), OpenCV's
// distortion, pixel centres at integers) minus the detected one.
#pragma once

#include <ceres/rotation.h>

namespace lf::calib {

inline constexpr int kCameraBlock = 16;
inline constexpr int kIntrinsicsBlock = 9;
inline constexpr int kBoardBlock = 7;

// q, c: camera pose; k: fx, fy, cx, cy, k1, k2, p1, p2, k3; b: board pose; corner: board frame.
template <typename T>
bool reproject_corner(const T* q, const T* c, const T* k, const T* b, const double corner[3],
                      T pixel[2]) {
  const T p[3] = {T(corner[0]), T(corner[1]), T(corner[2])};
  T w[3];
  ceres::UnitQuaternionRotatePoint(b, p, w);
  const T d[3] = {w[0] + b[4] - c[0], w[1] + b[5] - c[1], w[2] + b[6] - c[2]};
  T xc[3];
  ceres::UnitQuaternionRotatePoint(q, d, xc);
  if (!(xc[2] > T(1e-9))) return false;  // behind the camera: the step is rejected
  const T x = xc[0] / xc[2], y = xc[1] / xc[2];
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
  const T xd = x * radial + T(2.0) * k[6] * x * y + k[7] * (r2 + T(2.0) * x * x);
  const T yd = y * radial + k[6] * (r2 + T(2.0) * y * y) + T(2.0) * k[7] * x * y;
  pixel[0] = k[0] * xd + k[2];
  pixel[1] = k[1] * yd + k[3];
  return true;
}

// A corner seen by a camera whose pose is estimated: (camera 16, board 7) -> 2.
struct CameraCornerCost {
  double observed[2];
  double corner[3];
  template <typename T>
  bool operator()(const T* camera, const T* board, T* residual) const {
    T pixel[2];
    if (!reproject_corner(camera, camera + 4, camera + 7, board, corner, pixel)) return false;
    residual[0] = pixel[0] - T(observed[0]);
    residual[1] = pixel[1] - T(observed[1]);
    return true;
  }
};

// A corner seen by the gauge camera (pose held): (intrinsics 9, board 7) -> 2.
struct GaugeCornerCost {
  double observed[2];
  double corner[3];
  double pose[7];  // quaternion, centre
  template <typename T>
  bool operator()(const T* intrinsics, const T* board, T* residual) const {
    const T q[4] = {T(pose[0]), T(pose[1]), T(pose[2]), T(pose[3])};
    const T c[3] = {T(pose[4]), T(pose[5]), T(pose[6])};
    T pixel[2];
    if (!reproject_corner(q, c, intrinsics, board, corner, pixel)) return false;
    residual[0] = pixel[0] - T(observed[0]);
    residual[1] = pixel[1] - T(observed[1]);
    return true;
  }
};

}  // namespace lf::calib
