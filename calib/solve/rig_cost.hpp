// The reprojection residual of one board corner in one camera, for Ceres's automatic
// differentiation (solve_rig.cpp; the tests compare its Jacobian with central differences).
//
// Parameter blocks:
//  - camera (16): unit quaternion rig -> camera (Ceres order w, x, y, z), centre C (3), then
//    fx, fy, cx, cy, k1, k2, p1, p2, k3 — one block, so that the Schur solvers can eliminate the
//    cameras and keep the small system of board poses;
//  - the gauge camera's pose is held constant: its residuals take the 9 intrinsics alone;
//  - board (7): unit quaternion board -> solver frame, translation (3).
// The solver uses the analytic CornerCost; the templated functors below are the same residual
// for automatic differentiation, the reference the tests compare it with.
//
// The residual is the projected pixel (lf::project's model: Xc = R (X - C), OpenCV's
// distortion, pixel centres at integers) minus the detected one.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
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

// The same residual with analytic derivatives, ~10x cheaper than the Jets of 23 derivatives.
// The rotation blocks are unit quaternions on ceres::QuaternionManifold, whose tangent step d
// turns q into exp(d) * q (a rotation by 2|d| applied after q). The derivative in that tangent
// space, J_t, is what the solver needs; the ambient 2x4 Jacobian returned is J_t P^T with P the
// manifold's 4x3 PlusJacobian (orthonormal columns), so that Ceres's J P gives back J_t exactly.
// (Along q itself, which the manifold never moves, it differs from the true derivative.)
//
// gauge_pose null: blocks (camera 16, board 7); otherwise (intrinsics 9, board 7) with the
// camera's pose (quaternion, centre) held at gauge_pose.
class CornerCost final : public ceres::CostFunction {
 public:
  CornerCost(const double observed[2], const double corner[3], const double* gauge_pose)
      : gauge_(gauge_pose != nullptr) {
    for (int i = 0; i < 2; ++i) observed_[i] = observed[i];
    for (int i = 0; i < 3; ++i) corner_[i] = corner[i];
    if (gauge_)
      for (int i = 0; i < 7; ++i) pose_[i] = gauge_pose[i];
    set_num_residuals(2);
    mutable_parameter_block_sizes()->push_back(gauge_ ? kIntrinsicsBlock : kCameraBlock);
    mutable_parameter_block_sizes()->push_back(kBoardBlock);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* cam = parameters[0];
    const double* q = gauge_ ? pose_ : cam;
    const double* c = gauge_ ? pose_ + 4 : cam + 4;
    const double* k = gauge_ ? cam : cam + 7;
    const double* b = parameters[1];
    double rb[9], r[9];  // row-major rotations: board -> solver, solver -> camera
    ceres::QuaternionToRotation(b, rb);
    ceres::QuaternionToRotation(q, r);
    double bp[3], d[3], xc[3];
    for (int i = 0; i < 3; ++i) {
      bp[i] = rb[3 * i] * corner_[0] + rb[3 * i + 1] * corner_[1] + rb[3 * i + 2] * corner_[2];
      d[i] = bp[i] + b[4 + i] - c[i];
    }
    for (int i = 0; i < 3; ++i) xc[i] = r[3 * i] * d[0] + r[3 * i + 1] * d[1] + r[3 * i + 2] * d[2];
    if (!(xc[2] > 1e-9)) return false;
    const double iz = 1.0 / xc[2];
    const double x = xc[0] * iz, y = xc[1] * iz;
    const double fx = k[0], fy = k[1], k1 = k[4], k2 = k[5], p1 = k[6], p2 = k[7], k3 = k[8];
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double radial = 1.0 + k1 * r2 + k2 * r4 + k3 * r6;
    const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    residuals[0] = fx * xd + k[2] - observed_[0];
    residuals[1] = fy * yd + k[3] - observed_[1];
    if (jacobians == nullptr) return true;

    // d(u, v) / d xc = diag(fx, fy) * d distort / d(x, y) * d(x, y) / d xc.
    const double dr = k1 + 2.0 * k2 * r2 + 3.0 * k3 * r4;  // d radial / d r^2
    const double j00 = radial + 2.0 * x * x * dr + 2.0 * p1 * y + 6.0 * p2 * x;
    const double j01 = 2.0 * x * y * dr + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j10 = 2.0 * x * y * dr + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j11 = radial + 2.0 * y * y * dr + 6.0 * p1 * y + 2.0 * p2 * x;
    double a[2][3];
    a[0][0] = fx * j00 * iz;
    a[0][1] = fx * j01 * iz;
    a[0][2] = -fx * (j00 * x + j01 * y) * iz;
    a[1][0] = fy * j10 * iz;
    a[1][1] = fy * j11 * iz;
    a[1][2] = -fy * (j10 * x + j11 * y) * iz;
    // ar = a * R: d(u, v) / d (point in the solver frame).
    double ar[2][3];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j)
        ar[i][j] = a[i][0] * r[j] + a[i][1] * r[3 + j] + a[i][2] * r[6 + j];

