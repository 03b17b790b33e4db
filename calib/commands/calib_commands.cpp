// `lfedit calib SHOTS_DIR -o RIG.json ...`: detect, initialise, solve, fit the rig frame, write;
// `lfedit calib --plane-parallax ...`: plane + parallax; `lfedit bench calib`: the solver's error
// against time on synthetic rigs.
#include "calib_commands.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "bench_calib.hpp"
#include "calib_board.hpp"
#include "calib_rig.hpp"
#include "lf/calib.hpp"
#include "lf/error.hpp"
#include "lf/plane_parallax.hpp"

namespace lf {

CalibRun calibrate_shots(const std::filesystem::path& shots_dir, const BoardSpec& board, int rows,
                         int cols, const RigFrameOptions& frame, const CalibSolveOptions& solve,
                         const std::filesystem::path& rig_json, bool quiet) {
  CalibRun run;
  run.problem = load_board_shots(shots_dir, board, rows, cols, quiet, &run.warnings);
  BoardInitReport init;
  initialise_problem(run.problem, solve.gauge_camera, &init);
  run.solution = solve_rig(run.problem, solve);
  run.rig = fit_rig_frame(run.problem, run.solution, rows, cols, frame);
  write_rig_json(rig_json, run.rig);
  // The rig frame carries the solution's warnings and its own.
  for (const auto* list : {&init.warnings, &run.rig.warnings})
    run.warnings.insert(run.warnings.end(), list->begin(), list->end());
  return run;
}

namespace {

constexpr const char* kCalibUsage =
    "usage: lfedit calib SHOTS_DIR -o RIG.json --board COLSxROWS --square METRES\n"
    "                    --grid ROWSxCOLS [--st-depth METRES] [--view-size WxH]\n"
    "                    [--solver auto|dense-schur|sparse-schur]\n"
    "                    [--lens auto|k1|k1k2|k1k2p|full] [--force] [--quiet]\n"
    "  calibrates a camera array from checkerboard shots and writes RIG.json for\n"
    "  'lfedit ingest rig' (schema in the README).\n"
    "  SHOTS_DIR    one folder per camera; sorted folder names fill the grid row by row\n"
    "               (row 0 the top); inside, one image per shot, the same file name in two\n"
    "               folders the same moment (a camera may lack a shot)\n"
    "  --board      inner corners of the checkerboard per row and per column (e.g. 9x6)\n"
    "  --square     side of one square, metres (sets the rig's scale)\n"
    "  --grid       rows and columns of the camera array\n"
    "  --st-depth   the ST plane z = -METRES in the rig frame (default: the boards' median\n"
    "               depth)\n"
    "  --view-size  texels of the ST rectangle (default: the first camera's image size)\n"
    "  --solver     the bundle adjustment's linear solver (default auto)\n"
    "  --lens       the distortion coefficients fitted: k1; k1 k2; k1 k2 p1 p2; full (all\n"
    "               five, with k3); auto (default): per camera from how far its corners\n"
    "               reach into the image (k1 under 30% of the half-diagonal, k1 k2 p1 p2\n"
    "               up to 80%, k3 beyond where the information criterion takes it), and\n"
    "               never a model that folds over inside the image (a forced one that does\n"
    "               is an error)\n"
    "  --force      replace an existing RIG.json (refused without it; written atomically)\n"
    "\n"
    "usage: lfedit calib --plane-parallax SHOTS_DIR --board COLSxROWS --grid ROWSxCOLS\n"
    "                    --plane-shot FILE --offplane-shot FILE [--pitch METRES] [--quiet]\n"
    "  plane + parallax (Vaish et al. 2004) for arrays where only a reference plane is known:\n"
    "  in every camera folder, FILE of --plane-shot shows the board on the reference plane\n"
    "  and FILE of --offplane-shot the same board at another depth. Prints each camera's\n"
    "  homography to the centre camera with its residual, the cameras' relative positions\n"
    "  (in metres when --pitch gives the distance from the centre camera to its right\n"
    "  neighbour), the rank-1 residual and the ratio of the second to the first singular\n"
    "  value of the parallax.\n";

constexpr const char* kBenchCalibUsage =
    "usage: lfedit bench calib [--sizes N,N,...] [--shots N] [--noise PX] [--covariance]\n"
    "                          [--csv FILE] [--plot FILE.png]\n"
    "  synthetic NxN rigs (default 4, 8, 16) solved with every linear solver: reprojection\n"
    "  RMS, the worst camera-centre and focal errors against the truth, seconds, iterations.\n"
    "  --csv writes the table as CSV; --plot (default: the CSV's name with .png) draws, with\n"
    "  gnuplot, the worst camera-centre error and the RMS against seconds, one series per\n"
    "  solver, each point labelled by its rig (skipped, and said so, without gnuplot).\n";

int run_plane_parallax(const Args& args) {
  const std::string& dir = args.need(0, "the shots folder (lfedit calib --plane-parallax DIR)");
  if (args.positional().size() > 1)
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  for (const char* option :
       {"-o", "--output", "--square", "--st-depth", "--view-size", "--solver", "--lens"})
    if (args.value(option))
      throw Error(std::string(option) + ": not for lfedit calib --plane-parallax");
  PlaneParallaxImages images;
  parse_size(args.need_value("--board"), "--board", &images.cols, &images.rows);
  int rows = 0, cols = 0;
  parse_size(args.need_value("--grid"), "--grid", &rows, &cols);
  const std::string plane = args.need_value("--plane-shot");
  const std::string offplane = args.need_value("--offplane-shot");
  for (const auto& folder : camera_folders(dir, rows, cols)) {
    images.plane_shots.push_back(folder / plane);
    images.offplane_shots.push_back(folder / offplane);
    images.camera_names.push_back(folder.filename().string());
  }
  images.reference = (rows / 2) * cols + cols / 2;
  PlaneParallaxInput input = plane_parallax_input_from_images(images);
  if (auto v = args.value("--pitch")) {
    const double pitch = parse_number(*v, "--pitch");
    if (!(pitch > 0.0)) throw Error("--pitch: expected a positive number of metres");
    if (cols < 2) throw Error("--pitch: the grid has one column, no right neighbour to scale by");
    const int right =
        images.reference % cols + 1 < cols ? images.reference + 1 : images.reference - 1;
    input.scale = PlaneParallaxScale{images.reference, right, pitch};
  }
  const PlaneParallaxResult result = solve_plane_parallax(input);
  std::cout << plane_parallax_report(result, images.camera_names);
  return 0;
}

CalibSolver parse_solver(const std::string& s) {
  if (s == "auto") return CalibSolver::Auto;
  if (s == "dense-schur") return CalibSolver::DenseSchur;
  if (s == "sparse-schur") return CalibSolver::SparseSchur;
  throw Error("--solver: expected auto, dense-schur or sparse-schur, got '" + s + "'");
}

int run_calib(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"-o", "--output", "--board", "--square", "--grid", "--st-depth", "--view-size",
                   "--solver", "--lens", "--plane-shot", "--offplane-shot", "--pitch"},
                  {"--plane-parallax", "--force"});
  if (args.flag("--plane-parallax")) return run_plane_parallax(args);
  for (const char* option : {"--plane-shot", "--offplane-shot", "--pitch"})
    if (args.value(option)) throw Error(std::string(option) + ": only with --plane-parallax");
  const std::string& dir = args.need(0, "the shots folder (lfedit calib SHOTS_DIR -o RIG.json)");
  if (args.positional().size() > 1)
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  auto out = args.value("-o");
  if (!out) out = args.value("--output");
  if (!out) throw Error("missing option -o RIG.json (where to write the calibration)");
  // An existing calibration is a user's work (and may have been edited by hand): replaced only
  // with --force, and refused before the shots are read. The write itself is atomic.
  {
    std::error_code ec;
    if (std::filesystem::is_directory(*out, ec))
      throw Error(*out + ": is a folder; -o names the RIG.json file to write");
    if (!args.flag("--force") && std::filesystem::exists(std::filesystem::symlink_status(*out, ec)))
      throw Error(*out + " exists; --force replaces it");
  }
  BoardSpec board;
  parse_size(args.need_value("--board"), "--board", &board.cols, &board.rows);
  board.square = parse_number(args.need_value("--square"), "--square");
  if (!(board.square > 0.0)) throw Error("--square: expected a positive number of metres");
  int rows = 0, cols = 0;
  parse_size(args.need_value("--grid"), "--grid", &rows, &cols);
  RigFrameOptions frame;
  if (auto v = args.value("--st-depth")) {
    frame.st_depth = parse_number(*v, "--st-depth");
    if (!(frame.st_depth > 0.0)) throw Error("--st-depth: expected a positive number of metres");
  }
  if (auto v = args.value("--view-size"))
    parse_size(*v, "--view-size", &frame.view_width, &frame.view_height);
  CalibSolveOptions solve;
  if (auto v = args.value("--solver")) solve.solver = parse_solver(*v);
  if (auto v = args.value("--lens")) {
    const std::optional<LensModel> m = parse_lens_model(*v);
    if (!m) throw Error("--lens: expected auto, k1, k1k2, k1k2p or full, got '" + *v + "'");
    solve.lens = *m;
  }
  const bool quiet = args.flag("--quiet");
  solve.quiet = quiet;

