// `lfedit demo OUTDIR`: the whole pipeline on a built-in synthetic capture, so a fresh machine
// can show what lfedit does without any downloaded data. Each stage of the pipeline joins the
// demo as it lands; today: a synthetic camera array's checkerboard and scene shots ->
// calibration (RIG.json) -> ingest rig (undistorted, rectified) -> NAME.lf; a camera array's
// shots of soft-edged spheres in front of a studio wall and of the wall alone -> matting ->
// ingest grid -> spheres.lf with alpha; synthetic light fields -> pack (S3TC into texture.ktx2)
// -> scenes -> composited, refocused and deformed renders (GPU backend by default). It lives with
// the program because it runs every library.
#include "demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include "args.hpp"
#include "calib_commands.hpp"
#include "calib_synth.hpp"
#include "demo_figures.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/pack.hpp"
#include "lf/readers.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "matting_capture.hpp"
#include "matting_commands.hpp"

namespace lf {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fixed2(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

constexpr const char* kDemoUsage =
    "usage: lfedit demo OUTDIR [--size N] [--figure NAME|all] [--backend gpu|cpu] [--cpu]\n"
    "                   [--quiet]\n"
    "  runs the pipeline on built-in synthetic captures: a 3x3 camera array's checkerboard\n"
    "  shots calibrated into rig/RIG.json and its scene shots rectified into rig.lf; a 9x9\n"
    "  array's shots of soft-edged spheres before a studio wall, and of the wall alone, matted\n"
    "  (matting/mattes) and ingested into spheres.lf with alpha; an opaque backdrop light\n"
    "  field; both packed, composited, twisted and refocused; writes the light fields, scenes\n"
    "  and pictures (NxN, default 256) into OUTDIR; then the paper's figures as scenes\n"
    "  (OUTDIR/figures/figN_*.lfs, the data they load in OUTDIR/figures/data, their pictures\n"
    "  at N/2 x N/2).\n"
    "  --figure NAME   only figure NAME: builds the data it loads, writes its scene and renders\n"
    "                  it at NxN (repeatable; all for every figure): fig1a fig1b fig1c fig1d\n"
    "                  fig2 fig4 fig5 fig6 fig7 fig8\n"
    "  --backend cpu   (or --cpu) render with the CPU reference instead of the GPU\n";

// The demo's camera array: 9x9 cameras 2 cm apart looking at an ST plane 1 m away.
CaptureOptions demo_capture(int resolution) {
  CaptureOptions c;
  c.rows = 9;
  c.cols = 9;
  c.spacing = 0.02;
  c.st_depth = 1.0;
  c.st_half_width = 0.5;
  c.st_half_height = 0.5;
  c.width = resolution;
  c.height = resolution;
  return c;
}

// A plane at depth z covering the same field of view as the ST plane (half width z / 2).
std::string focal_plane(const std::string& z) {
  return "plane(center: (0, 0, -" + z + "), right: (0.5 * " + z + ", 0, 0), up: (0, 0.5 * " + z +
         ", 0))";
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  write_file_atomic(file, text);
}

// Places images side by side, for a picture of a sweep.
Image side_by_side(const std::vector<Image>& images) {
  int w = 0, h = 0;
  for (const auto& im : images) {
    w += im.width;
    h = std::max(h, im.height);
  }
  Image out(w, h);
  int x0 = 0;
  for (const auto& im : images) {
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) out.at(x0 + x, y) = im.at(x, y);
    x0 += im.width;
  }
  return out;
}

// 0. The capture side: a synthetic 3x3 camera array (lens distortion, small pose errors) takes
//    checkerboard shots and shots of a photo lying 1.5 m away; `lfedit calib`'s calibration
//    writes rig/RIG.json, `lfedit ingest rig` undistorts and rectifies the scene shots into
//    rig.lf, whose ST plane is the photo's plane.
void calibrate_demo_rig(const std::filesystem::path& dir, bool quiet,
                        const std::function<void(const std::string&)>& say) {
  auto t0 = std::chrono::steady_clock::now();
  synth::SynthRigSpec spec;
  spec.shots = 10;
  spec.spread_x = 0.3;
  spec.spread_y = 0.22;
  spec.scene_noise_sigma = 1.0;
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  const std::filesystem::path rig_dir = dir / "rig";
  synth::write_board_shots(rig, rig_dir / "shots", false);
  synth::write_scene_shots(rig, rig_dir / "images", 1.5);
  say("rig: a synthetic 3x3 camera array took " + std::to_string(spec.shots) +
      " checkerboard shots and one scene shot each (" + fixed2(seconds_since(t0)) + " s)");

  t0 = std::chrono::steady_clock::now();
  RigFrameOptions frame;
  frame.st_depth = 1.5;
  CalibSolveOptions solve;
  const CalibRun run = calibrate_shots(rig_dir / "shots", spec.board, spec.rows, spec.cols, frame,
                                       solve, rig_dir / "RIG.json", quiet);
  say("calib: rig/RIG.json, RMS " + fixed2(run.solution.rms_px, 3) + " px over " +
      std::to_string(run.problem.detections.size()) + " board detections (" +
      fixed2(seconds_since(t0)) + " s)");
  for (const std::string& w : run.warnings) say("warning: " + w);

  t0 = std::chrono::steady_clock::now();
  IngestOptions io;
  io.quiet = true;
  io.force = true;  // the demo re-makes everything in OUTDIR
  const LightFieldInfo info =
      ingest_rig(rig_dir / "RIG.json", rig_dir / "images", dir / "rig.lf", io);
  say("ingest: rig.lf, " + std::to_string(info.rows) + "x" + std::to_string(info.cols) +
      " views of " + std::to_string(info.width) + "x" + std::to_string(info.height) +
      ", undistorted and rectified to the photo's plane (" + fixed2(seconds_since(t0)) + " s)");
}

// 1. The spheres as a user would capture them: the 9x9 array photographs them in front of a
//    studio wall, then the wall alone (camera noise σ = 0.01 on both, 8-bit files);
//    `lfedit matte` pulls each view's matte against its plate (known-background Bayesian
//    matting) and `lfedit ingest grid` makes spheres.lf from the mattes. The spheres' exact
//    light field is the answer: its views are compared with the mattes.
void matte_demo_spheres(const std::filesystem::path& dir, const CaptureOptions& cap, bool quiet,
                        const std::function<void(const std::string&)>& say) {
  auto t0 = std::chrono::steady_clock::now();
  const matting::MattingCapture shots = matting::render_matting_capture(
      synth_spheres(), matting::synth_studio_wall(), cap, 0.01, 2026);
  matting::write_matting_capture(shots, dir / "matting");
  say("capture: the 9x9 array shot the spheres before a studio wall, and the wall alone (" +
      fixed2(seconds_since(t0)) + " s)");

  t0 = std::chrono::steady_clock::now();
  MatteJob job;
  job.image_dirs = {dir / "matting" / "images"};
  job.plate_dirs = {dir / "matting" / "plates"};
  job.out_dir = dir / "matting" / "mattes";
  job.quiet = quiet;
  job.force = true;  // the demo re-makes everything in OUTDIR
  const MatteJobReport report = run_matte_job(job);
  size_t unknown = 0, ill = 0, pixels = 0;
  for (const MatteJobImage& m : report.images) {
    unknown += m.stats.unknown;
    ill += m.stats.ill_conditioned;
    pixels += size_t(m.width) * size_t(m.height);
  }
  // Against the truth: the mattes' alpha and premultiplied colour, over every view.
  double alpha_error = 0.0, psnr = 0.0;
  for (size_t i = 0; i < report.images.size(); ++i) {
    const Image matte = read_image(job.out_dir / report.images[i].name);
    const Image& truth = shots.truth.views[i];
    for (size_t p = 0; p < matte.pixels.size(); ++p)
      alpha_error += std::abs(double(matte.pixels[p].a) - truth.pixels[p].a);
    psnr += psnr_linear(matte, truth) / double(report.images.size());
  }
  say("matte: matting/mattes, " + std::to_string(report.images.size()) + " views, " +
      fixed2(100.0 * double(unknown) / double(pixels), 1) + "% of pixels solved, " +
      std::to_string(ill) + " ill-conditioned; mean |alpha error| " +
      fixed2(alpha_error / double(pixels), 4) + ", " + fixed2(psnr, 1) +
      " dB against the spheres' true views (" + fixed2(seconds_since(t0)) + " s)");

  t0 = std::chrono::steady_clock::now();
  IngestOptions io;
  io.quiet = true;
  io.force = true;
  ingest_grid(dir / "matting" / "capture.json", dir / "spheres.lf", io);
  say("ingest: spheres.lf from the mattes (" + fixed2(seconds_since(t0)) + " s)");
}

}  // namespace

