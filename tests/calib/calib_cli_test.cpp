// `lfedit calib` end to end on a synthetic rig (then `lfedit ingest rig`), and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "calib_rig.hpp"
#include "calib_synth.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "plot.hpp"
#include "test_support.hpp"

namespace lf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// The largest distance between corresponding points after the best rigid alignment (Kabsch).
double aligned_residual(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Vec3 ma(0.0), mb(0.0);
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= double(a.size());
  mb /= double(b.size());
  cv::Matx33d cov = cv::Matx33d::zeros();
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec3 p = a[i] - ma, q = b[i] - mb;
    cov += cv::Vec3d(q.x, q.y, q.z) * cv::Vec3d(p.x, p.y, p.z).t();
  }
  cv::Matx33d u, vt;
  cv::Matx31d w;
  cv::SVD::compute(cov, w, u, vt);
  cv::Matx33d d = cv::Matx33d::eye();
  d(2, 2) = cv::determinant(u * vt) < 0 ? -1.0 : 1.0;
  const cv::Matx33d r = u * d * vt;  // a -> b
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec3 p = a[i] - ma;
    const cv::Vec3d q = r * cv::Vec3d(p.x, p.y, p.z);
    worst = std::max(worst, glm::length(Vec3(q[0], q[1], q[2]) - (b[i] - mb)));
  }
  return worst;
}

std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

// Each view's PSNR against the centre view of a light field written by `ingest rig`.
std::vector<double> psnr_to_centre(const fs::path& lf_dir, int rows, int cols) {
  const Image centre = read_image(lf_dir / view_file_name(rows / 2, cols / 2, ColorSpace::Srgb));
  std::vector<double> out;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      out.push_back(psnr_srgb(read_image(lf_dir / view_file_name(r, c, ColorSpace::Srgb)), centre));
  return out;
}

