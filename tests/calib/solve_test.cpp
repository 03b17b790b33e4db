// solve_rig (calib/solve) on synthetic rigs with known answers: accuracy against the truth and
// against OpenCV's per-camera calibrateCamera, the robust loss, the cost functor's Jacobian,
// degenerate rigs, the solver choice.
#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bench_calib.hpp"
#include "lf/calib.hpp"
#include "lf/error.hpp"
#include "rig_cost.hpp"
#include "solve_rig_impl.hpp"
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

bool has_warning(const CalibSolution& sol, const std::string& what) {
  for (const std::string& w : sol.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

// OpenCV's calibrateCamera on each camera's detections alone: focal errors and the RMS over
// every corner.
struct OpenCvResult {
  double median_focal_frac = 0.0;
  double rms_px = 0.0;
};

OpenCvResult opencv_per_camera(const SyntheticRig& rig) {
  const CalibProblem& p = rig.problem;
  std::vector<cv::Point3f> board;
  for (int k = 0; k < p.board.corners(); ++k) {
    const Vec3 c = p.board.corner(k);
    board.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y), 0.0f);
  }
  std::vector<double> focal;
  double sq = 0.0;
  long n = 0;
  for (size_t c = 0; c < p.cameras.size(); ++c) {
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    for (const BoardDetection& d : p.detections) {
      if (d.camera != static_cast<int>(c)) continue;
      object.push_back(board);
      image.emplace_back();
      for (const Vec2& pt : d.points)
        image.back().emplace_back(static_cast<float>(pt.x), static_cast<float>(pt.y));
    }
    cv::Mat K, dist;
    std::vector<cv::Mat> rvecs, tvecs;
    const double rms = cv::calibrateCamera(
        object, image, cv::Size(p.cameras[c].width, p.cameras[c].height), K, dist, rvecs, tvecs);
    const long points = static_cast<long>(object.size() * board.size());
    sq += rms * rms * points;
    n += points;
    focal.push_back(std::max(std::abs(K.at<double>(0, 0) / rig.truth[c].intrinsics.fx - 1.0),
                             std::abs(K.at<double>(1, 1) / rig.truth[c].intrinsics.fy - 1.0)));
  }
  std::sort(focal.begin(), focal.end());
  return {focal[focal.size() / 2], std::sqrt(sq / n)};
}

TEST(CalibSolve, RigOf3x3MatchesTruthAndOpenCv) {
  SyntheticRigOptions o;
  o.noise_px = 0.01;
  const SyntheticRig rig = make_synthetic_rig(o);
  // Partial visibility: some cameras miss some shots.
  ASSERT_LT(rig.problem.detections.size(), rig.problem.cameras.size() * rig.problem.shots.size());
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  const OpenCvResult cv = opencv_per_camera(rig);
  std::printf(
      "3x3: %zu detections, centre %.3g mm, focal max %.3g%% median %.3g%%, rms %.4f px, "
      "%d iterations, %.3f s; OpenCV per camera: median focal %.3g%%, rms %.4f px\n",
      rig.problem.detections.size(), e.max_center_m * 1e3, e.max_focal_frac * 100,
      e.median_focal_frac * 100, sol.rms_px, sol.iterations, sol.seconds,
      cv.median_focal_frac * 100, cv.rms_px);
  EXPECT_LT(e.max_center_m, 1e-3);
  EXPECT_LT(e.max_focal_frac, 0.005);
  EXPECT_LT(sol.rms_px, 2.0 * o.noise_px * std::sqrt(2.0));  // 2D noise: RMS sigma * sqrt 2
  EXPECT_LE(e.median_focal_frac, cv.median_focal_frac);
  EXPECT_LT(std::abs(sol.rms_px / cv.rms_px - 1.0), 0.25);
  EXPECT_EQ(sol.solver_used, CalibSolver::DenseSchur);
  EXPECT_GT(sol.iterations, 0);
  for (const std::string& w : sol.warnings) ADD_FAILURE() << w;

  // The uncertainties: the gauge camera's centre is held (0), the others' are positive, and the
  // errors against the truth are of the size of the sigmas (normalized RMS near 1).
  EXPECT_EQ(sol.cameras[0].sigma_center_m, 0.0);
  double z2 = 0.0;
  int nz = 0;
  for (size_t c = 0; c < sol.cameras.size(); ++c) {
    const CalibCameraResult& r = sol.cameras[c];
    const Intrinsics& t = rig.truth[c].intrinsics;
    const Intrinsics& m = r.model.intrinsics;
    ASSERT_GT(r.sigma_fx, 0.0);
    ASSERT_GT(r.sigma_cy, 0.0);
    if (c > 0) {
      ASSERT_GT(r.sigma_center_m, 0.0);
    }
    EXPECT_LT(r.sigma_center_m, 1e-3);
    for (const auto& [err, sigma] :
         {std::pair{m.fx - t.fx, r.sigma_fx}, std::pair{m.fy - t.fy, r.sigma_fy},
          std::pair{m.cx - t.cx, r.sigma_cx}, std::pair{m.cy - t.cy, r.sigma_cy}}) {
      z2 += (err / sigma) * (err / sigma);
      ++nz;
    }
    EXPECT_EQ(r.detections,
              static_cast<int>(std::count_if(
                  rig.problem.detections.begin(), rig.problem.detections.end(),
                  [&](const BoardDetection& d) { return d.camera == static_cast<int>(c); })));
  }
  // The same sigmas as ceres::Covariance's dense SVD of the whole Jacobian.
  const CalibSolution ref = calib::solve_rig_impl(rig.problem, CalibSolveOptions{}, true);
  for (size_t c = 0; c < sol.cameras.size(); ++c) {
    const CalibCameraResult& a = sol.cameras[c];
    const CalibCameraResult& b = ref.cameras[c];
    EXPECT_NEAR(a.sigma_fx, b.sigma_fx, 1e-4 * b.sigma_fx) << c;
    EXPECT_NEAR(a.sigma_fy, b.sigma_fy, 1e-4 * b.sigma_fy) << c;
    EXPECT_NEAR(a.sigma_cx, b.sigma_cx, 1e-4 * b.sigma_cx) << c;
    EXPECT_NEAR(a.sigma_cy, b.sigma_cy, 1e-4 * b.sigma_cy) << c;
    EXPECT_NEAR(a.sigma_center_m, b.sigma_center_m, 1e-4 * b.sigma_center_m) << c;
  }
  const double z = std::sqrt(z2 / nz);
  std::printf("3x3: intrinsics' errors / sigma: RMS %.2f over %d\n", z, nz);
  EXPECT_GT(z, 0.3);
  EXPECT_LT(z, 3.0);
}

