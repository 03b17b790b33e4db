// bench_calib (bench_calib.hpp).
#include "bench_calib.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "lf/image.hpp"
#include "plot.hpp"
#include "synthetic_rig.hpp"

namespace lf {

namespace {

struct BenchCalibRow {
  std::string rig;  // "4x4"
  size_t cameras = 0, detections = 0;
  CalibSolver solver = CalibSolver::DenseSchur;
  double rms_px = 0.0, centre_mm = 0.0, focal_pct = 0.0, seconds = 0.0;
  int iterations = 0;
};

// A number for the CSV; a non-finite one leaves the field empty.
std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

// Two panels, worst camera-centre error and reprojection RMS against seconds, one point series
// per solver (a gnuplot data block each), every point labelled by its rig.
std::string plot_rows(const std::vector<BenchCalibRow>& rows, const std::filesystem::path& png) {
  std::vector<CalibSolver> solvers;  // the solvers used, in the rows' order
  for (const BenchCalibRow& r : rows)
    if (std::find(solvers.begin(), solvers.end(), r.solver) == solvers.end())
      solvers.push_back(r.solver);
  std::ostringstream data, series_centre, series_rms;
  int block = 0;
  for (CalibSolver s : solvers) {
    bool any = false;
    for (const BenchCalibRow& r : rows) {
      if (r.solver != s || !std::isfinite(r.seconds) || !std::isfinite(r.centre_mm) ||
          !std::isfinite(r.rms_px))
        continue;
      data << r.seconds << " " << r.centre_mm << " " << r.rms_px << " \"" << r.rig << "\"\n";
      any = true;
    }
    if (!any) continue;
    data << "\n\n";
    const std::string name = calib_solver_name(s);
    const char* sep = block == 0 ? "plot " : ", ";
    series_centre << sep << "datafile index " << block << " using 1:2 with points pt 7 ps 1.5 lc "
                  << block + 1 << " title '" << name << "', '' index " << block
                  << " using 1:2:4 with labels offset 0,1 font ',8' tc lt " << block + 1
                  << " notitle";
    series_rms << sep << "datafile index " << block << " using 1:3 with points pt 7 ps 1.5 lc "
               << block + 1 << " title '" << name << "', '' index " << block
               << " using 1:3:4 with labels offset 0,1 font ',8' tc lt " << block + 1 << " notitle";
    ++block;
  }
  if (block == 0) return "plot skipped: no finite rows";
  const std::string commands =
      "set multiplot layout 1,2 title 'lfedit bench calib: error against solve time'\n"
      "set grid\nset logscale x\nset logscale y\nset key top left\n"
      "set xlabel 'seconds'\nset ylabel 'worst camera-centre error (mm)'\n"
      "set title 'camera centres against the truth'\n" +
      series_centre.str() + "\nset ylabel 'reprojection RMS (px)'\nset title 'reprojection RMS'\n" +
      series_rms.str() + "\nunset multiplot\n";
  return detail::gnuplot_png(png, data.str(), commands, 1200, 550);
}

}  // namespace

std::string bench_calib(const BenchCalibOptions& options) {
  std::vector<BenchCalibRow> rows;
  for (int n : options.sizes) {
    SyntheticRigOptions o;
    o.cols = o.rows = n;
    o.shots = options.shots;
    o.noise_px = options.noise_px;
    o.depth_min = 1.0;  // far enough that boards reach across the larger rigs
    o.depth_max = 1.8;
    o.seed = options.seed;
    const SyntheticRig rig = make_synthetic_rig(o);
    for (CalibSolver s : options.solvers) {
      CalibSolveOptions so;
      so.solver = s;
      so.threads = options.threads;
      so.covariance = options.covariance;
      const CalibSolution sol = solve_rig(rig.problem, so);
      double centre = 0.0, focal = 0.0;
      for (size_t c = 0; c < rig.truth.size(); ++c) {
        const CameraModel& m = sol.cameras[c].model;
        const CameraModel& t = rig.truth[c];
        centre = std::max(centre, glm::length(m.center - t.center));
        focal = std::max({focal, std::abs(m.intrinsics.fx / t.intrinsics.fx - 1.0),
                          std::abs(m.intrinsics.fy / t.intrinsics.fy - 1.0)});
      }
      BenchCalibRow row;
      row.rig = std::to_string(n) + "x" + std::to_string(n);
      row.cameras = rig.truth.size();
      row.detections = rig.problem.detections.size();
      row.solver = sol.solver_used;
      row.rms_px = sol.rms_px;
      row.centre_mm = centre * 1e3;
      row.focal_pct = focal * 100.0;
      row.seconds = sol.seconds;
      row.iterations = sol.iterations;
      rows.push_back(std::move(row));
    }
  }

  std::ostringstream table, csv;
  char line[256];
  std::snprintf(line, sizeof line, "%-7s %7s %10s %-15s %9s %11s %9s %8s %5s\n", "rig", "cameras",
                "detections", "solver", "rms px", "centre mm", "focal %", "seconds", "iter");
  table << line;
  csv << "rig,cameras,detections,solver,rms_px,centre_mm,focal_pct,seconds,iterations\n";
  for (const BenchCalibRow& r : rows) {
    std::snprintf(line, sizeof line, "%-7s %7zu %10zu %-15s %9.4f %11.4f %9.4f %8.2f %5d\n",
                  r.rig.c_str(), r.cameras, r.detections, calib_solver_name(r.solver), r.rms_px,
                  r.centre_mm, r.focal_pct, r.seconds, r.iterations);
    table << line;
    csv << r.rig << "," << r.cameras << "," << r.detections << "," << calib_solver_name(r.solver)
        << "," << csv_number(r.rms_px) << "," << csv_number(r.centre_mm) << ","
        << csv_number(r.focal_pct) << "," << csv_number(r.seconds) << "," << r.iterations << "\n";
  }
  if (!options.csv.empty()) {
    write_file_atomic(options.csv, csv.str());
    table << "csv: " << options.csv.string() << "\n";
  }
  std::filesystem::path png = options.plot;
  if (png.empty() && !options.csv.empty())
    png = std::filesystem::path(options.csv).replace_extension(".png");
  if (!png.empty()) table << plot_rows(rows, png) << "\n";
  return table.str();
}

}  // namespace lf