// The rig has the default lens (k1 about -0.1): `ingest rig` undistorts each view with the
// calibrated intrinsics and distortion in the same resampling as the rectification.
// Calibrates the synthetic rig of `spec` through the command line and rectifies its scene
// shots (a photo at z = -1.5 m) with the result and with the truth: each view against the
// centre view, the calibrated within 1 dB of the true calibration's.
void calibrate_and_rectify(const synth::SynthRigSpec& spec, double centre_mm, double focal_frac,
                           bool against_full = false) {
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  const fs::path dir = test::scratch_dir();
  synth::write_board_shots(rig, dir / "shots", false);
  synth::write_scene_shots(rig, dir / "images", 1.5);
  char square[32];
  std::snprintf(square, sizeof square, "%g", spec.board.square);
  const auto run =
      test::run_lfedit("calib " + q(dir / "shots") + " -o " + q(dir / "rig.json") +
                       " --board 9x6 --square " + square + " --grid 3x3 --st-depth 1.5");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::printf("%s", run.output.c_str());
  EXPECT_NE(run.output.find("    lens k1"), std::string::npos) << "the report names each model";
  EXPECT_EQ(run.output.find("folds"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("covariance could not"), std::string::npos) << run.output;
  const json j = read_json(dir / "rig.json");
  ASSERT_EQ(j["cameras"].size(), 9u);
  std::vector<Vec3> found, truth;
  double worst_f = 0.0;
  for (size_t i = 0; i < 9; ++i) {
    const json& c = j["cameras"][i];
    EXPECT_EQ(c["name"], rig.names[i]);
    found.emplace_back(c["center"][0].get<double>(), c["center"][1].get<double>(),
                       c["center"][2].get<double>());
    truth.push_back(rig.cameras[i].center);
    // The lens model chosen, and why (auto: from the corners' reach).
    const std::string model = c["lens"]["model"].get<std::string>();
    EXPECT_TRUE(model == "k1" || model == "k1k2" || model == "k1k2p" || model == "full") << model;
    EXPECT_NE(c["lens"]["reason"].get<std::string>().find("the corners reach"), std::string::npos);
    const double fx = c["intrinsics"]["fx"].get<double>(), fy = c["intrinsics"]["fy"].get<double>();
    worst_f = std::max(worst_f, std::abs(fx / rig.cameras[i].intrinsics.fx - 1.0));
    worst_f = std::max(worst_f, std::abs(fy / rig.cameras[i].intrinsics.fy - 1.0));
  }
  const double residual = aligned_residual(found, truth);
  std::printf("end to end: centres within %.3f mm after alignment, focals within %.3f%%\n",
              residual * 1e3, worst_f * 100);
  EXPECT_LT(residual, centre_mm * 1e-3);
  EXPECT_LT(worst_f, focal_frac);
  EXPECT_LT(j["calibration_rms_px"].get<double>(), 0.3);

  // The true calibration's RIG.json, the same ST plane and view size.
  CalibProblem problem;
  problem.board = spec.board;
  for (const std::string& n : rig.names)
    problem.cameras.push_back(CalibCamera{n, spec.width, spec.height, {}});
  RigFrameOptions options;
  options.st_depth = 1.5;
  write_rig_json(dir / "true.json",
                 fit_rig_frame(problem, synth::true_solution(rig), 3, 3, options));
  for (const std::string name : {"rig", "true"}) {
    std::string cmd = "ingest rig ";
    cmd += q(dir / (name + ".json"));
    cmd += " ";
    cmd += q(dir / "images");
    cmd += " -o ";
    cmd += q(dir / (name + ".lf"));
    cmd += " --quiet";
    const auto in = test::run_lfedit(cmd);
    ASSERT_EQ(in.exit_code, 0) << in.output;
  }
  const std::vector<double> cal = psnr_to_centre(dir / "rig.lf", 3, 3);
  const std::vector<double> tru = psnr_to_centre(dir / "true.lf", 3, 3);
  std::vector<double> full;
  if (against_full) {
    // The same shots with all five coefficients free, for the figure (README).
    const auto f = test::run_lfedit("calib " + q(dir / "shots") + " -o " + q(dir / "full.json") +
                                    " --board 9x6 --square " + square +
                                    " --grid 3x3 --st-depth 1.5 --lens full --quiet");
    if (f.exit_code == 0) {
      const auto in =
          test::run_lfedit("ingest rig " + q(dir / "full.json") + " " + q(dir / "images") + " -o " +
                           q(dir / "full.lf") + " --quiet");
      if (in.exit_code == 0) full = psnr_to_centre(dir / "full.lf", 3, 3);
    } else {
      std::printf("--lens full: %s", f.output.c_str());
    }
  }
  for (size_t v = 0; v < 9; ++v) {
    if (v == 4) continue;
    std::printf("view %zu vs centre: %.2f dB (true calibration %.2f dB", v, cal[v], tru[v]);
    if (!full.empty()) std::printf(", --lens full %.2f dB", full[v]);
    std::printf(")\n");
    EXPECT_GT(cal[v], tru[v] - 1.0) << "view " << v;
    EXPECT_GT(tru[v], 30.0) << "view " << v;  // the true rectification itself works
  }
}

TEST(CalibCli, EndToEndThreeByThreeRig) {
  synth::SynthRigSpec spec;
  // Boards over the whole field of view, so that the lens model is measured where the scene
  // shots use it.
  spec.shots = 14;
  spec.spread_x = 0.32;
  spec.spread_y = 0.24;
  // Scene shots with a camera's noise (1 level of 8 bits): noise-free, the comparison measures
  // misregistration of a few hundredths of a texel (both PSNRs near 50 dB).
  spec.scene_noise_sigma = 1.0;
  calibrate_and_rectify(spec, 1.0, 0.005);
}

// The rig (24): 640x480, f 800, k3 = 0, 15 boards at about 1.2 m that reach only part of
// each image (some shots partly outside). With all five coefficients free, k3 wandered to -11
// and the worst view fell 11 dB below the true calibration's.
TEST(CalibCli, EndToEndRigWhoseBoardsReachPartOfTheImages) {
  synth::SynthRigSpec spec;
  spec.width = 640;
  spec.height = 480;
  spec.focal = 800.0;
  spec.distortion = Distortion{{-0.1, 0.03, 1e-4, -1e-4, 0.0}};
  spec.board = BoardSpec{9, 6, 0.03};
  spec.shots = 15;
  spec.board_depth = 1.2;
  spec.spread_x = 0.06;
  spec.spread_y = 0.045;
  spec.scene_noise_sigma = 1.0;
  spec.seed = 5;
  calibrate_and_rectify(spec, 0.5, 0.005, true);
}

// A small, fast rig for the error cases.
fs::path small_shots(const fs::path& dir) {
  synth::SynthRigSpec spec;
  spec.rows = 1;
  spec.cols = 2;
  spec.shots = 4;
  spec.width = 320;
  spec.height = 240;
  spec.focal = 280;
  spec.partial_shots = false;
  synth::write_board_shots(synth::make_synth_rig(spec), dir / "shots", false);
  return dir / "shots";
}

std::string calib_error(const fs::path& shots, const std::string& grid = "1x2") {
  const auto run =
      test::run_lfedit("calib " + q(shots) + " -o " + q(shots.parent_path() / "r.json") +
                       " --board 9x6 --square 0.04 --grid " + grid + " --quiet");
  EXPECT_NE(run.exit_code, 0) << run.output;
  EXPECT_FALSE(fs::exists(shots.parent_path() / "r.json"));
  return run.output;
}

TEST(CalibCli, CameraMayLackAShot) {
  const fs::path shots = small_shots(test::scratch_dir());
  fs::remove(shots / "cam_00_01" / "shot_03.png");
  // Not on a terminal: no progress; without --quiet, the report.
  const auto run =
      test::run_lfedit("calib " + q(shots) + " -o " + q(shots.parent_path() / "r.json") +
                       " --board 9x6 --square 0.04 --grid 1x2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("from 4 shots (7 board detections)"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("cam_00_01 (row 0, col 1): RMS"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("over 3 shots"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::exists(shots.parent_path() / "r.json"));
  // --quiet: the RIG.json, and of the output the warnings alone (these few shots have some).
  const auto quiet =
      test::run_lfedit("calib " + q(shots) + " -o " + q(shots.parent_path() / "quiet.json") +
                       " --board 9x6 --square 0.04 --grid 1x2 --quiet");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_NE(quiet.output.find("warning: calib: fewer than 5 shots"), std::string::npos)
      << quiet.output;
  std::istringstream lines(quiet.output);
  for (std::string line; std::getline(lines, line);)
    EXPECT_EQ(line.rfind("warning: ", 0), 0u) << line;
  EXPECT_TRUE(fs::exists(shots.parent_path() / "quiet.json"));
}

TEST(CalibCli, GridThatDoesNotMatchTheFolders) {
  const fs::path shots = small_shots(test::scratch_dir());
  const std::string out = calib_error(shots, "2x2");
  EXPECT_NE(out.find("--grid 2x2 needs 4 camera folders, found 2"), std::string::npos) << out;
  EXPECT_NE(out.find("cam_00_01"), std::string::npos) << out;
}

TEST(CalibCli, ImagesOfDifferentSizes) {
  const fs::path shots = small_shots(test::scratch_dir());
  write_image(shots / "cam_00_01" / "shot_09.png", Image(100, 80, Rgba(0.5f, 0.5f, 0.5f, 1)));
  const std::string out = calib_error(shots);
  EXPECT_NE(out.find("camera folder cam_00_01, file shot_09.png: 100x80 pixels"), std::string::npos)
      << out;
}

TEST(CalibCli, BoardNeverFound) {
  const fs::path shots = small_shots(test::scratch_dir());
  for (const char* s : {"shot_00.png", "shot_01.png", "shot_02.png", "shot_03.png"})
    write_image(shots / "cam_00_01" / s, Image(320, 240, Rgba(0.5f, 0.5f, 0.5f, 1)));
  const std::string out = calib_error(shots);
  EXPECT_NE(out.find("camera folder cam_00_01: the 9x6 board was not found in any of its 4 "
                     "images (first shot_00.png)"),
            std::string::npos)
      << out;
}

TEST(CalibCli, AnUnknownLensModelIsNamed) {
  const fs::path shots = small_shots(test::scratch_dir());
  const auto run =
      test::run_lfedit("calib " + q(shots) + " -o " + q(shots.parent_path() / "r.json") +
                       " --board 9x6 --square 0.04 --grid 1x2 --lens k4");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("--lens: expected auto, k1, k1k2, k1k2p or full, got 'k4'"),
            std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(shots.parent_path() / "r.json"));
}

TEST(CalibCli, UnreadableImage) {
  const fs::path shots = small_shots(test::scratch_dir());
  std::ofstream(shots / "cam_00_00" / "shot_05.png") << "not a png";
  const std::string out = calib_error(shots);
  EXPECT_NE(out.find("camera folder cam_00_00, file shot_05.png"), std::string::npos) << out;
}

}  // namespace
}  // namespace lf