// Moves a fraction of the corners by ~30 px (a detector's mismatch).
void add_outliers(SyntheticRig& rig, double fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int moved = 0;
  for (BoardDetection& d : rig.problem.detections)
    for (Vec2& p : d.points)
      if (u(rng) < fraction) {
        const double a = u(rng) * 6.283185307179586;
        p += 30.0 * Vec2(std::cos(a), std::sin(a));
        ++moved;
      }
  ASSERT_GT(moved, 5);
}

TEST(CalibSolve, RobustLossRejectsOutliers) {
  SyntheticRigOptions o;
  o.noise_px = 0.05;
  SyntheticRig rig = make_synthetic_rig(o);
  add_outliers(rig, 0.005, 7);
  CalibSolveOptions robust;
  robust.robust_scale_px = 1.0;
  CalibSolveOptions plain;
  plain.robust_scale_px = 0.0;
  const Errors er = errors_of(rig, solve_rig(rig.problem, robust));
  const Errors ep = errors_of(rig, solve_rig(rig.problem, plain));
  std::printf("outliers: centre error %.3g mm with Huber, %.3g mm without; focal %.3g%% / %.3g%%\n",
              er.max_center_m * 1e3, ep.max_center_m * 1e3, er.max_focal_frac * 100,
              ep.max_focal_frac * 100);
  EXPECT_LE(er.max_center_m, 2e-3);
  EXPECT_GT(ep.max_center_m, 2.0 * er.max_center_m);
}

// Central differences of a functor against Ceres's automatic derivatives, at a point where
// every term of the model (rotation, distortion's five coefficients) is active.
template <typename Functor, int A, int B>
void expect_jacobian_matches(const Functor& f, std::array<double, A> a, std::array<double, B> b) {
  ceres::AutoDiffCostFunction<Functor, 2, A, B> cost(new Functor(f));
  const double* params[2] = {a.data(), b.data()};
  double residual[2];
  std::array<double, 2 * A> ja;
  std::array<double, 2 * B> jb;
  double* jac[2] = {ja.data(), jb.data()};
  ASSERT_TRUE(cost.Evaluate(params, residual, jac));
  auto numeric = [&](double* x, int i, int n, const double* analytic) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
    const double saved = x[i];
    double plus[2], minus[2];
    x[i] = saved + h;
    ASSERT_TRUE(f(a.data(), b.data(), plus));
    x[i] = saved - h;
    ASSERT_TRUE(f(a.data(), b.data(), minus));
    x[i] = saved;
    for (int r = 0; r < 2; ++r) {
      const double d = (plus[r] - minus[r]) / (2 * h);
      EXPECT_NEAR(analytic[r * n + i], d, 1e-5 * std::max(1.0, std::abs(d)))
          << "param " << i << " residual " << r;
    }
  };
  for (int i = 0; i < A; ++i) numeric(a.data(), i, A, ja.data());
  for (int i = 0; i < B; ++i) numeric(b.data(), i, B, jb.data());
}

