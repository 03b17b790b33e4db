// solve_rig (lf/calib.hpp): one Ceres bundle adjustment of the whole rig. See rig_cost.hpp for
// the parameter blocks and the residual.
#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <sstream>

#include "lf/calib.hpp"
#include "lf/error.hpp"
#include "parallel.hpp"
#include "rig_cost.hpp"
#include "solve_rig_impl.hpp"

namespace lf {

const char* calib_solver_name(CalibSolver s) {
  switch (s) {
    case CalibSolver::Auto:
      return "auto";
    case CalibSolver::DenseSchur:
      return "dense-schur";
    case CalibSolver::SparseSchur:
      return "sparse-schur";
    case CalibSolver::IterativeSchur:
      return "iterative-schur";
  }
  return "unknown";
}

const char* lens_model_name(LensModel m) {
  switch (m) {
    case LensModel::Auto:
      return "auto";
    case LensModel::K1:
      return "k1";
    case LensModel::K1K2:
      return "k1k2";
    case LensModel::K1K2P:
      return "k1k2p";
    case LensModel::Full:
      return "full";
  }
  return "?";
}

std::optional<LensModel> parse_lens_model(const std::string& name) {
  for (LensModel m :
       {LensModel::Auto, LensModel::K1, LensModel::K1K2, LensModel::K1K2P, LensModel::Full})
    if (name == lens_model_name(m)) return m;
  return std::nullopt;
}

namespace {

bool sparse_available() {
  return ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
         ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE) ||
         ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::CX_SPARSE);
}

}  // namespace

CalibSolver calib_solver_for(CalibSolver requested, int cameras) {
  if (requested == CalibSolver::Auto)
    requested = cameras <= 40 ? CalibSolver::DenseSchur : CalibSolver::SparseSchur;
  if (requested == CalibSolver::SparseSchur && !sparse_available())
    requested = CalibSolver::IterativeSchur;
  return requested;
}