namespace lf {
namespace {

TEST(CalibCli, BenchCalibReportsErrorAndTimeForEverySolver) {
  const test::CommandResult r = test::run_lfedit("bench calib --sizes 2,3 --shots 8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int rows = 0;
  std::istringstream lines(r.output);
  std::string line;
  while (std::getline(lines, line)) {
    char rig[16], solver[32];
    int cameras = 0, detections = 0, iterations = 0;
    double rms = 0, centre_mm = 0, focal_pct = 0, seconds = 0;
    if (std::sscanf(line.c_str(), "%15s %d %d %31s %lf %lf %lf %lf %d", rig, &cameras, &detections,
                    solver, &rms, &centre_mm, &focal_pct, &seconds, &iterations) != 9)
      continue;
    ++rows;
    EXPECT_TRUE(cameras == 4 || cameras == 9) << line;
    EXPECT_LT(rms, 0.2) << line;  // the synthetic corners carry 0.05 px of noise
    EXPECT_LT(centre_mm, 2.0) << line;
    EXPECT_LT(focal_pct, 0.5) << line;
    EXPECT_TRUE(std::isfinite(seconds) && seconds >= 0.0) << line;
  }
  EXPECT_EQ(rows, 6) << r.output;  // two rigs x three solvers
  const test::CommandResult help = test::run_lfedit("help bench");
  EXPECT_NE(help.output.find("lfedit bench calib"), std::string::npos) << help.output;
  EXPECT_EQ(test::run_lfedit("bench calib --sizes 0").exit_code, 1);
}

TEST(CalibCli, BenchCalibWritesCsvAndPlot) {
  const fs::path dir = test::scratch_dir();
  const fs::path csv = dir / "calib.csv", png = dir / "calib.png";
  const test::CommandResult r = test::run_lfedit("bench calib --sizes 2 --shots 8 --csv '" +
                                                 csv.string() + "' --plot '" + png.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(csv);
  ASSERT_TRUE(in) << csv;
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "rig,cameras,detections,solver,rms_px,centre_mm,focal_pct,seconds,iterations");
  int rows = 0;
  std::vector<std::string> solvers;
  while (std::getline(in, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) f.push_back(field);
    ASSERT_EQ(f.size(), 9u) << line;
    EXPECT_EQ(f[0], "2x2") << line;
    EXPECT_EQ(f[1], "4") << line;
    EXPECT_GT(std::stoi(f[2]), 0) << line;
    solvers.push_back(f[3]);
    for (int i : {4, 5, 6, 7, 8}) {
      ASSERT_FALSE(f[size_t(i)].empty()) << "column " << i << ": " << line;
      size_t used = 0;
      const double v = std::stod(f[size_t(i)], &used);
      EXPECT_EQ(used, f[size_t(i)].size()) << line;
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << "column " << i << ": " << line;
    }
    EXPECT_LT(std::stod(f[4]), 0.2) << line;  // 0.05 px of noise on the corners
    EXPECT_LT(std::stod(f[5]), 2.0) << line;
  }
  EXPECT_EQ(rows, 3) << r.output;  // one rig x three solvers
  std::sort(solvers.begin(), solvers.end());
  EXPECT_EQ(std::unique(solvers.begin(), solvers.end()), solvers.end()) << r.output;
  EXPECT_NE(r.output.find("csv: " + csv.string()), std::string::npos) << r.output;
  // No scratch or temporary files are left beside the outputs.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();

  if (!detail::on_path("gnuplot")) {
    EXPECT_NE(r.output.find("plot skipped: gnuplot is not on PATH"), std::string::npos) << r.output;
    GTEST_SKIP() << "gnuplot is not on PATH: the PNG is not checked";
  }
  EXPECT_NE(r.output.find("plot: " + png.string()), std::string::npos) << r.output;
  std::ifstream p(png, std::ios::binary);
  ASSERT_TRUE(p) << png;
  char sig[8] = {};
  p.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image image = read_image(png);
  EXPECT_EQ(image.width, 1200);
  EXPECT_EQ(image.height, 550);
  // Not a blank canvas: more than one colour is drawn.
  bool varied = false;
  for (const auto& px : image.pixels) varied = varied || px != image.pixels.front();
  EXPECT_TRUE(varied);
}

}  // namespace
}  // namespace lf
