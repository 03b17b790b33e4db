// `lfedit bench render`: rendering time against error, for both backends side by side.
//
// For each light field size (the default 17x17 views of 512x512, and the paper's 12x5x512²,
// 16x16x256², 32x32x256²) a synthetic capture of textured, soft-edged spheres and cards with
// exact ground truth. Rows: a pinhole view at a camera and one at the midpoint of the four
// cameras around the centre (error: PSNR against the exact radiance of the same rays, what
// interpolation and 8-bit storage cost), disk-aperture refocusing with 16, 64 and 289 samples
// (error: PSNR against a 1024-sample render of the same aperture, what too few samples cost),
// and refocusing through every camera on the same focus plane (error: PSNR against the exact
// radiance of the same rays, averaged over the cameras; rays that miss the ST rectangle count as
// transparent, as the renderers read them). Each row is timed on the CPU and the GPU in the same
// run, and their ratio printed; beside it (bench_taps.cpp) the texture taps a pixel needs, the
// tap limit (a GL program doing only those taps, on the same device, texture and target, timed
// as the renderer's draw is) and the OpenCV shift-and-sum of the same refocus (warpAffine or
// warpPerspective per lens sample and camera), with the PSNR of its image against lfedit's. A
// last table times the CPU peer on real data: an OpenCV warpAffine shift-and-sum of the 81 HCI
// cotton views, beside lfedit's 81-camera refocus of the same scene, with the PSNR of the one
// against the other and the tap limit of its 81 taps. Every timing is the median of several
// frames after a warm-up one; temporary files go to a folder of the process's own.
#include "bench.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "args.hpp"
#include "field_program.hpp"
#include "ingest_commands.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/pack.hpp"
#include "lf/readers.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "parallel.hpp"
#include "render_commands.hpp"