namespace {

using calib::kBoardBlock;
using calib::kCameraBlock;
using calib::kIntrinsicsBlock;

constexpr double kPi = 3.14159265358979323846;

void quaternion_of(const Mat3& m, double q[4]) {
  ceres::RotationMatrixToQuaternion(&m[0][0], q);  // glm is column-major, as Ceres reads it
}
Mat3 rotation_of(const double q[4]) {
  Mat3 m(1.0);
  ceres::QuaternionToRotation(q, ceres::ColumnMajorAdapter3x3(&m[0][0]));
  return m;
}

void pack_intrinsics(const CameraModel& m, double* k) {
  k[0] = m.intrinsics.fx;
  k[1] = m.intrinsics.fy;
  k[2] = m.intrinsics.cx;
  k[3] = m.intrinsics.cy;
  for (int i = 0; i < 5; ++i) k[4 + i] = m.distortion.k[i];
}
void unpack_intrinsics(const double* k, CameraModel& m) {
  m.intrinsics = {k[0], k[1], k[2], k[3]};
  for (int i = 0; i < 5; ++i) m.distortion.k[i] = k[4 + i];
}

using lf::finite;  // the Vec3 one, beside this overload
bool finite(const Mat3& m) { return finite(m[0]) && finite(m[1]) && finite(m[2]); }

// 'a', 'b', ... and 3 more (names already quoted where quoted is false).
std::string names_list(const std::vector<std::string>& names, bool quoted = true) {
  std::ostringstream s;
  const size_t shown = std::min<size_t>(names.size(), 8);
  for (size_t i = 0; i < shown; ++i) {
    s << (i ? ", " : "");
    if (quoted)
      s << "'" << names[i] << "'";
    else
      s << names[i];
  }
  if (names.size() > shown) s << " and " << names.size() - shown << " more";
  return s.str();
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

// Input checks: every failure is an lf::Error naming the camera, shot or detection.
void validate(const CalibProblem& p, const CalibSolveOptions& o) {
  const int nc = static_cast<int>(p.cameras.size());
  const int ns = static_cast<int>(p.shots.size());
  if (p.board.cols < 2 || p.board.rows < 2 || !(p.board.square > 0.0) ||
      !std::isfinite(p.board.square))
    throw Error("calib: the board needs at least 2x2 inner corners and a positive square size");
  if (nc == 0) throw Error("calib: no cameras");
  if (static_cast<int>(p.initial_boards.size()) != ns)
    throw Error("calib: " + std::to_string(p.initial_boards.size()) + " initial board poses for " +
                std::to_string(ns) + " shots");
  if (o.gauge_camera < 0 || o.gauge_camera >= nc)
    throw Error("calib: gauge camera " + std::to_string(o.gauge_camera) + " is not one of the " +
                std::to_string(nc) + " cameras");
  if (o.max_iterations < 1) throw Error("calib: max_iterations must be at least 1");
  if (!(o.robust_scale_px >= 0.0) || !std::isfinite(o.robust_scale_px))
    throw Error("calib: robust_scale_px must be >= 0");
  for (int c = 0; c < nc; ++c) {
    const CalibCamera& cam = p.cameras[c];
    const CameraModel& m = cam.initial;
    const std::string where = "calib: camera '" + cam.name + "': ";
    if (cam.width <= 0 || cam.height <= 0) throw Error(where + "image size must be positive");
    if (!(m.intrinsics.fx > 0.0) || !(m.intrinsics.fy > 0.0) || !std::isfinite(m.intrinsics.fx) ||
        !std::isfinite(m.intrinsics.fy) || !std::isfinite(m.intrinsics.cx) ||
        !std::isfinite(m.intrinsics.cy))
      throw Error(where + "initial focal lengths must be positive and finite");
    for (double k : m.distortion.k)
      if (!std::isfinite(k)) throw Error(where + "initial distortion is not finite");
    if (!finite(m.rotation) || !finite(m.center)) throw Error(where + "initial pose is not finite");
  }
  for (int s = 0; s < ns; ++s)
    if (!finite(p.initial_boards[s].rotation) || !finite(p.initial_boards[s].translation))
      throw Error("calib: shot '" + p.shots[s] + "': initial board pose is not finite");

  std::vector<int> seen(static_cast<size_t>(nc) * ns, 0);
  for (size_t i = 0; i < p.detections.size(); ++i) {
    const BoardDetection& d = p.detections[i];
    if (d.camera < 0 || d.camera >= nc || d.shot < 0 || d.shot >= ns)
      throw Error("calib: detection " + std::to_string(i) + " names camera " +
                  std::to_string(d.camera) + ", shot " + std::to_string(d.shot) + ": out of range");
    const std::string where =
        "calib: camera '" + p.cameras[d.camera].name + "', shot '" + p.shots[d.shot] + "': ";
    if (static_cast<int>(d.points.size()) != p.board.corners())
      throw Error(where + std::to_string(d.points.size()) + " corners detected, the board has " +
                  std::to_string(p.board.corners()));
    for (const Vec2& pt : d.points)
      if (!std::isfinite(pt.x) || !std::isfinite(pt.y))
        throw Error(where + "a detected corner is not finite");
    if (seen[static_cast<size_t>(d.camera) * ns + d.shot]++) throw Error(where + "detected twice");
  }

  // Every camera: at least 3 shots (its 9 intrinsics are estimated), and connected to the gauge
  // camera through shots seen together (else its pose floats free of the others).
  std::vector<int> count(nc, 0);
  for (const BoardDetection& d : p.detections) ++count[d.camera];
  for (int c = 0; c < nc; ++c) {
    if (count[c] == 0)
      throw Error("calib: camera '" + p.cameras[c].name + "' has no board detection");
    if (count[c] < 3)
      throw Error("calib: camera '" + p.cameras[c].name + "' sees the board in only " +
                  std::to_string(count[c]) +
                  " shots; at least 3 are needed to estimate its intrinsics");
  }
  std::vector<int> parent(nc + ns);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const BoardDetection& d : p.detections) parent[find(d.camera)] = find(nc + d.shot);
  for (int c = 0; c < nc; ++c)
    if (find(c) != find(o.gauge_camera))
      throw Error("calib: camera '" + p.cameras[c].name +
                  "' is never seen together with the others (no chain of shared shots links it "
                  "to the gauge camera '" +
                  p.cameras[o.gauge_camera].name + "')");
}

ceres::LinearSolverType ceres_solver(CalibSolver s) {
  switch (s) {
    case CalibSolver::SparseSchur:
      return ceres::SPARSE_SCHUR;
    case CalibSolver::IterativeSchur:
      return ceres::ITERATIVE_SCHUR;
    default:
      return ceres::DENSE_SCHUR;
  }
}

// Tilt of the board against the camera's image plane, degrees: the angle between the board's
// normal and the camera's optical axis.
double tilt_degrees(const CameraModel& cam, const Pose& board) {
  const Vec3 normal_cam = cam.rotation * (board.rotation * Vec3(0.0, 0.0, 1.0));
  return std::acos(std::min(1.0, std::abs(normal_cam.z) / glm::length(normal_cam))) * 180.0 / kPi;
}

// The (Moore-Penrose) inverse of a symmetric positive semi-definite matrix, decided on the
// matrix scaled to a unit diagonal (S M S, S = diag(M)^-1/2: the parameters' units, pixels
// against metres against radians, then decide nothing). Scaled eigenvalues below 1e-12 of the
// largest, and parameters with no information at all, are left out; `null` receives those
// directions (unit columns, in the scaled coordinates), empty when M is invertible. False when
// no inverse can be formed at all.
bool scaled_inverse(const Eigen::MatrixXd& m, Eigen::MatrixXd& inverse, Eigen::MatrixXd* null,
                    Eigen::VectorXd* scale_out = nullptr) {
  const Eigen::Index n = m.rows();
  Eigen::VectorXd scale(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = m(i, i);
    if (!std::isfinite(d)) return false;
    scale(i) = d > 0.0 ? 1.0 / std::sqrt(d) : 0.0;  // no information: a zero row, left out
  }
  const Eigen::MatrixXd scaled = scale.asDiagonal() * m * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::VectorXd& l = eig.eigenvalues();
  if (!(l.maxCoeff() > 0.0) || !l.allFinite()) return false;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(n);
  std::vector<Eigen::Index> left;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (l(i) > 1e-12 * l.maxCoeff()) {
      inv(i) = 1.0 / l(i);
    } else {
      left.push_back(i);
    }
  }
  *null = Eigen::MatrixXd(n, Eigen::Index(left.size()));
  for (size_t k = 0; k < left.size(); ++k)
    null->col(Eigen::Index(k)) = eig.eigenvectors().col(left[k]);
  if (scale_out) *scale_out = scale;
  inverse = scale.asDiagonal() * eig.eigenvectors() * inv.asDiagonal() *
            eig.eigenvectors().transpose() * scale.asDiagonal();
  return true;
}