TEST(CalibSolve, CostJacobiansMatchCentralDifferences) {
  // A camera rotated 8 degrees about (1, 2, 0.5), quaternion (w, x, y, z).
  const Vec3 axis = glm::normalize(Vec3(1.0, 2.0, 0.5));
  const double h = 8.0 * 3.14159265358979 / 360.0;
  const std::array<double, 4> q{std::cos(h), std::sin(h) * axis.x, std::sin(h) * axis.y,
                                std::sin(h) * axis.z};
  const Vec3 bh = glm::normalize(Vec3(-0.3, 1.0, 0.2));
  const double g = 25.0 * 3.14159265358979 / 360.0;
  const std::array<double, 7> board{
      std::cos(g), std::sin(g) * bh.x, std::sin(g) * bh.y, std::sin(g) * bh.z, -0.12, -0.08, 0.9};
  const std::array<double, 9> k{1105.0, 1098.0, 641.5,   478.25, -0.11,
                                0.02,   0.0012, -0.0009, -0.004};
  std::array<double, 16> camera{};
  std::copy(q.begin(), q.end(), camera.begin());
  camera[4] = 0.03;
  camera[5] = -0.02;
  camera[6] = 0.005;
  std::copy(k.begin(), k.end(), camera.begin() + 7);
  const calib::CameraCornerCost f{{600.0, 400.0}, {0.14, 0.105, 0.0}};
  expect_jacobian_matches<calib::CameraCornerCost, 16, 7>(f, camera, board);

  calib::GaugeCornerCost gf{{600.0, 400.0}, {0.14, 0.105, 0.0}, {}};
  std::copy(camera.begin(), camera.begin() + 7, gf.pose);
  expect_jacobian_matches<calib::GaugeCornerCost, 9, 7>(gf, k, board);

  // The residual is lf::project's model: the same pixel from the camera model.
  CameraModel m;
  m.intrinsics = {k[0], k[1], k[2], k[3]};
  m.distortion.k = {k[4], k[5], k[6], k[7], k[8]};
  ceres::QuaternionToRotation(q.data(), ceres::ColumnMajorAdapter3x3(&m.rotation[0][0]));
  m.center = Vec3(camera[4], camera[5], camera[6]);
  Mat3 br(1.0);
  ceres::QuaternionToRotation(board.data(), ceres::ColumnMajorAdapter3x3(&br[0][0]));
  const std::optional<Vec2> px =
      project(m, br * Vec3(0.14, 0.105, 0.0) + Vec3(board[4], board[5], board[6]));
  ASSERT_TRUE(px.has_value());
  double r[2];
  ASSERT_TRUE(f(camera.data(), board.data(), r));
  EXPECT_NEAR(r[0], px->x - 600.0, 1e-9);
  EXPECT_NEAR(r[1], px->y - 400.0, 1e-9);
}

// The analytic CornerCost against central differences taken along each block's manifold (the
// solver's tangent space): J_ambient * PlusJacobian == d residual(Plus(x, h e_i)) / dh.
void expect_tangent_jacobian_matches(const ceres::CostFunction& cost,
                                     std::vector<std::vector<double>> blocks,
                                     const std::vector<const ceres::Manifold*>& manifolds) {
  const int nb = static_cast<int>(blocks.size());
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  std::vector<std::vector<double>> jac(nb);
  std::vector<double*> jp;
  for (int i = 0; i < nb; ++i) {
    jac[i].resize(2 * blocks[i].size());
    jp.push_back(jac[i].data());
  }
  double residual[2];
  ASSERT_TRUE(cost.Evaluate(params.data(), residual, jp.data()));
  for (int bi = 0; bi < nb; ++bi) {
    const int n = static_cast<int>(blocks[bi].size());
    const int m = manifolds[bi]->TangentSize();
    std::vector<double> plus_jac(static_cast<size_t>(n) * m);
    ASSERT_TRUE(manifolds[bi]->PlusJacobian(blocks[bi].data(), plus_jac.data()));
    const std::vector<double> x0 = blocks[bi];
    for (int t = 0; t < m; ++t) {
      double rp[2], rm[2];
      const double h = 1e-6 * (t >= m - 9 && n >= 9 ? std::max(1.0, std::abs(x0[n - m + t])) : 1.0);
      std::vector<double> delta(m, 0.0);
      delta[t] = h;
      ASSERT_TRUE(manifolds[bi]->Plus(x0.data(), delta.data(), blocks[bi].data()));
      ASSERT_TRUE(cost.Evaluate(params.data(), rp, nullptr));
      delta[t] = -h;
      ASSERT_TRUE(manifolds[bi]->Plus(x0.data(), delta.data(), blocks[bi].data()));
      ASSERT_TRUE(cost.Evaluate(params.data(), rm, nullptr));
      blocks[bi] = x0;
      for (int r = 0; r < 2; ++r) {
        double analytic = 0.0;
        for (int a = 0; a < n; ++a) analytic += jac[bi][r * n + a] * plus_jac[a * m + t];
        const double numeric = (rp[r] - rm[r]) / (2 * h);
        EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
            << "block " << bi << " tangent " << t << " residual " << r;
      }
    }
  }
}