namespace lf {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fmt(double v, int precision) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "inf";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

namespace {

using Clock = std::chrono::steady_clock;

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

// Times a scene on one backend: the median of `repeats` frames after a warm-up frame, on either
// backend. Start-up (context, upload, compile; the views' decoding) is not in the figure.
struct Timed {
  double ms = 0.0;
  Image image;
  RenderStats stats;
};

Timed time_scene(const std::string& text, const LightFieldMap& lfs, RenderOptions ro, int repeats) {
  Timed t;
  Scene scene = parse_scene_text(text, "/lfedit-bench/bench.lfs");
  SceneNeeds needs = analyze_scene(scene, ro, &lfs);
  load_needed_views(needs, true);
  std::vector<double> ms;
  if (ro.backend == Backend::Cpu) {
    t.image = render_cpu(scene, needs, ro);  // warm-up: caches, page faults, thread start
    for (int k = 0; k < repeats; ++k) {
      RenderStats st;
      t.image = render_cpu(scene, needs, ro, &st);
      ms.push_back(st.seconds * 1000.0);
    }
  } else {
    GpuRenderer gpu(scene, needs, ro, &t.stats);
    t.image = gpu.draw(&t.stats);  // warm-up
    t.stats.draw_ms.clear();
    for (int k = 0; k < repeats; ++k) gpu.draw(&t.stats);
    ms = t.stats.draw_ms;
  }
  t.ms = median(ms);
  return t;
}

struct Row {
  std::string lf, name;
  int samples = 0;
  int taps = 0;  // texture taps per pixel the row needs (camera taps of non-zero weight)
  double cpu_ms = NAN, gpu_ms = NAN, cpu_psnr = NAN, gpu_psnr = NAN;
  double limit_ms = NAN;              // the tap limit (GPU)
  double cv_ms = NAN, cv_psnr = NAN;  // the OpenCV shift-and-sum, against lfedit's image
  std::string against;
};

// A field of the CSV file, quoted where it holds a comma or a quote.
std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

struct LfSize {
  int rows, cols, res;
};

// The benchmark rows of one light field size.
void bench_lightfield(const LfSize& size, const BenchOptions& options, int out_size,
                      std::vector<Row>& rows, std::string* startup) {
  CaptureOptions cap;
  cap.rows = size.rows;
  cap.cols = size.cols;
  // A 16 cm wide array whatever the grid, the same spacing both ways.
  cap.spacing = 0.16 / std::max(1, std::max(size.rows, size.cols) - 1);
  cap.st_depth = 1.0;
  cap.st_half_width = cap.st_half_height = 0.5;
  cap.width = cap.height = size.res;
  cap.source = "synthetic:bench";
  SynthScene truth = bench_scene();
  Capture capture = render_capture(truth, cap);
  auto lf = LightField::from_views(capture.info, capture.views);
  capture.views.clear();
  const std::string name = std::to_string(size.rows) + "x" + std::to_string(size.cols) + "x" +
                           std::to_string(size.res) + "²";
  const std::filesystem::path lf_path = "/lfedit-bench/bench.lf";
  LightFieldMap lfs{{lf_path, lf}};
  const std::string decl = "lightfield L = load(\"" + lf_path.string() + "\")\n";

  RenderOptions ro;
  ro.width = ro.height = out_size;
  ro.quiet = true;
  auto run = [&](const std::string& text, Backend b, int repeats) {
    RenderOptions o = ro;
    o.backend = b;
    return time_scene(text, lfs, o, repeats);
  };
  const bool cpu = options.backend != "gpu", gpu = options.backend != "cpu";

  // Beside lfedit, per row: the tap limit on the GPU and the OpenCV shift-and-sum, whose image
  // is compared with lfedit's (the GPU's; the CPU's with --backend cpu).
  ShiftAndSum shift_and_sum(lf);
  auto peers = [&](Row& row, const std::string& text, const Image& lfedit_image, int repeats) {
    const ShiftSumPlan plan = plan_shift_and_sum(text, lfs, out_size, out_size);
    row.taps = int(plan.taps.size());
    if (gpu) row.limit_ms = tap_limit_ms(plan, ro.max_layers, repeats);
    Image cv_image;
    row.cv_ms = shift_and_sum.time(plan, row.taps <= 100 ? 3 : 1, &cv_image);
    row.cv_psnr = psnr_srgb(cv_image, lfedit_image);
  };
  // One row timed on both backends against `reference`, then its peers.
  auto measure = [&](Row row, const std::string& text, const Image& reference, int cpu_repeats,
                     int gpu_repeats, const char* startup_note) {
    Image lfedit_image;
    if (cpu) {
      Timed t = run(text, Backend::Cpu, cpu_repeats);
      row.cpu_ms = t.ms;
      row.cpu_psnr = psnr_srgb(t.image, reference);
      lfedit_image = std::move(t.image);
    }
    if (gpu) {
      Timed t = run(text, Backend::Gpu, gpu_repeats);
      row.gpu_ms = t.ms;
      row.gpu_psnr = psnr_srgb(t.image, reference);
      lfedit_image = std::move(t.image);
      if (startup_note) {
        std::ostringstream st;
        st << name << ": context " << fmt(t.stats.context_ms, 1) << " ms, upload "
           << fmt(t.stats.upload_ms, 1) << " ms, compile " << fmt(t.stats.compile_ms, 1) << " ms ("
           << startup_note << ")";
        *startup += st.str() + "\n";
      }
    }
    peers(row, text, lfedit_image, gpu_repeats);
    rows.push_back(row);
  };
  // The exact radiance of the rays from `eyes` (their mean) through `screen`; a ray that misses
  // the ST rectangle is not in the light field and counts as transparent, as the renderers read.
  auto exact_image = [&](const std::vector<Vec3>& eyes, const Rect& screen) {
    Image exact(out_size, out_size);
    const PlaneIntersector st(capture.info.st);
    parallel_for(0, size_t(out_size), [&](size_t y) {
      for (int x = 0; x < out_size; ++x) {
        Rgba sum(0.0f);
        for (const Vec3& eye : eyes) {
          const Ray ray = detail::pixel_ray(eye, screen, x, int(y), out_size, out_size);
          const auto hit = st(ray);
          if (hit && inside_unit(hit->a, hit->b)) sum += truth.radiance(ray);
        }
        exact.at(x, int(y)) = sum / float(eyes.size());
      }
    });
    return exact;
  };
  auto pinhole = [&](const Vec3& eye) {
    std::ostringstream s;
    s << std::setprecision(17) << decl << "render project((" << eye.x << ", " << eye.y << ", 0), "
      << plane_text(1.0, 0.5) << ", L)\n";
    return s.str();
  };

  // Pinhole at the centre camera, against the exact radiance.
  {
    const Vec3 eye =
        capture.info.camera_position(capture.info.view_index(size.rows / 2, size.cols / 2));
    Row row{name, "pinhole at a camera", 1};
    row.against = "exact";
    measure(row, pinhole(eye), exact_image({eye}, capture.info.st), 5, 10, "pinhole");
  }
  // Pinhole at the midpoint of the four cameras around the array's centre: four taps a pixel.
  {
    const int r = std::max(0, size.rows / 2 - 1), c = std::max(0, size.cols / 2 - 1);
    const int r1 = std::min(r + 1, size.rows - 1), c1 = std::min(c + 1, size.cols - 1);
    const auto& info = capture.info;
    const Vec3 eye = 0.25 * (info.camera_position(info.view_index(r, c)) +
                             info.camera_position(info.view_index(r, c1)) +
                             info.camera_position(info.view_index(r1, c)) +
                             info.camera_position(info.view_index(r1, c1)));
    Row row{name, "pinhole between cameras", 1};
    row.against = "exact";
    measure(row, pinhole(eye), exact_image({eye}, capture.info.st), 5, 10, nullptr);
  }
  // Refocus on the near sphere through a disk covering most of the array.
  const double focus = 0.8, radius = 0.06;
  auto refocus = [&](int samples) {
    std::ostringstream s;
    s << std::setprecision(17) << decl << "render sum(i in disk(center: (0, 0, 0), right: ("
      << radius << ", 0, 0), up: (0, " << radius << ", 0), samples: " << samples << ")) project(i, "
      << plane_text(focus, 0.5 * focus) << ", L)\n";
    return s.str();
  };
  const int ref_samples = options.quick ? 256 : 1024;
  Image reference = run(refocus(ref_samples), gpu ? Backend::Gpu : Backend::Cpu, 1).image;
  for (int n : {16, 64, 289}) {
    Row row{name, "refocus, disk aperture", n};
    row.against = std::to_string(ref_samples) + " samples";
    measure(row, refocus(n), reference, n <= 16 ? 3 : 1, n <= 64 ? 5 : 3, nullptr);
  }
  // Refocus through every camera on the same focus plane, against the exact radiance of the
  // same rays (the mean over the cameras of each one's exact pinhole image): what interpolation
  // and 8-bit texels cost the synthetic aperture.
  {
    std::ostringstream s;
    s << std::setprecision(17) << decl << "render sum(i in cameras(L)) project(i, "
      << plane_text(focus, 0.5 * focus) << ", L)\n";
    std::vector<Vec3> eyes;
    for (int i = 0; i < capture.info.view_count(); ++i)
      eyes.push_back(capture.info.camera_position(i));
    const Rect screen =
        Rect::from_center(Vec3(0, 0, -focus), Vec3(0.5 * focus, 0, 0), Vec3(0, 0.5 * focus, 0));
    Row row{name, "refocus, every camera", capture.info.view_count()};
    row.against = "exact";
    measure(row, s.str(), exact_image(eyes, screen), 1, 3, nullptr);
  }
}

// The CPU peer: an OpenCV shift-and-sum of the 81 cotton views (float, linear light), next to
// lfedit's 81-camera refocus of the same scene. Both compute the same refocus, so the PSNR of
// one against the other is printed too (colour; the peer has no alpha). Then the tap limit of
// that refocus on the GPU (81 taps a pixel).
std::string bench_opencv_peer(const BenchOptions& options) {
  const std::filesystem::path dir = options.hci;
  if (dir.empty() || !std::filesystem::exists(dir / "parameters.cfg"))
    return "OpenCV peer: skipped (no HCI cotton folder; pass --hci DIR)\n";
  cv::setNumThreads(worker_count());
  std::vector<cv::Mat> views(81);
  parallel_for(0, 81, [&](size_t i) {
    char file[32];
    std::snprintf(file, sizeof file, "input_Cam%03zu.png", i);
    Image im = read_image(dir / file);
    cv::Mat m(im.height, im.width, CV_32FC3);
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const Rgba& p = im.at(x, y);
        m.at<cv::Vec3f>(y, x) = cv::Vec3f(p.r, p.g, p.b);
      }
    views[i] = m;
  });
  const int w = views[0].cols, h = views[0].rows;
  const double d = 0.5;
  auto opencv_refocus = [&] {
    cv::Mat acc = cv::Mat::zeros(h, w, CV_32FC3), shifted;
    for (int row = 0; row < 9; ++row)
      for (int col = 0; col < 9; ++col) {
        cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -d * (col - 4), 0, 1, -d * (row - 4));
        cv::warpAffine(views[size_t(row * 9 + col)], shifted, m, views[0].size(),
                       cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
        acc += shifted;
      }
    return cv::Mat(acc / 81.0);
  };
  std::vector<double> ms;
  cv::Mat peer = opencv_refocus();  // warm-up
  for (int k = 0; k < (options.quick ? 3 : 7); ++k) {
    auto t0 = Clock::now();
    peer = opencv_refocus();
    ms.push_back(seconds_since(t0) * 1000.0);
  }
  double cv_ms = median(ms);
  Image peer_image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec3f& p = peer.at<cv::Vec3f>(y, x);
      peer_image.at(x, y) = Rgba(p[0], p[1], p[2], 1.0f);
    }