// A direction's components above this (of a unit vector) name the parameters it moves.
constexpr double kNullComponent = 0.1;

// What schur_covariance could not invert: per camera the tangent parameters it left
// undetermined, and the board poses (shot indices).
struct Undetermined {
  std::vector<std::vector<int>> camera;  // tangent indices
  std::vector<int> shots;
  bool any() const {
    if (!shots.empty()) return true;
    for (const auto& c : camera)
      if (!c.empty()) return true;
    return false;
  }
};

// The camera blocks of the inverse of the Gauss-Newton matrix J^T J (tangent space), through the
// Schur complement on the board poses: with H = [E F; F^T B] (E block-diagonal over cameras),
// S = B - F^T E^-1 F, the camera block of H^-1 is E_c^-1 + E_c^-1 F_c S^-1 F_c^T E_c^-1. Exact,
// and far cheaper than a QR of the whole Jacobian. Residuals in Huber's linear region are
// weighted by the loss's slope, as the solver's Jacobian is. False when singular.
// Tangent parameters held fixed (a lens model's unused coefficients) are left out: their rows
// and columns are replaced by the identity's. A block that is singular even so is inverted by
// scaled_inverse's pseudo-inverse and what it leaves undetermined recorded in `undetermined`.
bool schur_covariance(const CalibProblem& p, int gauge,
                      const std::vector<std::array<double, kCameraBlock>>& cams,
                      const std::vector<std::array<double, kBoardBlock>>& boards,
                      const std::vector<bool>& board_used, double huber,
                      const std::vector<std::vector<int>>& fixed_tangent,
                      std::vector<Eigen::MatrixXd>& cov, Undetermined* undetermined) {
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int nc = static_cast<int>(cams.size());
  std::vector<int> board_index(boards.size(), -1);
  int nb = 0;
  for (size_t s = 0; s < boards.size(); ++s)
    if (board_used[s]) board_index[s] = nb++;
  auto size_of = [&](int c) { return c == gauge ? kIntrinsicsBlock : kCameraBlock - 1; };

  // Plus Jacobians (ambient x tangent) of every camera and board block.
  const ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<12>> cam_m{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<12>()};
  const ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>> board_m{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<3>()};
  std::vector<RowMat> cam_plus(nc), board_plus(boards.size());
  for (int c = 0; c < nc; ++c) {
    if (c == gauge) continue;
    cam_plus[c].resize(kCameraBlock, kCameraBlock - 1);
    cam_m.PlusJacobian(cams[c].data(), cam_plus[c].data());
  }
  for (size_t s = 0; s < boards.size(); ++s) {
    if (!board_used[s]) continue;
    board_plus[s].resize(kBoardBlock, 6);
    board_m.PlusJacobian(boards[s].data(), board_plus[s].data());
  }

  std::vector<Eigen::MatrixXd> e(nc);
  for (int c = 0; c < nc; ++c) e[c] = Eigen::MatrixXd::Zero(size_of(c), size_of(c));
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(6 * nb, 6 * nb);
  std::vector<Eigen::MatrixXd> f(p.detections.size());  // per detection: camera x 6
  std::vector<std::vector<int>> of_camera(nc);
  RowMat jc(2, kCameraBlock), jb(2, kBoardBlock);
  for (size_t i = 0; i < p.detections.size(); ++i) {
    const BoardDetection& d = p.detections[i];
    const int c = d.camera, m = size_of(c), bi = board_index[d.shot];
    of_camera[c].push_back(static_cast<int>(i));
    f[i] = Eigen::MatrixXd::Zero(m, 6);
    const double* params[2] = {c == gauge ? cams[c].data() + 7 : cams[c].data(),
                               boards[d.shot].data()};
    jc.resize(2, c == gauge ? kIntrinsicsBlock : kCameraBlock);
    double* jac[2] = {jc.data(), jb.data()};
    for (int k = 0; k < p.board.corners(); ++k) {
      const Vec3 corner = p.board.corner(k);
      const double observed[2] = {d.points[k].x, d.points[k].y};
      const double xyz[3] = {corner.x, corner.y, corner.z};
      const calib::CornerCost cost(observed, xyz, c == gauge ? cams[c].data() : nullptr);
      double r[2];
      if (!cost.Evaluate(params, r, jac)) return false;
      const double norm = std::sqrt(r[0] * r[0] + r[1] * r[1]);
      const double w = huber > 0.0 && norm > huber ? huber / norm : 1.0;
      const Eigen::MatrixXd tc =
          c == gauge ? Eigen::MatrixXd(jc) : Eigen::MatrixXd(jc * cam_plus[c]);
      const Eigen::MatrixXd tb = jb * board_plus[d.shot];
      e[c].noalias() += w * tc.transpose() * tc;
      f[i].noalias() += w * tc.transpose() * tb;
      b.block(6 * bi, 6 * bi, 6, 6).noalias() += w * tb.transpose() * tb;
    }
  }
  for (int c = 0; c < nc; ++c) {
    for (int t : fixed_tangent[size_t(c)]) {
      e[c].row(t).setZero();
      e[c].col(t).setZero();
      e[c](t, t) = 1.0;
      for (int i : of_camera[c]) f[size_t(i)].row(t).setZero();
    }
  }
  undetermined->camera.assign(size_t(nc), {});
  undetermined->shots.clear();
  std::vector<Eigen::MatrixXd> einv(nc);
  Eigen::MatrixXd schur = b;
  for (int c = 0; c < nc; ++c) {
    {
      Eigen::MatrixXd null;
      if (!scaled_inverse(e[c], einv[c], &null)) return false;
      for (Eigen::Index k = 0; k < null.cols(); ++k)
        for (Eigen::Index t = 0; t < null.rows(); ++t)
          if (std::abs(null(t, k)) > kNullComponent)
            undetermined->camera[size_t(c)].push_back(int(t));
    }
    for (int i : of_camera[c]) {
      const Eigen::MatrixXd fe = f[i].transpose() * einv[c];  // 6 x m
      const int si = board_index[p.detections[i].shot];
      for (int j : of_camera[c])
        schur.block(6 * si, 6 * board_index[p.detections[j].shot], 6, 6).noalias() -= fe * f[j];
    }
  }
  Eigen::MatrixXd sinv, null;
  Eigen::VectorXd board_scale;
  if (nb > 0 && !scaled_inverse(schur, sinv, &null, &board_scale)) return false;
  // A direction of the board poses left out moves the cameras too, by -G v: the whole null
  // vector of the Gauss-Newton matrix, normalized, names what the data leave undetermined.
  std::vector<Eigen::MatrixXd> moved(nc);
  cov.assign(nc, Eigen::MatrixXd());
  for (int c = 0; c < nc; ++c) {
    // G = E_c^-1 F_c (m x 6nb), cov = E_c^-1 + G S^-1 G^T.
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(size_of(c), 6 * nb);
    for (int i : of_camera[c])
      g.middleCols(6 * board_index[p.detections[i].shot], 6) = einv[c] * f[i];
    cov[c] = einv[c] + g * sinv * g.transpose();
    // The camera's share of each direction, in its parameters' own scale (sqrt of E's diagonal).
    if (null.cols() > 0)
      moved[c] = e[c].diagonal().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                 (-g * (board_scale.asDiagonal() * null));
  }
  for (Eigen::Index k = 0; k < null.cols(); ++k) {
    double norm2 = null.col(k).squaredNorm();
    for (int c = 0; c < nc; ++c) norm2 += moved[c].col(k).squaredNorm();
    const double norm = std::sqrt(norm2);
    for (int c = 0; c < nc; ++c)
      for (Eigen::Index t = 0; t < moved[c].rows(); ++t)
        if (std::abs(moved[c](t, k)) > kNullComponent * norm)
          undetermined->camera[size_t(c)].push_back(int(t));
    for (size_t s = 0; s < board_index.size(); ++s) {
      if (board_index[s] < 0) continue;
      if (null.col(k).segment(6 * board_index[s], 6).cwiseAbs().maxCoeff() > kNullComponent * norm)
        undetermined->shots.push_back(int(s));
    }
  }
  return true;
}

}  // namespace