TEST(CalibSolve, AnalyticCostMatchesCentralDifferencesAndAutodiff) {
  const Vec3 axis = glm::normalize(Vec3(1.0, 2.0, 0.5));
  const double h = 8.0 * 3.14159265358979 / 360.0;
  const Vec3 bh = glm::normalize(Vec3(-0.3, 1.0, 0.2));
  const double g = 25.0 * 3.14159265358979 / 360.0;
  const std::vector<double> board{
      std::cos(g), std::sin(g) * bh.x, std::sin(g) * bh.y, std::sin(g) * bh.z, -0.12, -0.08, 0.9};
  std::vector<double> camera{std::cos(h),
                             std::sin(h) * axis.x,
                             std::sin(h) * axis.y,
                             std::sin(h) * axis.z,
                             0.03,
                             -0.02,
                             0.005,
                             1105.0,
                             1098.0,
                             641.5,
                             478.25,
                             -0.11,
                             0.02,
                             0.0012,
                             -0.0009,
                             -0.004};
  const std::vector<double> intrinsics(camera.begin() + 7, camera.end());
  const double observed[2] = {600.0, 400.0}, corner[3] = {0.14, 0.105, 0.0};
  ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<12>> cam_m{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<12>()};
  ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>> board_m{
      ceres::QuaternionManifold(), ceres::EuclideanManifold<3>()};
  ceres::EuclideanManifold<9> intr_m;

  const calib::CornerCost analytic(observed, corner, nullptr);
  expect_tangent_jacobian_matches(analytic, {camera, board}, {&cam_m, &board_m});
  const calib::CornerCost gauge(observed, corner, camera.data());
  expect_tangent_jacobian_matches(gauge, {intrinsics, board}, {&intr_m, &board_m});
  // The autodiff functors, measured the same way.
  ceres::AutoDiffCostFunction<calib::CameraCornerCost, 2, 16, 7> autodiff(
      new calib::CameraCornerCost{{600.0, 400.0}, {0.14, 0.105, 0.0}});
  expect_tangent_jacobian_matches(autodiff, {camera, board}, {&cam_m, &board_m});

  // Same residual as the autodiff functor at another point.
  camera[11] = -0.2;
  const double* p[2] = {camera.data(), board.data()};
  double ra[2], rb[2];
  ASSERT_TRUE(analytic.Evaluate(p, ra, nullptr));
  ASSERT_TRUE(autodiff.Evaluate(p, rb, nullptr));
  EXPECT_NEAR(ra[0], rb[0], 1e-9);
  EXPECT_NEAR(ra[1], rb[1], 1e-9);
}