  // lfedit: the cotton light field ingested to a scratch folder, the README's example 2.
  const TempDir scratch("bench-cotton");
  const std::filesystem::path tmp = scratch.path() / "cotton.lf";
  IngestOptions io;
  io.quiet = true;
  ingest_hci(dir, tmp, io);
  std::ostringstream text;
  const double z = 4.25 / (1.0 + d / 8.605);
  text << std::setprecision(17) << "lightfield cotton = load(\"" << tmp.string() << "\")\n"
       << "render sum(i in cameras(cotton)) project(i, plane(center: (0,0,-" << z << "), right: ("
       << 0.175 * z << ",0,0), up: (0," << 0.175 * z << ",0)), cotton)\n";
  LightFieldMap none;
  RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.quiet = true;
  std::ostringstream s;
  s << "\nThe CPU peer: OpenCV warpAffine shift-and-sum of the 81 cotton views (" << w << "x" << h
    << ", float, " << worker_count() << " threads), disparity " << d << "\n";
  s << "  OpenCV shift-and-sum      " << fmt(cv_ms, 1) << " ms\n";
  double gpu_ms = NAN;
  for (Backend b : {Backend::Cpu, Backend::Gpu}) {
    if ((b == Backend::Cpu && options.backend == "gpu") ||
        (b == Backend::Gpu && options.backend == "cpu"))
      continue;
    ro.backend = b;
    Timed t = time_scene(text.str(), none, ro, b == Backend::Gpu ? 5 : (options.quick ? 1 : 3));
    s << "  lfedit refocus (" << (b == Backend::Cpu ? "cpu" : "gpu") << ")      " << fmt(t.ms, 1)
      << " ms   OpenCV / lfedit = " << fmt(cv_ms / t.ms, 2) << "   same refocus: PSNR "
      << fmt(psnr_srgb(t.image, peer_image), 2) << " dB\n";
    if (b == Backend::Gpu) gpu_ms = t.ms;
  }
  // The tap limit of the same refocus: a GL program doing only its 81 taps a pixel.
  if (options.backend != "cpu") {
    const ShiftSumPlan plan = plan_shift_and_sum(text.str(), none, w, h);
    const double limit = tap_limit_ms(plan, 0, 5);
    s << "  tap limit (gpu, " << plan.taps.size() << " taps)  " << fmt(limit, 1)
      << " ms   lfedit gpu / limit = " << fmt(gpu_ms / limit, 2) << "\n";
  }
  return s.str();
}

}  // namespace