// Where the radial-tangential model stops being one-to-one inside the image: the radial mapping
// r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) must increase up to the undistorted radius of the
// image's corners and edge midpoints, and lf::undistort must find every one of them.
std::optional<double> distortion_fold_radius(const CameraModel& m, int width, int height) {
  double rmax = 0.0;
  const double w = width - 0.5, h = height - 0.5;
  for (const Vec2& px : {Vec2(-0.5, -0.5), Vec2(w, -0.5), Vec2(-0.5, h), Vec2(w, h),
                         Vec2(w / 2, -0.5), Vec2(w / 2, h), Vec2(-0.5, h / 2), Vec2(w, h / 2)}) {
    const Vec2 distorted = to_normalized(m.intrinsics, px);
    const std::optional<Vec2> n = undistort(m.distortion, distorted);
    if (!n) return glm::length(distorted);
    rmax = std::max(rmax, glm::length(*n));
  }
  const double k1 = m.distortion.k[0], k2 = m.distortion.k[1], k3 = m.distortion.k[4];
  for (int i = 1; i <= 400; ++i) {
    const double r = rmax * i / 400.0, r2 = r * r;
    if (1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 * r2 + 7.0 * k3 * r2 * r2 * r2 <= 0.0) return r;
  }
  return std::nullopt;
}

bool distortion_folds(const CameraModel& m, int width, int height) {
  return distortion_fold_radius(m, width, height).has_value();
}

