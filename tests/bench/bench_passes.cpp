// What drawing a frame in bounded passes costs (README, Measured figures): each pair of
// renderers draws the same scene on the same device in the same run, frames alternating, and
// the median frame times are compared.
//   - a program calling a GLSL function, in its default passes (256 x 256 pixels each) against
//     one pass (max_glsl_pixels_per_pass beyond the frame), at 512² and 1024²;
//   - the direct path's 289-tap refocus (three programs of at most 128 taps, three draws) under
//     a deadline (finished draw by draw) against no deadline (one read-back waits for all).
// Usage: bench_passes [FRAMES]   (default 9 frames each, after a warm-up frame)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "lf/render.hpp"
#include "lf/synthetic.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Pair {
  double a_ms = 0.0, b_ms = 0.0;          // median wall time of a frame
  double a_cpu_ms = 0.0, b_cpu_ms = 0.0;  // median process CPU time (llvmpipe's threads too)
  int a_passes = 0, b_passes = 0;
};

double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// Draws `frames` frames of each renderer, alternating, after a warm-up frame each.
Pair compare(const lf::Scene& scene, const lf::LightFieldMap& lfs, const lf::RenderOptions& a,
             const lf::RenderOptions& b, int frames) {
  lf::SceneNeeds na = lf::analyze_scene(scene, a, &lfs), nb = lf::analyze_scene(scene, b, &lfs);
  lf::load_needed_views(na, true);
  lf::load_needed_views(nb, true);
  lf::GpuRenderer ra(scene, na, a), rb(scene, nb, b);
  lf::RenderStats sa, sb;
  ra.draw(&sa);
  rb.draw(&sb);
  sa.draw_ms.clear();
  sb.draw_ms.clear();
  std::vector<double> ca, cb;
  for (int k = 0; k < frames; ++k) {
    double t0 = cpu_ms();
    ra.draw(&sa);
    ca.push_back(cpu_ms() - t0);
    t0 = cpu_ms();
    rb.draw(&sb);
    cb.push_back(cpu_ms() - t0);
  }
  return {median(sa.draw_ms), median(sb.draw_ms), median(ca), median(cb), sa.passes, sb.passes};
}

std::shared_ptr<lf::LightField> capture(int grid, int res) {
  lf::CaptureOptions c;
  c.rows = c.cols = grid;
  c.width = c.height = res;
  c.spacing = 0.02;
  c.color_space = lf::ColorSpace::Srgb;
  lf::Capture cap = lf::render_capture(lf::synth_spheres(), c);
  return lf::LightField::from_views(cap.info, cap.views);
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  std::printf("%s\n", lf::gpu_description().c_str());
  const std::string decl =
      "lightfield S = load(\"/mem/s.lf\")\n"
      "plane st = plane(center: (0, 0, -0.9), right: (0.45, 0, 0), up: (0, 0.45, 0))\n";
  std::printf(
      "| case | passes | ms | CPU ms | passes | ms | CPU ms | ratio | CPU ratio |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");

  {
    // A GLSL tint over a 25-camera refocus: the general program, 26 taps a pixel and the body.
    lf::LightFieldMap lfs = {{"/mem/s.lf", capture(5, 256)}};
    const lf::Scene scene = lf::parse_scene_text(
        decl +
            "glsl apply tint(vec4 a, vec4 b) { return vec4(a.rgb * (0.8 + 0.2 * b.a), a.a); }\n"
            "render apply(tint, sum(i in cameras(S)) project(i, st, S), project(S))\n",
        "/mem/glsl.lfs");
    for (int size : {512, 1024}) {
      lf::RenderOptions def;
      def.width = def.height = size;
      def.quiet = true;
      def.timeout_seconds = 600;  // as lfedit render runs it
      lf::RenderOptions one = def;
      one.max_glsl_pixels_per_pass = 1LL << 40;
      const Pair p = compare(scene, lfs, def, one, frames);
      std::printf(
          "| GLSL body, 25-camera refocus, %d² (default against one pass) | %d | %.1f | "
          "%.1f | %d | %.1f | %.1f | %.3f | %.3f |\n",
          size, p.a_passes, p.a_ms, p.a_cpu_ms, p.b_passes, p.b_ms, p.b_cpu_ms, p.a_ms / p.b_ms,
          p.a_cpu_ms / p.b_cpu_ms);
      if (size == 512) {
        // The noise floor: one pass against one pass, the same way.
        const Pair c = compare(scene, lfs, one, one, frames);
        std::printf(
            "| control: one pass against one pass, %d² | %d | %.1f | %.1f | %d | %.1f | "
            "%.1f | %.3f | %.3f |\n",
            size, c.a_passes, c.a_ms, c.a_cpu_ms, c.b_passes, c.b_ms, c.b_cpu_ms, c.a_ms / c.b_ms,
            c.a_cpu_ms / c.b_cpu_ms);
      }
    }
  }
  {
    // The direct path, 289 cameras: three programs of at most 128 taps.
    lf::LightFieldMap lfs = {{"/mem/s.lf", capture(17, 256)}};
    const lf::Scene scene = lf::parse_scene_text(
        decl + "render sum(i in cameras(S)) project(i, st, S)\n", "/mem/direct.lfs");
    lf::RenderOptions timed;
    timed.width = timed.height = 512;
    timed.quiet = true;
    timed.timeout_seconds = 600;
    lf::RenderOptions none = timed;
    none.timeout_seconds = 0;
    const Pair p = compare(scene, lfs, timed, none, frames);
    std::printf(
        "| direct path, 289 taps, 512² (timeout 600 s against none) | %d | %.1f | %.1f | "
        "%d | %.1f | %.1f | %.3f | %.3f |\n",
        p.a_passes, p.a_ms, p.a_cpu_ms, p.b_passes, p.b_ms, p.b_cpu_ms, p.a_ms / p.b_ms,
        p.a_cpu_ms / p.b_cpu_ms);
  }
  return 0;
}
