// `lfedit bench render`: error against run time for the CPU reference evaluator.
//
// One synthetic light field (17x17 views of 512x512 by default) of textured, soft-edged spheres
// and cards with exact ground truth. Rows: a pinhole view at a camera and one between cameras
// (error: PSNR against the exact radiance of the same rays, i.e. what quadrilinear interpolation
// and 8-bit storage cost), and disk-aperture refocusing with 16, 64 and 289 samples (error:
// PSNR against a 1024-sample render of the same aperture, i.e. what too few samples cost).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "field_program.hpp"
#include "lf/cli.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/parallel.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"

namespace lf {

namespace {

SynthScene bench_scene() {
  SynthScene scene = synth_backdrop();
  SynthScene front = synth_spheres();
  scene.spheres.insert(scene.spheres.end(), front.spheres.begin(), front.spheres.end());
  scene.planes.insert(scene.planes.end(), front.planes.begin(), front.planes.end());
  return scene;
}

std::string plane_text(double z, double half) {
  std::ostringstream s;
  s << std::setprecision(17) << "plane(center: (0, 0, " << -z << "), right: (" << half
    << ", 0, 0), up: (0, " << half << ", 0))";
  return s.str();
}

struct Row {
  std::string name;
  long long samples = 0;
  double ms = 0.0;
  double psnr = 0.0;
  std::string against;
};

}  // namespace

std::string bench_render(const BenchOptions& options) {
  const int grid = options.quick ? 9 : 17;
  const int res = options.quick ? 128 : 512;
  const int out_size = options.quick ? 128 : 512;
  const int ref_samples = options.quick ? 256 : 1024;
  std::vector<int> sample_counts = {16, 64, 289};

  CaptureOptions cap;
  cap.rows = cap.cols = grid;
  cap.spacing = 0.16 / (grid - 1);  // a 16 cm array whatever the grid
  cap.st_depth = 1.0;
  cap.st_half_width = cap.st_half_height = 0.5;
  cap.width = cap.height = res;
  cap.source = "synthetic:bench";
  SynthScene truth = bench_scene();
  auto t0 = std::chrono::steady_clock::now();
  Capture capture = render_capture(truth, cap);
  // Store the views as a real sRGB light field would be: 8-bit texels.
  auto lf = LightField::from_views(capture.info, capture.views);
  double capture_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::filesystem::path lf_path = "/lfedit-bench/bench.lf";
  LightFieldMap lfs{{lf_path, lf}};
  const std::string decl = "lightfield L = load(\"" + lf_path.string() + "\")\n";

  RenderOptions ro;
  ro.width = ro.height = out_size;
  ro.quiet = true;
  ro.backend = Backend::Cpu;
  auto timed = [&](const std::string& text, int repeats, Image* image) {
    std::vector<double> ms;
    for (int k = 0; k < repeats; ++k) {
      RenderStats stats;
      *image = render_scene_text(text, "/lfedit-bench/bench.lfs", lfs, ro, &stats);
      ms.push_back(stats.seconds * 1000.0);
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
  };

  // The exact image of a pinhole at `eye` through the ST rectangle, from the analytic scene.
  auto exact_pinhole = [&](const Vec3& eye) {
    Image im(out_size, out_size);
    Rect screen = capture.info.st;
    parallel_for(0, size_t(out_size), [&](size_t y) {
      for (int x = 0; x < out_size; ++x) {
        Ray r = detail::pixel_ray(eye, screen, x, int(y), out_size, out_size);
        Rgba c = truth.radiance(r);
        im.at(x, int(y)) = c;
      }
    });
    return im;
  };

  std::vector<Row> rows;
  const double half = 0.5;
  {
    const Vec3 eye = capture.info.camera_position(capture.info.view_index(grid / 2, grid / 2));
    std::ostringstream s;
    s << decl << "render project((" << eye.x << ", " << eye.y << ", 0), " << plane_text(1.0, half)
      << ", L)\n";
    Image im;
    double ms = timed(s.str(), 5, &im);
    rows.push_back({"pinhole at a camera", 1, ms, psnr_srgb(im, exact_pinhole(eye)), "exact"});
  }
  {
    // Half way between four cameras: every pixel blends four views.
    const double off = cap.spacing / 2;
    const Vec3 eye(off, off, 0.0);
    std::ostringstream s;
    s << std::setprecision(17) << decl << "render project((" << off << ", " << off << ", 0), "
      << plane_text(1.0, half) << ", L)\n";
    Image im;
    double ms = timed(s.str(), 5, &im);
    rows.push_back({"pinhole between cameras", 1, ms, psnr_srgb(im, exact_pinhole(eye)), "exact"});
  }
  // Refocus on the near sphere through a disk covering most of the array.
  const double focus = 0.8;
  const double radius = 0.06;
  auto refocus_text = [&](int samples) {
    std::ostringstream s;
    s << std::setprecision(17) << decl << "render sum(i in disk(center: (0, 0, 0), right: ("
      << radius << ", 0, 0), up: (0, " << radius << ", 0), samples: " << samples
      << ")) project(i, " << plane_text(focus, half * focus) << ", L)\n";
    return s.str();
  };
  Image reference;
  double ref_ms = timed(refocus_text(ref_samples), 1, &reference);
  for (int n : sample_counts) {
    Image im;
    double ms = timed(refocus_text(n), n <= 16 ? 3 : 1, &im);
    rows.push_back({"refocus, disk aperture", n, ms, psnr_srgb(im, reference),
                    std::to_string(ref_samples) + " samples"});
  }
  rows.push_back({"refocus, disk aperture (reference)", ref_samples, ref_ms, INFINITY, "itself"});

  std::ostringstream t;
  t << "lfedit bench render: CPU reference evaluator, " << worker_count() << " threads\n";
  t << "light field: " << grid << "x" << grid << " views of " << res << "x" << res
    << " (synthetic, 8-bit sRGB texels; captured in " << std::fixed << std::setprecision(1)
    << capture_s << " s); output " << out_size << "x" << out_size << "\n\n";
  t << std::left << std::setw(36) << "case" << std::right << std::setw(8) << "samples"
    << std::setw(12) << "ms/frame" << std::setw(12) << "PSNR dB" << "  against\n";
  std::ostringstream csv;
  csv << "case,samples,ms_per_frame,psnr_db,against\n";
  for (const auto& r : rows) {
    t << std::left << std::setw(36) << r.name << std::right << std::setw(8) << r.samples
      << std::setw(12) << std::setprecision(1) << r.ms << std::setw(12) << std::setprecision(2);
    if (std::isinf(r.psnr))
      t << "inf";
    else
      t << r.psnr;
    t << "  " << r.against << "\n";
    csv << r.name << "," << r.samples << "," << r.ms << "," << r.psnr << "," << r.against << "\n";
  }
  if (!options.csv.empty()) write_file_atomic(options.csv, csv.str());
  return t.str();
}

int run_bench(const std::vector<std::string>& argv) {
  Args args(argv, {"--csv"}, {"--quick", "--quiet"});
  const std::string& what = args.need(0, "what to measure (render)");
  if (what != "render") throw Error("bench: unknown benchmark '" + what + "'; available: render");
  BenchOptions options;
  options.quick = args.flag("--quick");
  options.csv = args.value("--csv").value_or("");
  options.quiet = args.flag("--quiet");
  std::fputs(bench_render(options).c_str(), stdout);
  return 0;
}

}  // namespace lf