namespace {

// Distortion coefficients a model holds at 0, as indices into (k1, k2, p1, p2, k3).
std::vector<int> held_coefficients(LensModel m) {
  switch (m) {
    case LensModel::K1:
      return {1, 2, 3, 4};
    case LensModel::K1K2:
      return {2, 3, 4};
    case LensModel::K1K2P:
      return {4};
    default:
      return {};
  }
}

LensModel simpler(LensModel m) {
  switch (m) {
    case LensModel::Full:
      return LensModel::K1K2P;
    case LensModel::K1K2P:
      return LensModel::K1K2;
    default:
      return LensModel::K1;
  }
}

// The farthest detected corner from the image centre, in half-diagonals, per camera.
std::vector<double> corner_reach(const CalibProblem& p) {
  std::vector<double> reach(p.cameras.size(), 0.0);
  for (const BoardDetection& d : p.detections) {
    const CalibCamera& cam = p.cameras[size_t(d.camera)];
    const Vec2 centre(0.5 * (cam.width - 1), 0.5 * (cam.height - 1));
    const double half_diagonal = 0.5 * std::hypot(double(cam.width), double(cam.height));
    for (const Vec2& q : d.points)
      reach[size_t(d.camera)] =
          std::max(reach[size_t(d.camera)], glm::length(q - centre) / half_diagonal);
  }
  return reach;
}

constexpr double kReachK1 = 0.3;  // below: k1 alone
constexpr double kReachK2 = 0.5;  // from here: k1 k2 p1 p2; between: as the criterion says
constexpr double kReachK3 = 0.8;  // from here: k3 considered

std::string percent(double v) { return std::to_string(int(std::lround(100.0 * v))) + "%"; }

}  // namespace

namespace calib {

namespace {

// One bundle adjustment with each camera's lens model fixed.
CalibSolution solve_once(const CalibProblem& problem, const CalibSolveOptions& options,
                         const std::vector<LensModel>& models, bool ceres_covariance) {
  const auto start = std::chrono::steady_clock::now();
  const int nc = static_cast<int>(problem.cameras.size());
  const int ns = static_cast<int>(problem.shots.size());
  const int gauge = options.gauge_camera;

  // Parameter storage: cameras (the gauge one's first 7 entries are held, see rig_cost.hpp).
  std::vector<std::array<double, kCameraBlock>> cams(nc);
  std::vector<std::array<double, kBoardBlock>> boards(ns);
  for (int c = 0; c < nc; ++c) {
    const CameraModel& m = problem.cameras[c].initial;
    quaternion_of(m.rotation, cams[c].data());
    cams[c][4] = m.center.x;
    cams[c][5] = m.center.y;
    cams[c][6] = m.center.z;
    pack_intrinsics(m, cams[c].data() + 7);
    for (int k : held_coefficients(models[size_t(c)])) cams[c][size_t(7 + 4 + k)] = 0.0;
  }
  for (int s = 0; s < ns; ++s) {
    quaternion_of(problem.initial_boards[s].rotation, boards[s].data());
    for (int i = 0; i < 3; ++i) boards[s][4 + i] = problem.initial_boards[s].translation[i];
  }

  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.robust_scale_px > 0.0)
    loss = std::make_unique<ceres::HuberLoss>(options.robust_scale_px);
  ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<12>> camera_manifold{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<12>()};
  ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>> board_manifold{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<3>()};

  double* gauge_intrinsics = cams[gauge].data() + 7;
  for (const BoardDetection& d : problem.detections) {
    double* board = boards[d.shot].data();
    for (int k = 0; k < problem.board.corners(); ++k) {
      const Vec3 corner = problem.board.corner(k);
      const double observed[2] = {d.points[k].x, d.points[k].y};
      const double xyz[3] = {corner.x, corner.y, corner.z};
      const bool is_gauge = d.camera == gauge;
      auto* cost = new calib::CornerCost(observed, xyz, is_gauge ? cams[gauge].data() : nullptr);
      double* cam_block = is_gauge ? gauge_intrinsics : cams[d.camera].data();
      cp.AddResidualBlock(cost, loss.get(), cam_block, board);
    }
  }
  // Each camera's manifold: its coefficients the lens model holds are constant. Tangent
  // indices of the held ones (rotation 3, centre 3, fx fy cx cy, k1 k2 p1 p2 k3; the gauge's
  // block is its 9 intrinsics alone), for the covariance.
  std::vector<std::unique_ptr<ceres::Manifold>> manifolds;
  std::vector<std::vector<int>> fixed_tangent(static_cast<size_t>(nc));
  for (int c = 0; c < nc; ++c) {
    const std::vector<int> held = held_coefficients(models[size_t(c)]);
    if (c == gauge) {
      std::vector<int> fixed;
      for (int k : held) fixed.push_back(4 + k);
      fixed_tangent[size_t(c)] = fixed;
      if (!fixed.empty()) {
        manifolds.push_back(std::make_unique<ceres::SubsetManifold>(kIntrinsicsBlock, fixed));
        cp.SetManifold(gauge_intrinsics, manifolds.back().get());
      }
      continue;
    }
    if (held.empty()) {
      cp.SetManifold(cams[c].data(), &camera_manifold);
      continue;
    }
    std::vector<int> fixed;  // in the Euclidean part: centre 0-2, fx 3 ... k1 7 ... k3 11
    for (int k : held) {
      fixed.push_back(7 + k);
      fixed_tangent[size_t(c)].push_back(3 + 7 + k);
    }
    manifolds.push_back(
        std::make_unique<ceres::ProductManifold<ceres::QuaternionManifold, ceres::SubsetManifold>>(
            ceres::QuaternionManifold(), ceres::SubsetManifold(12, fixed)));
    cp.SetManifold(cams[c].data(), manifolds.back().get());
  }
  std::vector<bool> board_used(ns, false);
  for (const BoardDetection& d : problem.detections) board_used[d.shot] = true;
  for (int s = 0; s < ns; ++s)
    if (board_used[s]) cp.SetManifold(boards[s].data(), &board_manifold);

