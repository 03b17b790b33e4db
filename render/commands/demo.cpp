// `lfedit demo OUTDIR`: the whole pipeline on a built-in synthetic capture, so a fresh machine
// can show what lfedit does without any downloaded data. Each stage of the pipeline joins the
// demo as it lands; today: synthetic capture -> NAME.lf -> pack (S3TC into texture.ktx2) ->
// scenes -> composited, refocused and deformed renders (GPU backend by default).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "args.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/pack.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "render_commands.hpp"

namespace lf {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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

}  // namespace

int run_demo(const std::vector<std::string>& argv) {
  Args args(argv, {"--size"}, {"--quiet"});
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
  std::filesystem::create_directories(dir);
  auto say = [&](const char* fmt, auto... a) {
    if (quiet) return;
    std::fprintf(stderr, fmt, a...);
    std::fputc('\n', stderr);
  };
  auto t_all = std::chrono::steady_clock::now();

  // 1. Capture: two synthetic light fields, an opaque backdrop and soft-edged spheres with alpha.
  auto t0 = std::chrono::steady_clock::now();
  CaptureOptions cap = demo_capture(size);
  cap.source = "synthetic:backdrop";
  Capture backdrop = render_capture(synth_backdrop(), cap);
  write_lightfield(dir / "backdrop.lf", backdrop.info, backdrop.views, quiet);
  cap.source = "synthetic:spheres";
  Capture spheres = render_capture(synth_spheres(), cap);
  write_lightfield(dir / "spheres.lf", spheres.info, spheres.views, quiet);
  say("capture: 2 synthetic light fields of 9x9 views at %dx%d (%.2f s)", size, size,
      seconds_since(t0));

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

  // 4. Render.
  RenderOptions ro;
  ro.width = size;
  ro.height = size;
  ro.quiet = true;
  struct Job {
    const char* scene;
    const char* out;
    std::vector<std::string> set;
  };
  std::vector<Job> jobs = {
      {"composite.lfs", "composite.png", {}},
      {"twist.lfs", "twist.png", {}},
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
  say("demo: done in %.1f s; open %s/refocus_sweep.png and %s/composite.png", seconds_since(t_all),
      dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace lf
