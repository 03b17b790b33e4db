// Board detection and the initial guess: synthetic images with known corners, and the OpenCV
// sample stereo pair against cv::stereoCalibrate.
#include "calib_board.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>

#include "calib_synth.hpp"
#include "lf/calib.hpp"
#include "test_support.hpp"

namespace lf {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> grey_of(const Image& img) {
  std::vector<uint8_t> g(img.pixels.size());
  for (size_t i = 0; i < g.size(); ++i) g[i] = linear_to_srgb8(img.pixels[i].r);
  return g;
}

TEST(CalibBoard, FindsEveryCornerOfASyntheticBoard) {
  synth::SynthRigSpec spec;  // 3x3, distortion k1 about -0.1, noise sigma 2 grey levels
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  double worst = 0.0, sum = 0.0;
  int n = 0, boards = 0;
  for (int c : {0, 4, 8}) {
    for (int s = 0; s < spec.shots; ++s) {
      if (!synth::sees_whole_board(rig, c, s, 4.0)) continue;
      const auto found = detect_board(grey_of(synth::render_board_shot(rig, c, s)), spec.width,
                                      spec.height, spec.board);
      ASSERT_TRUE(found.has_value()) << rig.names[size_t(c)] << " " << rig.shots[size_t(s)];
      const std::vector<Vec2> truth = synth::true_corners(rig, c, s);
      for (size_t k = 0; k < truth.size(); ++k) {
        const double e = glm::length((*found)[k] - truth[k]);
        worst = std::max(worst, e);
        sum += e;
        ++n;
      }
      ++boards;
    }
  }
  EXPECT_GE(boards, 15);
  std::printf("detection: %d boards, corner error mean %.4f px, max %.4f px\n", boards, sum / n,
              worst);
  EXPECT_LT(worst, 0.15);  // also fails when the corner order is reversed
  EXPECT_LT(sum / n, 0.06);
}

TEST(CalibBoard, InitialGuessIsNearTheTruth) {
  synth::SynthRigSpec spec;
  spec.rows = 2;
  spec.cols = 2;
  spec.partial_shots = false;
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  CalibProblem problem;
  problem.board = spec.board;
  problem.shots = rig.shots;
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    problem.cameras.push_back(CalibCamera{rig.names[c], spec.width, spec.height, {}});
    for (size_t s = 0; s < rig.shots.size(); ++s) {
      const auto found = detect_board(grey_of(synth::render_board_shot(rig, int(c), int(s))),
                                      spec.width, spec.height, spec.board);
      if (found) problem.detections.push_back(BoardDetection{int(c), int(s), *found});
    }
  }
  initialise_problem(problem, 0, nullptr);
  // Camera 0's frame is the solver frame: compare baselines (the gauge-independent part).
  const CameraModel& t0 = rig.cameras[0];
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const CameraModel& init = problem.cameras[c].initial;
    EXPECT_NEAR(init.intrinsics.fx, rig.cameras[c].intrinsics.fx, 0.03 * spec.focal) << c;
    const Vec3 truth = t0.rotation * (rig.cameras[c].center - t0.center);
    EXPECT_LT(glm::length(init.center - truth), 0.01) << "camera " << c;
  }
}

// The pipeline up to the solver on a rig with lens distortion (k1 about -0.1) and shots that
// some cameras see only in part: distances between the camera centres (gauge-free), focals and
// k1 against the truth.
TEST(CalibBoard, PipelineRecoversADistortedRig) {  // a 2x3 rig
  synth::SynthRigSpec spec;
  spec.rows = 2;
  spec.shots = 10;
  spec.spread_x = 0.25;
  spec.spread_y = 0.18;
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  const fs::path shots = test::scratch_dir() / "shots";
  synth::write_board_shots(rig, shots, false);
  std::vector<std::string> warnings;
  CalibProblem problem = load_board_shots(shots, spec.board, 2, 3, true, &warnings);
  // Some cameras see some boards only in part: a camera's warning counts the images it did not
  // find the board in, and those and its detections make up its images.
  int missing = 0;
  for (size_t c = 0; c < 6; ++c) {
    int found = 0, unseen = 0;
    for (const BoardDetection& d : problem.detections) found += d.camera == int(c);
    const std::string head = "calib: camera " + rig.names[c] + ": board not found in ";
    for (const std::string& w : warnings)
      if (w.rfind(head, 0) == 0) unseen += std::atoi(w.c_str() + head.size());
    EXPECT_EQ(found + unseen, spec.shots) << rig.names[c];
    missing += unseen;
  }
  EXPECT_GT(missing, 0);
  initialise_problem(problem, 0, nullptr);
  const CalibSolution solution = solve_rig(problem);
  double worst_d = 0.0, worst_f = 0.0, worst_k1 = 0.0;
  for (size_t i = 0; i < 6; ++i) {
    const CameraModel& m = solution.cameras[i].model;
    const CameraModel& t = rig.cameras[i];
    for (size_t j = 0; j < i; ++j) {
      const double found = glm::length(m.center - solution.cameras[j].model.center);
      const double truth = glm::length(t.center - rig.cameras[j].center);
      worst_d = std::max(worst_d, std::abs(found - truth));
    }
    worst_f = std::max(worst_f, std::abs(m.intrinsics.fx / t.intrinsics.fx - 1.0));
    worst_k1 = std::max(worst_k1, std::abs(m.distortion.k[0] - t.distortion.k[0]));
  }
  std::printf(
      "distorted 2x3 rig: RMS %.3f px, centre distances within %.3f mm, focals within "
      "%.3f%%, k1 within %.4f\n",
      solution.rms_px, worst_d * 1e3, worst_f * 100, worst_k1);
  EXPECT_LT(solution.rms_px, 0.1);
  EXPECT_LT(worst_d, 0.001);
  EXPECT_LT(worst_f, 0.005);
  EXPECT_LT(worst_k1, 0.01);
}