std::string bench_render(const BenchOptions& options) {
  const int out_size = options.quick ? 128 : 512;
  std::vector<LfSize> sizes = {{17, 17, 512}};
  if (options.quick) sizes = {{9, 9, 128}};
  if (options.paper_sizes && !options.quick) {
    sizes.push_back({12, 5, 512});
    sizes.push_back({16, 16, 256});
    sizes.push_back({32, 32, 256});
  }
  std::vector<Row> rows;
  std::string startup;
  for (const auto& size : sizes) bench_lightfield(size, options, out_size, rows, &startup);

  std::ostringstream t;
  t << "lfedit bench render: " << worker_count() << " CPU threads; output " << out_size << "x"
    << out_size << "; synthetic light fields with 8-bit sRGB texels\n\n";
  t << std::left << std::setw(14) << "light field" << std::setw(26) << "case" << std::right
    << std::setw(8) << "samples" << std::setw(6) << "taps" << std::setw(10) << "cpu ms"
    << std::setw(10) << "gpu ms" << std::setw(9) << "cpu/gpu" << std::setw(10) << "limit ms"
    << std::setw(10) << "gpu/limit" << std::setw(11) << "opencv ms" << std::setw(11) << "opencv/gpu"
    << std::setw(8) << "cpu dB" << std::setw(8) << "gpu dB" << std::setw(8) << "cv dB"
    << "  against\n";
  std::ostringstream csv;
  csv << "lightfield,case,samples,taps,cpu_ms,gpu_ms,cpu_over_gpu,limit_ms,gpu_over_limit,"
         "opencv_ms,opencv_over_gpu,cpu_psnr_db,gpu_psnr_db,opencv_psnr_db,against\n";
  for (const auto& r : rows) {
    const double ratio = r.cpu_ms / r.gpu_ms, over_limit = r.gpu_ms / r.limit_ms;
    // OpenCV against the backend its image was compared with: the GPU, else the CPU.
    const double cv_ratio = r.cv_ms / (std::isnan(r.gpu_ms) ? r.cpu_ms : r.gpu_ms);
    t << std::left << std::setw(14) << r.lf << std::setw(26) << r.name << std::right << std::setw(8)
      << r.samples << std::setw(6) << r.taps << std::setw(10) << fmt(r.cpu_ms, 1) << std::setw(10)
      << fmt(r.gpu_ms, 1) << std::setw(9) << fmt(ratio, 2) << std::setw(10) << fmt(r.limit_ms, 1)
      << std::setw(10) << fmt(over_limit, 2) << std::setw(11) << fmt(r.cv_ms, 1) << std::setw(11)
      << fmt(cv_ratio, 2) << std::setw(8) << fmt(r.cpu_psnr, 2) << std::setw(8)
      << fmt(r.gpu_psnr, 2) << std::setw(8) << fmt(r.cv_psnr, 2) << "  " << r.against << "\n";
    csv << csv_field(r.lf) << "," << csv_field(r.name) << "," << r.samples << "," << r.taps << ","
        << r.cpu_ms << "," << r.gpu_ms << "," << ratio << "," << r.limit_ms << "," << over_limit
        << "," << r.cv_ms << "," << cv_ratio << "," << r.cpu_psnr << "," << r.gpu_psnr << ","
        << r.cv_psnr << "," << csv_field(r.against) << "\n";
  }
  t << "\ntaps: texture taps a pixel needs (a camera per sample on a camera, up to four between "
       "them); limit: a GL program doing only those taps, same device, texture and target; "
       "opencv: warpAffine/warpPerspective shift-and-sum of the same refocus, float, "
    << worker_count() << " threads; cv dB: its PSNR against lfedit's "
    << (options.backend != "cpu" ? "GPU" : "CPU") << " image\n";
  if (!startup.empty()) t << "\nGPU start-up (not in the draw times):\n" << startup;
  // The peer reads the real cotton views: with --quick only when --hci names them.
  if (!options.quick || !options.hci.empty()) t << bench_opencv_peer(options);
  if (!options.csv.empty()) write_file_atomic(options.csv, csv.str());
  if (options.scale && !options.quick) t << bench_scale(options);
  return t.str();
}