TEST(CalibSolve, FrontoParallelBoardsWarn) {
  SyntheticRigOptions o;
  o.tilt_min_deg = 0.0;
  o.tilt_max_deg = 3.0;
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("fronto-parallel: focal error max %.3g%%, centre %.3g mm, rms %.4f px\n",
              e.max_focal_frac * 100, e.max_center_m * 1e3, sol.rms_px);
  for (const std::string& w : sol.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_TRUE(has_warning(sol, "calib: boards nearly fronto-parallel"));
  EXPECT_LT(e.max_focal_frac, 0.2);
  for (const CalibCameraResult& r : sol.cameras) {
    EXPECT_TRUE(std::isfinite(r.model.intrinsics.fx) && std::isfinite(r.sigma_fx));
  }
  // Here the rig still pins the focal lengths (the cameras' own few-degree rotations tilt the
  // boards slightly against each image plane). Exactly fronto-parallel boards and cameras make
  // focal and board depth trade off exactly: the solver then stops at max_iterations with the
  // focal lengths drifted from their initial values (~7% here, from ~3%), the RMS still at the
  // noise, and says so: fronto-parallel, no convergence, and the focal lengths named as what
  // the data leave undetermined (their sigmas 0, the rest from a pseudo-inverse), or, should
  // even that fail, no covariance at all (every sigma 0).
  o.tilt_max_deg = 0.0;
  o.rotation_deg = 0.0;
  const SyntheticRig exact = make_synthetic_rig(o);
  const CalibSolution degenerate = solve_rig(exact.problem);
  const Errors de = errors_of(exact, degenerate);
  std::printf("exactly fronto-parallel: focal error max %.3g%%, centre %.3g mm, rms %.4f px\n",
              de.max_focal_frac * 100, de.max_center_m * 1e3, degenerate.rms_px);
  for (const std::string& w : degenerate.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_TRUE(has_warning(degenerate, "calib: boards nearly fronto-parallel"));
  const bool no_covariance = has_warning(degenerate, "calib: the covariance could not be computed");
  const bool named = has_warning(degenerate, "calib: the data leave some parameters undetermined");
  EXPECT_TRUE(no_covariance || named);
  EXPECT_TRUE(has_warning(degenerate, "without converging"));
  EXPECT_LT(de.max_focal_frac, 0.2);
  EXPECT_LT(degenerate.rms_px, 2.0 * o.noise_px * std::sqrt(2.0));
  for (const CalibCameraResult& r : degenerate.cameras) {
    EXPECT_TRUE(std::isfinite(r.model.intrinsics.fx) && std::isfinite(r.sigma_fx));
    EXPECT_EQ(r.sigma_fx, 0.0) << "an undetermined focal length has no sigma";
  }
  if (named) {
    for (const std::string& w : degenerate.warnings)
      if (w.find("undetermined") != std::string::npos) {
        EXPECT_NE(w.find("' fx"), std::string::npos) << w;
      }
  }
}

// A rig shape that must solve: centres within `center_m`, focal within `focal_frac`, finite.
void expect_solves(const SyntheticRigOptions& o, double center_m, double focal_frac,
                   const char* what) {
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("%s: %zu cameras, %zu detections, centre %.3g mm, focal %.3g%%, rms %.4f px, %d it\n",
              what, rig.problem.cameras.size(), rig.problem.detections.size(), e.max_center_m * 1e3,
              e.max_focal_frac * 100, sol.rms_px, sol.iterations);
  for (const std::string& w : sol.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_LT(e.max_center_m, center_m) << what;
  EXPECT_LT(e.max_focal_frac, focal_frac) << what;
  EXPECT_TRUE(std::isfinite(sol.rms_px)) << what;
  for (const CalibCameraResult& r : sol.cameras)
    for (double v : {r.model.center.x, r.model.center.y, r.model.center.z, r.model.intrinsics.fx,
                     r.model.intrinsics.cy, r.sigma_fx, r.sigma_center_m, r.model.distortion.k[0]})
      EXPECT_TRUE(std::isfinite(v)) << what;
}

TEST(CalibSolve, GantryTwoCamerasAndTinyBaselineSolve) {
  SyntheticRigOptions gantry;
  gantry.cols = 16;
  gantry.rows = 1;
  gantry.shots = 20;
  expect_solves(gantry, 1e-3, 0.005, "1x16 gantry");

  SyntheticRigOptions two;
  two.cols = 2;
  two.rows = 1;
  expect_solves(two, 1e-3, 0.005, "2 cameras");

  SyntheticRigOptions tiny;
  tiny.pitch = 0.001;
  tiny.position_m = 0.0002;
  tiny.pose_m = 0.0005;
  expect_solves(tiny, 1e-3, 0.005, "1 mm baseline");
}

TEST(CalibSolve, ConvergesFromPoorInitialValues) {
  // Four times the usual initial errors: focal +-12%, principal point +-20 px, poses +-12 mm and
  // up to 4 degrees off.
  SyntheticRigOptions o;
  o.focal_frac = 0.12;
  o.pp_px = 20.0;
  o.pose_m = 0.012;
  o.pose_deg = 4.0;
  const SyntheticRig rig = make_synthetic_rig(o);
  double initial_focal = 0.0;
  for (size_t c = 0; c < rig.truth.size(); ++c)
    initial_focal = std::max(
        initial_focal,
        std::abs(rig.problem.cameras[c].initial.intrinsics.fx / rig.truth[c].intrinsics.fx - 1.0));
  ASSERT_GT(initial_focal, 0.06);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  EXPECT_LT(e.max_center_m, 1e-3);
  EXPECT_LT(e.max_focal_frac, 0.005);
  EXPECT_LT(sol.rms_px, 2.0 * o.noise_px * std::sqrt(2.0));
}

TEST(CalibSolve, AnyCameraCanBeTheGauge) {
  SyntheticRig rig = make_synthetic_rig(SyntheticRigOptions{});
  // cam04 known exactly, cam00 as far off as the others.
  rig.problem.cameras[4].initial.rotation = rig.truth[4].rotation;
  rig.problem.cameras[4].initial.center = rig.truth[4].center;
  rig.problem.cameras[0].initial.center += Vec3(0.002, -0.003, 0.001);
  CalibSolveOptions o;
  o.gauge_camera = 4;
  const CalibSolution sol = solve_rig(rig.problem, o);
  const Errors e = errors_of(rig, sol);
  EXPECT_LT(e.max_center_m, 1e-3);
  EXPECT_LT(e.max_focal_frac, 0.005);
  EXPECT_EQ(sol.cameras[4].model.center, rig.truth[4].center);  // held
  EXPECT_EQ(sol.cameras[4].sigma_center_m, 0.0);
  EXPECT_GT(sol.cameras[0].sigma_center_m, 0.0);
}

template <typename F>
void expect_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no lf::Error";
  } catch (const Error& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << e.what() << " lacks " << part;
  }
}

TEST(CalibSolve, DegenerateInputIsAnErrorNamingIt) {
  const SyntheticRig rig = make_synthetic_rig(SyntheticRigOptions{});
  {  // a gauge camera that does not exist
    CalibSolveOptions o;
    o.gauge_camera = 9;
    expect_error([&] { solve_rig(rig.problem, o); }, {"gauge camera 9"});
  }
  {  // cam04 sees nothing
    CalibProblem p = rig.problem;
    std::erase_if(p.detections, [](const BoardDetection& d) { return d.camera == 4; });
    expect_error([&] { solve_rig(p); }, {"'cam04'", "no board detection"});
  }
  {  // cam07 sees only shots of its own
    CalibProblem p = rig.problem;
    for (BoardDetection& d : p.detections)
      if (d.camera == 7) {
        d.shot = static_cast<int>(p.shots.size());
        p.shots.push_back("alone" + std::to_string(d.shot) + ".png");
        p.initial_boards.push_back(p.initial_boards[0]);
      }
    expect_error([&] { solve_rig(p); }, {"'cam07'", "never seen together with the others"});
  }
  {  // cam02 in two shots only
    CalibProblem p = rig.problem;
    int kept = 0;
    std::erase_if(p.detections,
                  [&](const BoardDetection& d) { return d.camera == 2 && ++kept > 2; });
    expect_error([&] { solve_rig(p); }, {"'cam02'", "only 2 shots"});
  }
  {  // a detection with a corner too few, one with a NaN
    CalibProblem p = rig.problem;
    p.detections[5].points.pop_back();
    const std::string cam = p.cameras[p.detections[5].camera].name;
    const std::string shot = p.shots[p.detections[5].shot];
    expect_error([&] { solve_rig(p); }, {"'" + cam + "'", "'" + shot + "'", "53 corners"});
    p = rig.problem;
    p.detections[3].points[10].y = std::nan("");
    expect_error([&] { solve_rig(p); },
                 {"'" + p.cameras[p.detections[3].camera].name + "'", "not finite"});
  }
}

TEST(CalibSolve, FewShotsAndNoiseWarn) {
  SyntheticRigOptions o;
  o.noise_px = 0.5;
  SyntheticRig rig = make_synthetic_rig(o);
  int kept = 0;
  std::erase_if(rig.problem.detections,
                [&](const BoardDetection& d) { return d.camera == 5 && ++kept > 4; });
  CalibSolveOptions opt;
  opt.expected_noise_px = 0.1;
  const CalibSolution sol = solve_rig(rig.problem, opt);
  for (const std::string& w : sol.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_TRUE(has_warning(sol, "calib: fewer than 5 shots for camera(s) 'cam05'"));
  EXPECT_TRUE(has_warning(sol, "calib: reprojection RMS"));
  EXPECT_FALSE(has_warning(sol, "fronto-parallel"));
  opt.expected_noise_px = 0.5;
  EXPECT_FALSE(has_warning(solve_rig(rig.problem, opt), "calib: reprojection RMS"));
}

TEST(CalibSolve, DistortionFoldOverIsDetected) {
  CameraModel m;
  m.intrinsics = {700.0, 700.0, 639.5, 479.5};
  m.distortion.k = {-0.1, 0.015, 0.0004, -0.0003, 0.0};
  EXPECT_FALSE(distortion_folds(m, 1280, 960));
  m.distortion.k = {0.0, 0.0, 0.0, 0.0, -0.3};  // r (1 - 0.3 r^6) turns at r = 0.88 < 1.14
  EXPECT_TRUE(distortion_folds(m, 1280, 960));
  m.intrinsics = {700.0, 700.0, 319.5, 239.5};  // a smaller image stays inside the fold
  EXPECT_FALSE(distortion_folds(m, 640, 480));
}

TEST(CalibSolve, SolverChoice) {
  EXPECT_EQ(calib_solver_for(CalibSolver::Auto, 9), CalibSolver::DenseSchur);
  EXPECT_EQ(calib_solver_for(CalibSolver::Auto, 40), CalibSolver::DenseSchur);
  const CalibSolver large = calib_solver_for(CalibSolver::Auto, 256);
  EXPECT_TRUE(large == CalibSolver::SparseSchur || large == CalibSolver::IterativeSchur);
  EXPECT_EQ(calib_solver_for(CalibSolver::DenseSchur, 256), CalibSolver::DenseSchur);
  EXPECT_EQ(calib_solver_for(CalibSolver::IterativeSchur, 4), CalibSolver::IterativeSchur);
  EXPECT_STREQ(calib_solver_name(CalibSolver::SparseSchur), "sparse-schur");

  const SyntheticRig rig = make_synthetic_rig(SyntheticRigOptions{});
  CalibSolveOptions o;
  o.solver = CalibSolver::DenseSchur;
  const CalibSolution dense = solve_rig(rig.problem, o);
  for (CalibSolver s : {CalibSolver::SparseSchur, CalibSolver::IterativeSchur}) {
    o.solver = s;
    const CalibSolution other = solve_rig(rig.problem, o);
    EXPECT_EQ(other.solver_used, calib_solver_for(s, 9));
    for (size_t c = 0; c < dense.cameras.size(); ++c) {
      EXPECT_LT(glm::length(other.cameras[c].model.center - dense.cameras[c].model.center), 1e-6)
          << calib_solver_name(s);
      EXPECT_NEAR(other.cameras[c].model.intrinsics.fx, dense.cameras[c].model.intrinsics.fx, 1e-3)
          << calib_solver_name(s);
    }
    EXPECT_NEAR(other.rms_px, dense.rms_px, 1e-6);
  }
}

TEST(CalibSolve, BenchTableHasARowPerRigAndSolver) {
  BenchCalibOptions o;
  o.sizes = {2};
  o.solvers = {CalibSolver::DenseSchur, CalibSolver::IterativeSchur};
  o.shots = 8;
  const std::string table = bench_calib(o);
  std::printf("%s", table.c_str());
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3);
  EXPECT_NE(table.find("centre mm"), std::string::npos);
  EXPECT_NE(table.find("2x2"), std::string::npos);
  EXPECT_NE(table.find("dense-schur"), std::string::npos);
  EXPECT_NE(table.find("iterative-schur"), std::string::npos);
}

// ------------------------------------------------------------------------------------------
// The lens model (issue 24): fitted only as far as the corners reach, never folding

// The kind of rig: 640x480, f about 800, k3 = 0, boards partly outside the images.
SyntheticRigOptions small_lens_rig() {
  SyntheticRigOptions o;
  o.width = 640;
  o.height = 480;
  o.focal = 800.0;
  o.distortion = {-0.12, 0.03, 1e-4, -1e-4, 0.0};
  o.board = BoardSpec{9, 6, 0.03};
  o.shots = 15;
  o.noise_px = 0.1;
  o.depth_min = 0.9;
  o.depth_max = 1.6;
  o.spread = 1.5;
  o.seed = 3;
  return o;
}

TEST(CalibLens, AutoHoldsK3WhereTheCornersDoNotReachTheEdges) {
  const SyntheticRig rig = make_synthetic_rig(small_lens_rig());
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("auto: worst centre %.3f mm, worst focal %.3f%%\n", e.max_center_m * 1e3,
              e.max_focal_frac * 100.0);
  for (size_t c = 0; c < sol.cameras.size(); ++c) {
    const CalibCameraResult& r = sol.cameras[c];
    std::printf("  camera %zu: %s, k2 %.3f, k3 %.3f: %s\n", c, lens_model_name(r.lens),
                r.model.distortion.k[1], r.model.distortion.k[4], r.lens_reason.c_str());
    EXPECT_NE(r.lens, LensModel::Auto);
    EXPECT_NE(r.lens_reason.find("the corners reach"), std::string::npos) << r.lens_reason;
    if (r.lens != LensModel::Full) {
      EXPECT_EQ(r.model.distortion.k[4], 0.0);
    }
    EXPECT_LT(std::abs(r.model.distortion.k[4]), 0.2) << "camera " << c;
    EXPECT_LT(std::abs(r.model.distortion.k[1] - 0.03), 0.1) << "camera " << c;
    EXPECT_FALSE(distortion_folds(r.model, 640, 480)) << "camera " << c;
    EXPECT_GT(r.sigma_fx, 0.0) << "camera " << c;
    if (c != 0) {
      EXPECT_GT(r.sigma_center_m, 0.0) << "camera " << c;
    }
  }
  EXPECT_FALSE(has_warning(sol, "covariance could not"));
  EXPECT_FALSE(has_warning(sol, "undetermined"));
  for (const std::string& w : sol.warnings) EXPECT_EQ(w.find("folds"), std::string::npos) << w;
  // 0.35 mm built by GCC, 0.54 by clang (the synthetic detections differ in the last bits, and
  // so which corners fall inside the images).
  EXPECT_LT(e.max_center_m, 0.6e-3);
  EXPECT_LT(e.max_focal_frac, 0.005);
  // All five coefficients on the same shots: k3 (true 0) wanders, and k2 with it.
  CalibSolveOptions full;
  full.lens = LensModel::Full;
  const CalibSolution all = solve_rig(rig.problem, full);
  double worst_k3 = 0.0;
  for (const CalibCameraResult& r : all.cameras)
    worst_k3 = std::max(worst_k3, std::abs(r.model.distortion.k[4]));
  std::printf("full: worst |k3| %.3f\n", worst_k3);
  EXPECT_GT(worst_k3, 0.5);
}

TEST(CalibLens, BoardsInTheCentreGiveK1AndAForcedModelThatFoldsIsAnError) {
  SyntheticRigOptions o = small_lens_rig();
  o.depth_min = 2.0;  // far boards: the corners reach about a third of the half-diagonal
  o.depth_max = 3.0;
  o.spread = 0.5;
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  for (const CalibCameraResult& r : sol.cameras) {
    EXPECT_LT(r.reach, 0.5);
    EXPECT_EQ(r.lens, LensModel::K1) << r.lens_reason;
    EXPECT_FALSE(distortion_folds(r.model, 640, 480));
  }
  std::printf("central boards: worst focal %.3f%%, worst centre %.2f mm\n",
              e.max_focal_frac * 100.0, e.max_center_m * 1e3);
  EXPECT_LT(e.max_focal_frac, 0.01);
  EXPECT_LT(e.max_center_m, 8e-3);
  CalibSolveOptions full;
  full.lens = LensModel::Full;
  try {
    solve_rig(rig.problem, full);
    ADD_FAILURE() << "a folding forced model was returned";
  } catch (const Error& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("folds over inside the image, at normalized radius"), std::string::npos) << m;
    EXPECT_NE(m.find("camera 'cam"), std::string::npos) << m;
    EXPECT_NE(m.find("--lens"), std::string::npos) << m;
  }
}