  // Schur elimination order: the cameras first (many blocks, none sharing a residual), leaving
  // the small system of board poses.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int c = 0; c < nc; ++c)
    ordering->AddElementToGroup(c == gauge ? gauge_intrinsics : cams[c].data(), 0);
  for (int s = 0; s < ns; ++s)
    if (board_used[s]) ordering->AddElementToGroup(boards[s].data(), 1);

  CalibSolution out;
  out.solver_used = calib_solver_for(options.solver, nc);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres_solver(out.solver_used);
  if (out.solver_used == CalibSolver::IterativeSchur) {
    // The Schur complement is the small system of board poses: forming it explicitly makes each
    // conjugate-gradient step cheap, and a tighter forcing sequence keeps the Levenberg-Marquardt
    // iterations as few as with the direct solvers.
    so.preconditioner_type = ceres::SCHUR_JACOBI;
    so.use_explicit_schur_complement = true;
    so.eta = 1e-4;
  }
  if (out.solver_used == CalibSolver::SparseSchur) {
    for (auto lib : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE, ceres::CX_SPARSE})
      if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(lib)) {
        so.sparse_linear_algebra_library_type = lib;
        break;
      }
  }
  so.linear_solver_ordering = ordering;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = options.threads > 0 ? options.threads : worker_count();
  so.minimizer_progress_to_stdout = !options.quiet;
  so.logging_type = options.quiet ? ceres::SILENT : ceres::PER_MINIMIZER_ITERATION;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &cp, &summary);
  if (!options.quiet) std::fprintf(stderr, "%s\n", summary.FullReport().c_str());
  if (!summary.IsSolutionUsable())
    throw Error("calib: the bundle adjustment failed: " + summary.message);
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  if (summary.termination_type == ceres::NO_CONVERGENCE)
    out.warnings.push_back("calib: the bundle adjustment stopped at " +
                           std::to_string(options.max_iterations) +
                           " iterations without converging: some parameters are poorly "
                           "constrained (see the other warnings)");

  // The solution as camera models and board poses.
  out.cameras.resize(nc);
  for (int c = 0; c < nc; ++c) {
    CameraModel m = problem.cameras[c].initial;
    if (c != gauge) {
      m.rotation = rotation_of(cams[c].data());
      m.center = Vec3(cams[c][4], cams[c][5], cams[c][6]);
    }
    unpack_intrinsics(cams[c].data() + 7, m);
    out.cameras[c].model = m;
  }
  out.boards.resize(ns);
  for (int s = 0; s < ns; ++s) {
    if (!board_used[s]) {
      out.boards[s] = problem.initial_boards[s];
      continue;
    }
    out.boards[s].rotation = rotation_of(boards[s].data());
    out.boards[s].translation = Vec3(boards[s][4], boards[s][5], boards[s][6]);
  }

  // Reprojection RMS (no robust loss) with lf::project, the model users will apply.
  std::vector<double> sq(nc, 0.0);
  std::vector<long> n(nc, 0);
  std::vector<std::vector<double>> tilts(nc);
  for (const BoardDetection& d : problem.detections) {
    const CameraModel& m = out.cameras[d.camera].model;
    tilts[d.camera].push_back(tilt_degrees(m, out.boards[d.shot]));
    for (int k = 0; k < problem.board.corners(); ++k) {
      const std::optional<Vec2> p = project(m, out.boards[d.shot].apply(problem.board.corner(k)));
      if (!p)
        throw Error("calib: camera '" + problem.cameras[d.camera].name + "', shot '" +
                    problem.shots[d.shot] + "': the solved board lies behind the camera");
      const Vec2 e = *p - d.points[k];
      sq[d.camera] += glm::dot(e, e);
      ++n[d.camera];
    }
    ++out.cameras[d.camera].detections;
  }
  double total_sq = 0.0;
  long total_n = 0;
  for (int c = 0; c < nc; ++c) {
    out.cameras[c].rms_px = std::sqrt(sq[c] / n[c]);
    total_sq += sq[c];
    total_n += n[c];
  }
  out.rms_px = std::sqrt(total_sq / total_n);
  for (int c = 0; c < nc; ++c)
    if (!std::isfinite(out.cameras[c].rms_px) || !finite(out.cameras[c].model.center))
      throw Error("calib: camera '" + problem.cameras[c].name +
                  "': the bundle adjustment diverged (non-finite result)");

  // One-sigma uncertainties: the covariance of the tangent-space parameters at the solution,
  // scaled by the residuals' variance (sum of squares over the degrees of freedom).
  if (options.covariance) {
    const int tangent = summary.num_effective_parameters;
    const long dof = 2 * total_n - tangent;
    std::vector<Eigen::MatrixXd> cov;  // per camera, its tangent block (15, or 9 for the gauge)
    Undetermined undetermined;
    bool ok = dof > 0;
    if (ok && ceres_covariance) {
      std::vector<std::pair<const double*, const double*>> blocks;
      for (int c = 0; c < nc; ++c) {
        const double* blk = c == gauge ? gauge_intrinsics : cams[c].data();
        blocks.emplace_back(blk, blk);
      }
      ceres::Covariance::Options co;
      co.algorithm_type = ceres::DENSE_SVD;
      co.num_threads = so.num_threads;
      ceres::Covariance cc(co);
      ok = cc.Compute(blocks, &cp);
      for (int c = 0; c < nc && ok; ++c) {
        const int size = (c == gauge ? kIntrinsicsBlock : kCameraBlock - 1) -
                         int(fixed_tangent[size_t(c)].size());
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(size, size);
        ok = cc.GetCovarianceBlockInTangentSpace(blocks[c].first, blocks[c].first, m.data());
        cov.emplace_back(m);
      }
    } else if (ok) {
      ok = schur_covariance(problem, gauge, cams, boards, board_used, options.robust_scale_px,
                            fixed_tangent, cov, &undetermined);
    }
    const double variance = dof > 0 ? total_sq / static_cast<double>(dof) : 0.0;
    for (int c = 0; c < nc && ok; ++c) {
      CalibCameraResult& r = out.cameras[c];
      // Tangent order: rotation (3), centre (3), fx, fy, cx, cy, distortion; the gauge camera's
      // block is its 9 intrinsics alone.
      const int k0 = c == gauge ? 0 : 6;
      // A parameter the data leave undetermined has no sigma: 0, as when none is computed.
      const std::vector<int>& loose =
          undetermined.camera.empty() ? std::vector<int>{} : undetermined.camera[size_t(c)];
      auto sigma = [&](int i) {
        if (std::find(loose.begin(), loose.end(), i) != loose.end()) return 0.0;
        return std::sqrt(std::max(0.0, cov[c](i, i)) * variance);
      };
      r.sigma_fx = sigma(k0);
      r.sigma_fy = sigma(k0 + 1);
      r.sigma_cx = sigma(k0 + 2);
      r.sigma_cy = sigma(k0 + 3);
      r.sigma_center_m = c == gauge ? 0.0 : std::max({sigma(3), sigma(4), sigma(5)});
      const double all[] = {r.sigma_fx, r.sigma_fy, r.sigma_cx, r.sigma_cy, r.sigma_center_m};
      for (double v : all) ok = ok && std::isfinite(v);
    }
    if (!ok) {
      for (CalibCameraResult& r : out.cameras)
        r.sigma_fx = r.sigma_fy = r.sigma_cx = r.sigma_cy = r.sigma_center_m = 0.0;
      out.warnings.push_back(
          "calib: the covariance could not be computed (the problem is rank-deficient or too "
          "ill-conditioned): the uncertainties are reported as 0");
    } else if (undetermined.any()) {
      static const char* const kCameraNames[] = {
          "rotation", "rotation", "rotation", "centre x", "centre y", "centre z", "fx", "fy",
          "cx",       "cy",       "k1",       "k2",       "p1",       "p2",       "k3"};
      std::vector<std::string> what;
      for (int c = 0; c < nc; ++c) {
        for (int t : undetermined.camera[size_t(c)]) {
          const int named = c == gauge ? t + 6 : t;
          what.push_back("camera '" + problem.cameras[size_t(c)].name + "' " +
                         (named >= 0 && named < 15 ? kCameraNames[named] : "?"));
        }
      }
      for (int sh : undetermined.shots)
        what.push_back("the board pose of shot '" + problem.shots[size_t(sh)] + "'");
      std::sort(what.begin(), what.end());
      what.erase(std::unique(what.begin(), what.end()), what.end());
      out.warnings.push_back(
          "calib: the data leave some parameters undetermined (" + names_list(what, false) +
          "): the uncertainties rest on a pseudo-inverse, which leaves those directions out");
    }
  }

  // Diagnostics.
  std::vector<std::string> fronto, few, noisy;
  double fronto_lo = 90.0, fronto_hi = 0.0;
  for (int c = 0; c < nc; ++c) {
    const std::string& name = problem.cameras[c].name;
    const auto [lo, hi] = std::minmax_element(tilts[c].begin(), tilts[c].end());
    if (*hi < 10.0) {
      fronto.push_back(name);
      fronto_lo = std::min(fronto_lo, *lo);
      fronto_hi = std::max(fronto_hi, *hi);
    }
    if (out.cameras[c].detections < 5) few.push_back(name);
    if (out.cameras[c].rms_px > 3.0 * options.expected_noise_px)
      noisy.push_back("'" + name + "' " + fixed(out.cameras[c].rms_px, 3) + " px");
  }
  if (!fronto.empty())
    out.warnings.push_back("calib: boards nearly fronto-parallel to camera(s) " +
                           names_list(fronto) + " (tilts " + fixed(fronto_lo, 1) + "-" +
                           fixed(fronto_hi, 1) +
                           " degrees; tilt the board 15-45 degrees): the focal length is poorly "
                           "observable");
  if (!few.empty())
    out.warnings.push_back("calib: fewer than 5 shots for camera(s) " + names_list(few) +
                           ": its intrinsics rest on few views");
  if (out.rms_px > 3.0 * options.expected_noise_px || !noisy.empty())
    out.warnings.push_back(
        "calib: reprojection RMS " + fixed(out.rms_px, 3) + " px is far above the expected " +
        fixed(options.expected_noise_px, 2) + " px detection noise" +
        (noisy.empty() ? std::string() : " (cameras " + names_list(noisy, false) + ")") +
        ": check the detections and the board's square size");

  for (int c = 0; c < nc; ++c) out.cameras[size_t(c)].lens = models[size_t(c)];
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// The problem started from a solution (a refit with another lens model needs few iterations).
CalibProblem started_from(const CalibProblem& problem, const CalibSolution& s) {
  CalibProblem p = problem;
  for (size_t c = 0; c < p.cameras.size(); ++c) p.cameras[c].initial = s.cameras[c].model;
  for (size_t b = 0; b < p.initial_boards.size(); ++b) p.initial_boards[b] = s.boards[b];
  return p;
}

}  // namespace