namespace {

// What compression adds to a rendered image: the README's example 2 (the 81-camera refocus of
// cotton at disparity 0.5) from each encoder's packed light field, against the unpacked one.
std::string bench_pack_render(const std::filesystem::path& hci) {
  namespace fs = std::filesystem;
  const TempDir scratch("bench-pack-render");
  const fs::path tmp = scratch.path();
  IngestOptions io;
  io.quiet = true;
  ingest_hci(hci, tmp / "unpacked.lf", io);
  const double d = 0.5, z = 4.25 / (1.0 + d / 8.605);
  auto scene_for = [&](const fs::path& lf) {
    std::ostringstream text;
    text << std::setprecision(17) << "lightfield cotton = load(\"" << lf.string() << "\")\n"
         << "render sum(i in cameras(cotton)) project(i, plane(center: (0,0,-" << z << "), right: ("
         << 0.175 * z << ",0,0), up: (0," << 0.175 * z << ",0)), cotton)\n";
    return text.str();
  };
  RenderOptions ro;
  ro.width = ro.height = 512;
  ro.quiet = true;
  ro.backend = Backend::Gpu;
  LightFieldMap none;
  Image reference = time_scene(scene_for(tmp / "unpacked.lf"), none, ro, 1).image;
  std::ostringstream s;
  s << "\nWhat compression adds to a rendered image: example 2 (81-camera refocus of cotton, "
       "disparity 0.5, GPU), packed against unpacked\n";
  for (BlockEncoder e : all_encoders()) {
    const fs::path dir = tmp / (std::string(encoder_name(e)) + ".lf");
    fs::copy(tmp / "unpacked.lf", dir, fs::copy_options::recursive);
    PackOptions po;
    po.format = PackFormat::Bc1;
    po.encoder = e;
    po.quiet = true;
    PackReport report = pack_lightfield(dir, po);
    Timed t = time_scene(scene_for(dir), none, ro, 3);
    s << "  bc1 " << std::left << std::setw(18) << encoder_name(e) << std::right << " texture "
      << fmt(report.rgb_psnr, 2) << " dB, rendered image " << fmt(psnr_srgb(t.image, reference), 2)
      << " dB, " << fmt(t.ms, 1) << " ms/frame\n";
  }
  return s.str();
}

}  // namespace