TEST(CalibLens, StrongBarrelDistortionOfAWideLens) {
  SyntheticRigOptions o = small_lens_rig();
  o.focal = 380.0;  // about 80 degrees across
  o.distortion = {-0.35, 0.12, 2e-4, -1e-4, -0.015};
  o.depth_min = 0.35;
  o.depth_max = 0.7;
  o.spread = 1.0;
  o.pitch = 0.04;
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("wide barrel: rms %.3f px, worst centre %.3f mm, worst focal %.3f%%\n", sol.rms_px,
              e.max_center_m * 1e3, e.max_focal_frac * 100.0);
  for (const CalibCameraResult& r : sol.cameras) {
    std::printf("  %s (reach %.2f): k1 %.3f k2 %.3f k3 %.3f\n", lens_model_name(r.lens), r.reach,
                r.model.distortion.k[0], r.model.distortion.k[1], r.model.distortion.k[4]);
    EXPECT_FALSE(distortion_folds(r.model, 640, 480));
    EXPECT_NE(r.lens, LensModel::K1) << "a strong barrel needs more than k1";
  }
  EXPECT_LT(sol.rms_px, 2.0 * o.noise_px * std::sqrt(2.0));
  EXPECT_LT(e.max_center_m, 1e-3);
  EXPECT_LT(e.max_focal_frac, 0.01);
}