    if (jacobians[0] != nullptr) {
      double* jc = jacobians[0];
      const int n = gauge_ ? kIntrinsicsBlock : kCameraBlock;
      const int k0 = gauge_ ? 0 : 7;
      if (!gauge_) {
        // Rotation: d xc / d t = -2 [xc]x.
        double jt[2][3];
        cross_jacobian(a, xc, jt);
        ambient_rotation(jt, q, jc, n);
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 3; ++j) jc[i * n + 4 + j] = -ar[i][j];
      }
      double* j0 = jc + k0;
      double* j1 = jc + n + k0;
      j0[0] = xd, j0[1] = 0.0, j0[2] = 1.0, j0[3] = 0.0;
      j1[0] = 0.0, j1[1] = yd, j1[2] = 0.0, j1[3] = 1.0;
      j0[4] = fx * x * r2, j1[4] = fy * y * r2;
      j0[5] = fx * x * r4, j1[5] = fy * y * r4;
      j0[6] = fx * 2.0 * x * y, j1[6] = fy * (r2 + 2.0 * y * y);
      j0[7] = fx * (r2 + 2.0 * x * x), j1[7] = fy * 2.0 * x * y;
      j0[8] = fx * x * r6, j1[8] = fy * y * r6;
    }
    if (jacobians[1] != nullptr) {
      double* jb = jacobians[1];
      // Board rotation: d (solver point) / d t = -2 [Rb P]x; translation: identity.
      double jt[2][3];
      cross_jacobian(ar, bp, jt);
      ambient_rotation(jt, b, jb, kBoardBlock);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) jb[i * kBoardBlock + 4 + j] = ar[i][j];
    }
    return true;
  }

 private:
  // jt = m * (-2 [v]x), [v]x the cross-product matrix.
  static void cross_jacobian(const double m[2][3], const double v[3], double jt[2][3]) {
    for (int i = 0; i < 2; ++i) {
      jt[i][0] = -2.0 * (m[i][1] * v[2] - m[i][2] * v[1]);
      jt[i][1] = -2.0 * (m[i][2] * v[0] - m[i][0] * v[2]);
      jt[i][2] = -2.0 * (m[i][0] * v[1] - m[i][1] * v[0]);
    }
  }
  // Columns 0-3 of the 2 x n row-major jacobian: jt * P(q)^T.
  static void ambient_rotation(const double jt[2][3], const double* q, double* j, int n) {
    double plus[12];  // 4x3 row-major
    ceres::QuaternionManifold().PlusJacobian(q, plus);
    for (int i = 0; i < 2; ++i)
      for (int a = 0; a < 4; ++a)
        j[i * n + a] =
            jt[i][0] * plus[3 * a] + jt[i][1] * plus[3 * a + 1] + jt[i][2] * plus[3 * a + 2];
  }

  bool gauge_;
  double observed_[2], corner_[3], pose_[7] = {};
};

}  // namespace lf::calib
