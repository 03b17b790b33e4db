// `lfedit bench view`: the live editor's frame time on the paper's figure scenes, while the user
// drags the camera (each frame a new view motion through the uniforms and, for sums, the few
// lens samples view::drag_lens_limit gives, and 8 for comparison) and when the view is still (every
// sample), with the error the dragged frames carry against the full frame at the same place. The
// frame is what lfedit view does for one: the analysis of what the moved scene reads (against the
// views already uploaded) and the renderer's draw and read-back, on a headless EGL context; the
// window's own part (the image into the window's texture, the panel) is not in it.
#include "bench_view.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "args.hpp"
#include "demo_figures.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/render.hpp"
#include "lf/scene.hpp"
#include "parallel.hpp"
#include "view_camera.hpp"

namespace lf {

const char* const kBenchViewUsageText =
    "       lfedit bench view [--quick] [--size N] [--frames N] [--csv FILE] [--quiet]\n"
    "  view:   lfedit view's frame on each figure scene (lfedit demo --figure): ms a frame\n"
    "          while the camera is dragged (the view moved every frame, sums at as few lens\n"
    "          samples as fit 50 ms, and at 8) and when still (every sample), and the dragged "
    "frame's sRGB PSNR against\n"
    "          the full frame at the same place; GPU (EGL), N x N pixels (default 512; --quick\n"
    "          256), medians of --frames frames (default 12; --quick 4).\n";

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string cell(double v, int precision) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "inf";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", precision, v);
  return s;
}

struct Row {
  std::string figure;
  long long samples = 1;  // lens samples a pixel, full
  long long drag_samples = 1;
  double still_ms = NAN, drag_ms = NAN, drag_db = NAN;
  long long drag8_samples = 1;  // the same drag at 8 lens samples a sum
  double drag8_ms = NAN, drag8_db = NAN;
  int views = 0;  // views uploaded (all of every light field read: the view widens them)
};

Row measure(const fs::path& scene_file, const std::string& name, int size, int frames) {
  Row row;
  row.figure = name;
  Scene scene = parse_scene(scene_file);
  const int motion = add_view_motion(scene);
  RenderOptions o;
  o.width = o.height = size;
  o.quiet = true;
  o.backend = Backend::Gpu;
  SceneNeeds needs = analyze_scene(scene, o);
  view::widen_to_all_views(needs);  // as lfedit view uploads them once the camera moves
  for (const auto& need : needs.lightfields) row.views += int(need.views.size());
  load_needed_views(needs, true);
  GpuRenderer renderer(scene, needs, o);
  const LightFieldMap open = view::opened(scene, needs);
  const ProjectionView base = projection_view(scene, needs);
  row.samples = needs.lens_samples_per_pixel;
  view::ViewCamera camera;
  camera.reset(base, 0.01, size, size, 4.0);

  // One frame as lfedit view draws it after the camera moved: the motion's uniforms, the
  // analysis of what the scene now reads (the views are all up, so it finds them there), the
  // draw and read-back.
  auto frame = [&](Image* out) {
    const auto t0 = Clock::now();
    set_view_motion(scene, motion, camera.motion());
    const SceneNeeds again = analyze_scene(scene, o, &open);
    (void)again;
    *out = renderer.draw();
    return ms_since(t0);
  };
  Image image;
  renderer.draw();  // warm: the first frame compiles
  std::vector<double> still;
  for (int k = 0; k < frames; ++k) still.push_back(frame(&image));
  row.still_ms = median_of(still);

  // Dragging: the lens as lfedit view draws it then (view::drag_lens_limit of the still
  // frame), and at 8 samples a sum for comparison.
  RenderOptions limited = o;
  limited.lens_limit = 8;
  const long long at_8 = analyze_scene(scene, limited, &open).lens_samples_per_pixel;
  // `lens` 0: as lfedit view does, from the still frame's estimate and then frame by frame
  // toward 50 ms (the frames before it settles, as many again as measured, are not counted).
  auto drag = [&](int lens, double* ms, double* db, long long* samples) {
    const bool adapt = lens == 0;
    int limit = adapt
                    ? (row.samples > 1 ? view::drag_lens_limit(row.still_ms, row.samples, at_8) : 0)
                    : lens;
    std::vector<double> times;
    for (int k = 0; k < (adapt ? 2 * frames : frames) + 1; ++k) {
      renderer.set_lens_limit(limit);
      camera.orbit(k % 2 ? -3.0 : 3.0, k % 3 ? 1.0 : -1.0);
      const double t = frame(&image);
      if (k > 0 && (!adapt || k > frames)) times.push_back(t);  // the first may compile
      if (adapt && limit > 0) limit = view::next_drag_lens_limit(limit, t);
    }
    limited.lens_limit = limit;
    *samples = analyze_scene(scene, limited, &open).lens_samples_per_pixel;
    *ms = median_of(times);
    renderer.set_lens_limit(0);
    Image full;
    frame(&full);
    *db = psnr_srgb(image, full);
  };
  drag(0, &row.drag_ms, &row.drag_db, &row.drag_samples);
  if (row.samples > 1) drag(8, &row.drag8_ms, &row.drag8_db, &row.drag8_samples);
  return row;
}

}  // namespace