// The other extreme cases: each calibrates within its stated bounds or fails with a
// named reason.
TEST(CalibExtreme, ThreeShotsPerCamera) {
  SyntheticRigOptions o = small_lens_rig();
  o.shots = 3;
  o.depth_min = 1.3;
  o.depth_max = 1.5;
  o.spread = 0.2;  // every camera sees all three
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("3 shots: worst centre %.2f mm, worst focal %.2f%%, rms %.3f px\n",
              e.max_center_m * 1e3, e.max_focal_frac * 100.0, sol.rms_px);
  EXPECT_TRUE(has_warning(sol, "fewer than 5 shots"));
  EXPECT_LT(e.max_focal_frac, 0.05);
  // Three boards fix the cameras poorly; the sigmas say how poorly.
  for (size_t c = 1; c < sol.cameras.size(); ++c) {
    const CalibCameraResult& r = sol.cameras[c];
    const double err = glm::length(r.model.center - rig.truth[c].center);
    std::printf("  camera %zu (%s): centre error %.1f mm, sigma %.1f mm\n", c,
                lens_model_name(r.lens), err * 1e3, r.sigma_center_m * 1e3);
    EXPECT_GT(r.sigma_center_m, 0.0);
    EXPECT_LT(err, 5.0 * r.sigma_center_m + 1e-3) << "camera " << c;
    EXPECT_FALSE(distortion_folds(r.model, 640, 480));
  }
}