int run_bench(const std::vector<std::string>& argv) {
  // `lfedit bench pack ...` is the encoders' benchmark (ingest/), followed, when given the HCI
  // scene, by the error packing adds to a rendered image.
  if (!argv.empty() && argv[0] == "pack") {
    std::vector<std::string> rest(argv.begin() + 1, argv.end());
    int rc = run_bench_pack(rest);
    for (size_t k = 0; k + 1 < rest.size(); ++k)
      if (rest[k] == "--hci") std::fputs(bench_pack_render(rest[k + 1]).c_str(), stdout);
    return rc;
  }
  if (!argv.empty() && argv[0] == "lut")
    return run_bench_lut(std::vector<std::string>(argv.begin() + 1, argv.end()));
  Args args(argv, {"--csv", "--backend", "--hci", "--scale-size"},
            {"--quick", "--quiet", "--no-paper-sizes", "--no-scale", "--scale-only"});
  const std::string& what = args.need(0, "what to measure (render, pack or lut)");
  if (what != "render")
    throw Error("bench: unknown benchmark '" + what +
                "'; available: render, pack, lut, calib, matte");
  BenchOptions options;
  options.quick = args.flag("--quick");
  options.csv = args.value("--csv").value_or("");
  options.quiet = args.flag("--quiet");
  options.backend = args.value("--backend").value_or("both");
  if (options.backend != "cpu" && options.backend != "gpu" && options.backend != "both")
    throw Error("--backend: expected cpu, gpu or both, got '" + options.backend + "'");
  options.hci = args.value("--hci").value_or("");
  options.paper_sizes = !args.flag("--no-paper-sizes");
  options.scale = !args.flag("--no-scale");
  if (auto v = args.value("--scale-size"))
    parse_size(*v, "--scale-size", &options.scale_grid, &options.scale_view);
  if (args.flag("--scale-only")) {
    std::fputs(bench_scale(options).c_str(), stdout);
    return 0;
  }
  std::fputs(bench_render(options).c_str(), stdout);
  return 0;
}

}  // namespace lf