int run_bench_view(const std::vector<std::string>& argv) {
  Args args(argv, {"--size", "--frames", "--csv"}, {"--quick", "--quiet"});
  const bool quick = args.flag("--quick");
  int size = quick ? 256 : 512;
  if (auto s = args.value("--size")) size = parse_positive_int(*s, "--size");
  int frames = quick ? 4 : 12;
  if (auto f = args.value("--frames")) frames = parse_positive_int(*f, "--frames");
  const std::string csv = args.value("--csv").value_or("");
  const bool quiet = args.flag("--quiet");

  // The figures' data, in a folder of this run's own.
  const auto stamp = Clock::now().time_since_epoch().count();
  const fs::path tmp = fs::temp_directory_path() / ("lfedit-bench-view-" + std::to_string(stamp));
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } cleanup{tmp};
  figures::FigureRunOptions fo;
  fo.size = 32;  // the figures' own pictures are not what is measured
  const auto made = figures::make_figures(tmp, {"all"}, fo, [](const std::string&) {});

  ProgressStyle style;
  style.quiet = quiet;
  Progress progress("bench view: figures", made.size(), style);
  std::vector<Row> rows;
  for (const auto& m : made) {
    rows.push_back(measure(m.scene, m.figure->name, size, frames));
    progress.advance(1);
  }
  progress.finish();

  std::ostringstream t;
  t << "lfedit bench view: " << size << "x" << size << ", GPU, median of " << frames
    << " frames; drag: the camera moved every frame, sums at the lens samples lfedit view draws "
       "then (as many as fit 50 ms, 1 to 8 a sum); dB: sRGB PSNR against every sample\n";
  t << "figure  samples  views  still ms | drag: samples    ms      dB  < 50 ms | at 8 a sum: "
       "samples    ms      dB\n";
  for (const Row& r : rows) {
    char line[240];
    std::snprintf(line, sizeof line, "%-7s %7lld %6d %9s | %13lld %5s %7s  %-7s | %19s %5s %7s\n",
                  r.figure.c_str(), r.samples, r.views, cell(r.still_ms, 1).c_str(), r.drag_samples,
                  cell(r.drag_ms, 1).c_str(), cell(r.drag_db, 1).c_str(),
                  r.drag_ms < 50.0 ? "yes" : "no",
                  r.samples > 1 ? std::to_string(r.drag8_samples).c_str() : "-",
                  cell(r.drag8_ms, 1).c_str(), cell(r.drag8_db, 1).c_str());
    t << line;
  }
  std::fputs(t.str().c_str(), stdout);
  if (!csv.empty()) {
    std::ostringstream c;
    c << "figure,lens_samples,views,still_ms,drag_samples,drag_ms,drag_psnr_db,drag8_samples,"
         "drag8_ms,drag8_psnr_db\n";
    for (const Row& r : rows)
      c << r.figure << "," << r.samples << "," << r.views << "," << cell(r.still_ms, 3) << ","
        << r.drag_samples << "," << cell(r.drag_ms, 3) << "," << cell(r.drag_db, 2) << ","
        << r.drag8_samples << "," << cell(r.drag8_ms, 3) << "," << cell(r.drag8_db, 2) << "\n";
    write_file_atomic(csv, c.str());
  }
  return 0;
}

}  // namespace lf