TEST(CalibExtreme, ACameraWithTwoShotsIsNamed) {
  SyntheticRigOptions o = small_lens_rig();
  SyntheticRig rig = make_synthetic_rig(o);
  // Camera 4 keeps two of its detections.
  int kept = 0;
  std::vector<BoardDetection> detections;
  for (const BoardDetection& d : rig.problem.detections)
    if (d.camera != 4 || kept++ < 2) detections.push_back(d);
  rig.problem.detections = detections;
  try {
    solve_rig(rig.problem);
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("'" + rig.problem.cameras[4].name + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("only 2 shots; at least 3"), std::string::npos) << m;
  }
}

TEST(CalibExtreme, ALongLensIsNearlyAffine) {
  SyntheticRigOptions o = small_lens_rig();
  o.focal = 4000.0;  // a 9 degree field: the board's perspective hardly shows
  o.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  o.board = BoardSpec{9, 6, 0.02};
  o.shots = 20;
  o.depth_min = 3.5;
  o.depth_max = 4.5;
  o.spread = 0.2;  // boards near the axis: every camera's narrow view sees them all
  o.pitch = 0.08;
  const SyntheticRig rig = make_synthetic_rig(o);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("long lens: worst focal %.2f%%, worst centre %.1f mm, rms %.3f px\n",
              e.max_focal_frac * 100.0, e.max_center_m * 1e3, sol.rms_px);
  for (const std::string& w : sol.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_LT(sol.rms_px, 2.0 * o.noise_px * std::sqrt(2.0));
  EXPECT_LT(e.max_focal_frac, 0.01);
  // Along the viewing axis a nearly affine camera is placed poorly; its sigma says so: the
  // error stays within a few sigmas.
  for (size_t c = 1; c < sol.cameras.size(); ++c) {
    const CalibCameraResult& r = sol.cameras[c];
    const double err = glm::length(r.model.center - rig.truth[c].center);
    std::printf("  camera %zu: centre error %.1f mm, sigma %.1f mm\n", c, err * 1e3,
                r.sigma_center_m * 1e3);
    EXPECT_TRUE(std::isfinite(r.sigma_fx));
    EXPECT_GT(r.sigma_center_m, 0.0);
    EXPECT_LT(err, 5.0 * r.sigma_center_m + 1e-3) << "camera " << c;
    EXPECT_FALSE(distortion_folds(r.model, 640, 480));
  }
}

TEST(CalibExtreme, A16By16RigWithOnePercentOutliers) {
  SyntheticRigOptions o;
  o.cols = o.rows = 16;
  o.shots = 20;
  o.noise_px = 0.05;
  o.depth_min = 1.0;  // as bench calib: far enough that boards reach across the rig
  o.depth_max = 1.8;
  SyntheticRig rig = make_synthetic_rig(o);
  add_outliers(rig, 0.01, 11);
  const CalibSolution sol = solve_rig(rig.problem);
  const Errors e = errors_of(rig, sol);
  std::printf("16x16, 1%% outliers: worst centre %.2f mm, worst focal %.3f%%, %.1f s\n",
              e.max_center_m * 1e3, e.max_focal_frac * 100.0, sol.seconds);
  EXPECT_LT(e.max_center_m, 2e-3);
  EXPECT_LT(e.max_focal_frac, 0.002);
  for (const CalibCameraResult& r : sol.cameras)
    EXPECT_FALSE(distortion_folds(r.model, o.width, o.height));
}

TEST(CalibLens, NamesAreParsedAndPrintedBothWays) {
  for (LensModel m :
       {LensModel::Auto, LensModel::K1, LensModel::K1K2, LensModel::K1K2P, LensModel::Full})
    EXPECT_EQ(parse_lens_model(lens_model_name(m)), m);
  EXPECT_FALSE(parse_lens_model("k3"));
  EXPECT_FALSE(parse_lens_model(""));
}

}  // namespace
}  // namespace lf