CalibSolution solve_rig_impl(const CalibProblem& problem, const CalibSolveOptions& options,
                             bool ceres_covariance) {
  const auto start = std::chrono::steady_clock::now();
  validate(problem, options);
  const size_t nc = problem.cameras.size();
  const std::vector<double> reach = corner_reach(problem);
  std::vector<LensModel> models(nc, options.lens);
  std::vector<std::string> reasons(nc);
  const bool automatic = options.lens == LensModel::Auto;
  for (size_t c = 0; c < nc; ++c) {
    if (!automatic) {
      reasons[c] = std::string("given (--lens ") + lens_model_name(options.lens) + ")";
      continue;
    }
    // k1 k2 p1 p2 where the corners reach half way to the image's corners; k1 alone nearer the
    // centre, unless the criterion below takes the rest.
    models[c] = reach[c] >= kReachK2 ? LensModel::K1K2P : LensModel::K1;
    reasons[c] = "the corners reach " + percent(reach[c]) + " of the half-diagonal";
  }
  CalibSolution best = solve_once(problem, options, models, ceres_covariance);
  // Auto: a richer model for the cameras whose corners reach far enough, each kept where the
  // Bayesian information criterion of that camera's residuals falls with it,
  // n ln(RSS / n) + parameters ln(n), and it does not fold inside the image.
  struct Step {
    LensModel from, to;
    double reach;
    int parameters;
    const char* what;
  };
  std::vector<Step> ladder;
  if (automatic) {
    ladder = {{LensModel::K1, LensModel::K1K2P, kReachK1, 3, "k2 and the tangential terms"},
              {LensModel::K1K2P, LensModel::Full, kReachK3, 1, "k3"}};
  }
  for (const Step& step : ladder) {
    std::vector<size_t> candidates;
    for (size_t c = 0; c < nc; ++c)
      if (models[c] == step.from && reach[c] >= step.reach) candidates.push_back(c);
    if (candidates.empty()) continue;
    std::vector<LensModel> with = models;
    for (size_t c : candidates) with[c] = step.to;
    const CalibSolution richer =
        solve_once(started_from(problem, best), options, with, ceres_covariance);
    bool changed = false;
    for (size_t c : candidates) {
      const double n = 2.0 * double(best.cameras[c].detections) * problem.board.corners();
      const double rss0 = best.cameras[c].rms_px * best.cameras[c].rms_px * n / 2.0;
      const double rss1 = richer.cameras[c].rms_px * richer.cameras[c].rms_px * n / 2.0;
      const double gain =
          n * std::log(rss0 / std::max(rss1, 1e-300)) - step.parameters * std::log(n);
      const bool folds = distortion_folds(richer.cameras[c].model, problem.cameras[c].width,
                                          problem.cameras[c].height);
      if (gain > 0.0 && !folds) {
        models[c] = step.to;
        reasons[c] += std::string("; adding ") + step.what +
                      " lowers the information criterion by " + fixed(gain, 1);
        changed = true;
      } else {
        reasons[c] += std::string("; adding ") + step.what +
                      (folds ? " would fold the model inside the image"
                             : " does not lower the information criterion");
      }
    }
    if (changed)
      best = models == with
                 ? richer
                 : solve_once(started_from(problem, best), options, models, ceres_covariance);
  }
  if (automatic) {
    for (size_t c = 0; c < nc; ++c) reasons[c] += std::string(": ") + lens_model_name(models[c]);
  }
  // No model that folds inside the image is returned: a chosen one gives way to the next
  // simpler; a forced one is an error.
  for (int round = 0; round < 4; ++round) {
    bool refit = false;
    for (size_t c = 0; c < nc; ++c) {
      const CalibCamera& cam = problem.cameras[c];
      const std::optional<double> fold =
          distortion_fold_radius(best.cameras[c].model, cam.width, cam.height);
      if (!fold) continue;
      if (!automatic || models[c] == LensModel::K1) {
        throw Error("calib: camera '" + cam.name + "': the lens model " +
                    lens_model_name(models[c]) +
                    " fitted folds over inside the image, at normalized radius " + fixed(*fold, 3) +
                    " (the mapping must be one-to-one out to the corners)" +
                    (automatic ? "" : ": choose a simpler --lens, or --lens auto"));
      }
      const LensModel was = models[c];
      models[c] = simpler(was);
      reasons[c] += std::string("; ") + lens_model_name(was) + " folded inside the image at " +
                    fixed(*fold, 3) + ", so " + lens_model_name(models[c]);
      refit = true;
    }
    if (!refit) break;
    best = solve_once(started_from(problem, best), options, models, ceres_covariance);
  }
  for (size_t c = 0; c < nc; ++c) {
    best.cameras[c].lens = models[c];
    best.cameras[c].lens_reason = reasons[c];
    best.cameras[c].reach = reach[c];
  }
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace calib

CalibSolution solve_rig(const CalibProblem& problem, const CalibSolveOptions& options) {
  return calib::solve_rig_impl(problem, options, false);
}

}  // namespace lf