const char* const kDemoUsageText = kDemoUsage;

int run_demo(const std::vector<std::string>& argv) {
  Args args(argv, {"--size", "--backend", "--figure"}, {"--quiet", "--cpu"}, {"--figure"});
  const std::filesystem::path dir = args.need(0, "an output folder (OUTDIR)");
  bool quiet = args.flag("--quiet");
  int size = 256;
  if (auto s = args.value("--size")) {
    // Square pictures: N or NxN.
    int h = 0;
    parse_size(s->find('x') == std::string::npos ? *s + "x" + *s : *s, "--size", &size, &h);
    if (h != size) throw Error("--size: the demo renders square images; got " + *s);
    if (size < 8 || size > 4096) throw Error("--size: expected 8 to 4096 pixels, got " + *s);
  }
  Backend backend = args.flag("--cpu") ? Backend::Cpu : Backend::Gpu;
  if (auto b = args.value("--backend")) {
    if (*b == "cpu") {
      backend = Backend::Cpu;
    } else if (*b != "gpu" || args.flag("--cpu")) {
      throw Error("--backend: expected gpu or cpu" +
                  std::string(args.flag("--cpu") ? " (and not with --cpu)" : "") + ", got " + *b);
    }
  }
  const std::vector<std::string> figure_names = args.values("--figure");
  for (const std::string& n : figure_names) {
    if (n != "all") figures::find_figure(n);  // a wrong name fails before any work
  }
  std::filesystem::create_directories(dir);
  auto say = [&](const char* fmt, auto... a) {
    if (quiet) return;
    std::fprintf(stderr, fmt, a...);
    std::fputc('\n', stderr);
  };
  auto say_line = [&](const std::string& line) { say("%s", line.c_str()); };
  auto t_all = std::chrono::steady_clock::now();
  // The paper's figures: their data, scenes and pictures in OUTDIR/figures.
  auto make_figures = [&](const std::vector<std::string>& names, int figure_size) {
    figures::FigureRunOptions fo;
    fo.size = figure_size;
    fo.backend = backend;
    fo.data.view_size = std::clamp(figure_size / 2, 16, 512);
    figures::make_figures(dir / "figures", names, fo, say_line);
  };
  if (!figure_names.empty()) {
    make_figures(figure_names, size);
    say("demo: figures done in %.1f s; the scenes and pictures are in %s/figures",
        seconds_since(t_all), dir.c_str());
    return 0;
  }

  calibrate_demo_rig(dir, quiet, [&](const std::string& line) { say("%s", line.c_str()); });

  // 1. Capture: the spheres through matting (above), the opaque backdrop straight from the
  //    synthetic scene.
  CaptureOptions cap = demo_capture(size);
  matte_demo_spheres(dir, cap, quiet, [&](const std::string& line) { say("%s", line.c_str()); });
  auto t0 = std::chrono::steady_clock::now();
  cap.source = "synthetic:backdrop";
  Capture backdrop = render_capture(synth_backdrop(), cap);
  write_lightfield(dir / "backdrop.lf", backdrop.info, backdrop.views, quiet);
  say("capture: backdrop.lf, 9x9 views at %dx%d (%.2f s)", size, size, seconds_since(t0));

  // 2. Pack: views tiled and S3TC-compressed into NAME.lf/texture.ktx2 (BC1 for the opaque
  //    backdrop, BC3 for the spheres' alpha); the renders below read the packed textures.
  for (const char* name : {"backdrop.lf", "spheres.lf"}) {
    PackOptions po;
    po.format = PackFormat::Auto;
    po.encoder = BlockEncoder::StbHq;
    po.quiet = true;
    PackReport report = pack_lightfield(dir / name, po);
    say("pack: %s/texture.ktx2: %s", name, report.summary().c_str());
  }

  // 3. Scenes in the compositing language, written beside the light fields so a person can
  //    open, edit and re-render them with `lfedit render`.
  const std::string decls =
      "lightfield backdrop = load(\"backdrop.lf\")\n"
      "lightfield spheres = load(\"spheres.lf\")\n";
  write_text(dir / "composite.lfs",
             "# The spheres composited over the backdrop, seen from the centre camera.\n" + decls +
                 "render project((0, 0, 0), " + focal_plane("1.0") + ", spheres over backdrop)\n");
  write_text(dir / "refocus.lfs",
             "# Synthetic aperture refocusing through all 81 cameras onto the plane z = -depth.\n" +
                 decls + "param depth = 1.0 in [0.3, 10.0]\n" +
                 "plane focal = " + focal_plane("depth") + "\n" +
                 "render sum(i in cameras(backdrop)) project(i, focal, spheres over backdrop)\n");
  write_text(dir / "twist.lfs",
             "# Deformation: the spheres twisted about the vertical axis, over the backdrop.\n" +
                 decls +
                 "param k = 240 in [-720, 720]\n"
                 "warp twisted = twist(axis: (0, 1, 0), origin: (0, 0, -1.05), "
                 "degrees_per_metre: k)\n"
                 "render project((0, 0, 0), " +
                 focal_plane("1.0") + ", warp(spheres, twisted) over backdrop)\n");
  write_text(dir / "aperture.lfs",
             "# A wide disk aperture (64 samples) focused on the near sphere.\n" + decls +
                 "param depth = 0.8 in [0.3, 10.0]\n" +
                 "render sum(i in disk(center: (0, 0, 0), right: (0.08, 0, 0), up: (0, 0.08, 0), "
                 "samples: 64)) project(i, " +
                 focal_plane("depth") + ", spheres over backdrop)\n");

  // The calibrated rig's light field: the photo seen from the centre of the array, and refocused
  // through all nine cameras onto its plane (sharp where the calibration is right).
  const std::string rig_decl = "lightfield rig = load(\"rig.lf\")\n";
  const std::string photo_plane =
      "plane(center: (0, 0, -1.5), right: (0.45, 0, 0), up: (0, 0.45, 0))";
  write_text(dir / "rig_centre.lfs",
             "# The calibrated array's light field from the centre of the array.\n" + rig_decl +
                 "render project((0, 0, 0), " + photo_plane + ", rig)\n");
  write_text(dir / "rig_refocus.lfs",
             "# Refocused through the nine calibrated cameras onto the photo's plane.\n" +
                 rig_decl + "render sum(i in cameras(rig)) project(i, " + photo_plane + ", rig)\n");

  // 4. Render.
  RenderOptions ro;
  ro.width = size;
  ro.height = size;
  ro.quiet = true;
  ro.backend = backend;
  struct Job {
    const char* scene;
    const char* out;
    std::vector<std::string> set;
  };
  std::vector<Job> jobs = {
      {"rig_centre.lfs", "rig_centre.png", {}}, {"rig_refocus.lfs", "rig_refocus.png", {}},
      {"composite.lfs", "composite.png", {}},   {"twist.lfs", "twist.png", {}},
      {"aperture.lfs", "aperture.png", {}},
  };
  for (const auto& job : jobs) {
    t0 = std::chrono::steady_clock::now();
    Image im = render_scene_file(dir / job.scene, ro, job.set);
    write_image(dir / job.out, im);
    say("render: %s -> %s (%.2f s)", job.scene, job.out, seconds_since(t0));
  }
  std::vector<Image> sweep;
  const char* depths[] = {"0.8", "1.3", "2.0"};
  for (const char* z : depths) {
    t0 = std::chrono::steady_clock::now();
    Image im = render_scene_file(dir / "refocus.lfs", ro, {std::string("depth=") + z});
    std::string name = std::string("refocus_") + z + ".png";
    write_image(dir / name, im);
    sweep.push_back(std::move(im));
    say("render: refocus.lfs depth=%s -> %s (%.2f s)", z, name.c_str(), seconds_since(t0));
  }
  write_image(dir / "refocus_sweep.png", side_by_side(sweep));

  // 5. The paper's figures, at half the size so that the demo stays quick.
  make_figures({"all"}, std::max(16, size / 2));
  say("demo: done in %.1f s; open %s/refocus_sweep.png and %s/composite.png", seconds_since(t_all),
      dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace lf