// The OpenCV sample stereo pair as a 1x2 rig: the pipeline's RMS against cv::stereoCalibrate's
// on the same corners.
TEST(CalibBoard, StereoPairMatchesStereoCalibrate) {
  LF_REQUIRE_DATA("chessboard_stereo");
  const fs::path data = test::shared_data() / "chessboard_stereo";
  const fs::path shots = test::scratch_dir() / "shots";
  fs::create_directories(shots / "left");
  fs::create_directories(shots / "right");
  for (const auto& e : fs::directory_iterator(data)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("left", 0) == 0 && e.path().extension() == ".jpg")
      fs::copy_file(e.path(), shots / "left" / name.substr(4));
    if (name.rfind("right", 0) == 0 && e.path().extension() == ".jpg")
      fs::copy_file(e.path(), shots / "right" / name.substr(5));
  }
  const BoardSpec board{9, 6, 0.025};
  CalibProblem problem = load_board_shots(shots, board, 1, 2, true, nullptr);
  ASSERT_EQ(problem.cameras.size(), 2u);
  EXPECT_EQ(problem.cameras[0].name, "left");
  // Keep the shots both cameras found the board in: the same corners for both solvers.
  std::vector<int> seen(problem.shots.size(), 0);
  for (const BoardDetection& d : problem.detections) seen[size_t(d.shot)] |= 1 << d.camera;
  std::vector<BoardDetection> both;
  for (const BoardDetection& d : problem.detections)
    if (seen[size_t(d.shot)] == 3) both.push_back(d);
  problem.detections = both;
  const size_t pairs = both.size() / 2;
  ASSERT_GE(pairs, 8u);
  initialise_problem(problem, 0, nullptr);
  const CalibSolution solution = solve_rig(problem);

  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  for (size_t s = 0; s < problem.shots.size(); ++s) {
    if (seen[s] != 3) continue;
    std::vector<cv::Point3f> o;
    for (int k = 0; k < board.corners(); ++k) {
      const Vec3 p = board.corner(k);
      o.emplace_back(float(p.x), float(p.y), 0.0f);
    }
    object.push_back(o);
    for (const BoardDetection& d : problem.detections) {
      if (d.shot != int(s)) continue;
      std::vector<cv::Point2f> pts;
      for (const Vec2& p : d.points) pts.emplace_back(float(p.x), float(p.y));
      (d.camera == 0 ? left : right).push_back(pts);
    }
  }
  const cv::Size size(problem.cameras[0].width, problem.cameras[0].height);
  cv::Mat k1, d1, k2, d2, r, t, e, f;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(object, left, size, k1, d1, rv, tv);
  cv::calibrateCamera(object, right, size, k2, d2, rv, tv);
  const double cv_rms = cv::stereoCalibrate(
      object, left, right, k1, d1, k2, d2, size, r, t, e, f, cv::CALIB_USE_INTRINSIC_GUESS,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-10));
  std::printf("stereo pair: %zu shots, pipeline RMS %.4f px, stereoCalibrate RMS %.4f px\n", pairs,
              solution.rms_px, cv_rms);
  EXPECT_NEAR(solution.rms_px, cv_rms, 0.1 * cv_rms);
  // The baseline: stereoCalibrate's translation against the pipeline's camera distance.
  const double baseline =
      glm::length(solution.cameras[1].model.center - solution.cameras[0].model.center);
  EXPECT_NEAR(baseline, cv::norm(t), 0.02 * cv::norm(t));
}

}  // namespace
}  // namespace lf
