// `lfedit calib SHOTS_DIR -o RIG.json ...`: detect, initialise, solve, fit the rig frame, write.
#include "calib_commands.hpp"

#include <cstdio>
#include <string>

#include "calib_board.hpp"
#include "calib_rig.hpp"
#include "lf/calib.hpp"
#include "lf/error.hpp"

namespace lf {

namespace {

constexpr const char* kCalibUsage =
    "usage: lfedit calib SHOTS_DIR -o RIG.json --board COLSxROWS --square METRES\n"
    "                    --grid ROWSxCOLS [--st-depth METRES] [--view-size WxH]\n"
    "                    [--solver auto|dense-schur|sparse-schur] [--quiet]\n"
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
    "  --solver     the bundle adjustment's linear solver (default auto)\n";

CalibSolver parse_solver(const std::string& s) {
  if (s == "auto") return CalibSolver::Auto;
  if (s == "dense-schur") return CalibSolver::DenseSchur;
  if (s == "sparse-schur") return CalibSolver::SparseSchur;
  throw Error("--solver: expected auto, dense-schur or sparse-schur, got '" + s + "'");
}

int run_calib(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      {"-o", "--output", "--board", "--square", "--grid", "--st-depth", "--view-size", "--solver"},
      {});
  const std::string& dir = args.need(0, "the shots folder (lfedit calib SHOTS_DIR -o RIG.json)");
  if (args.positional().size() > 1)
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  auto out = args.value("-o");
  if (!out) out = args.value("--output");
  if (!out) throw Error("missing option -o RIG.json (where to write the calibration)");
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
  const bool quiet = args.flag("--quiet");
  solve.quiet = quiet;

  std::vector<std::string> warnings;
  CalibProblem problem = load_board_shots(dir, board, rows, cols, quiet, &warnings);
  BoardInitReport init;
  initialise_problem(problem, solve.gauge_camera, &init);
  const CalibSolution solution = solve_rig(problem, solve);
  RigFrame rig = fit_rig_frame(problem, solution, rows, cols, frame);
  write_rig_json(*out, rig);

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
  }
  std::printf("ST plane z = -%.4f m, %.4f x %.4f m, %dx%d texels\n", rig.st_depth,
              2 * rig.half_width, 2 * rig.half_height, rig.view_width, rig.view_height);
  for (const auto* list : {&warnings, &init.warnings, &rig.warnings})
    for (const std::string& w : *list) std::printf("warning: %s\n", w.c_str());
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

}  // namespace

std::vector<Command> calib_commands() {
  return {{"calib", run_calib, "calibrate a camera array from checkerboard shots -> RIG.json",
           kCalibUsage}};
}

}  // namespace lf