  const CalibRun run = calibrate_shots(dir, board, rows, cols, frame, solve, *out, quiet);
  const CalibProblem& problem = run.problem;
  const CalibSolution& solution = run.solution;
  const RigFrame& rig = run.rig;
  // --quiet: the warnings alone (on stderr), no report.
  if (quiet) {
    for (const std::string& w : run.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    return 0;
  }
  std::printf(
      "calibrated %dx%d cameras from %zu shots (%zu board detections): RMS %.3f px, "
      "%d iterations, %.2f s (%s)\n",
      rows, cols, problem.shots.size(), problem.detections.size(), solution.rms_px,
      solution.iterations, solution.seconds, calib_solver_name(solution.solver_used));
  for (const RigCameraEntry& e : rig.cameras) {
    std::printf(
        "  %s (row %d, col %d): RMS %.3f px over %d shots, f %.1f/%.1f px, centre "
        "(%.4f, %.4f, %.4f) m\n",
        e.name.c_str(), e.row, e.col, e.rms_px, e.detections, e.model.intrinsics.fx,
        e.model.intrinsics.fy, e.model.center.x, e.model.center.y, e.model.center.z);
    std::printf("    lens %s: %s\n", lens_model_name(e.lens), e.lens_reason.c_str());
  }
  std::printf("ST plane z = -%.4f m, %.4f x %.4f m, %dx%d texels\n", rig.st_depth,
              2 * rig.half_width, 2 * rig.half_height, rig.view_width, rig.view_height);
  for (const std::string& w : run.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

}  // namespace

int run_bench_calib(const std::vector<std::string>& argv) {
  const Args args(argv, {"--sizes", "--shots", "--noise", "--csv", "--plot"}, {"--covariance"});
  if (!args.positional().empty()) throw Error("unexpected argument '" + args.positional()[0] + "'");
  BenchCalibOptions options;
  if (auto v = args.value("--sizes")) {
    options.sizes.clear();
    std::string rest = *v;
    while (!rest.empty()) {
      const size_t comma = rest.find(',');
      const int n = parse_positive_int(rest.substr(0, comma), "--sizes");
      if (n > 64) throw Error("--sizes: at most 64x64 cameras, got " + std::to_string(n));
      options.sizes.push_back(n);
      rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    }
  }
  if (auto v = args.value("--shots")) options.shots = parse_positive_int(*v, "--shots");
  if (auto v = args.value("--noise")) {
    options.noise_px = parse_number(*v, "--noise");
    if (!(options.noise_px >= 0.0)) throw Error("--noise: expected pixels >= 0");
  }
  options.covariance = args.flag("--covariance");
  if (auto v = args.value("--csv")) options.csv = *v;
  if (auto v = args.value("--plot")) options.plot = *v;
  std::cout << bench_calib(options);
  return 0;
}

const char* const kBenchCalibUsageText = kBenchCalibUsage;

std::vector<Command> calib_commands() {
  return {{"calib", run_calib, "calibrate a camera array from checkerboard shots -> RIG.json",
           kCalibUsage}};
}

}  // namespace lf
