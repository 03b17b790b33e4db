// A light field on disk goes to the GPU a batch of views at a time (ArrayTexture::upload_streamed):
// the same image as the CPU oracle and as the upload of views loaded beforehand, nothing left
// loaded afterwards; the CPU backend refuses, with the numbers, a render whose views do not fit.
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>

#include "eval_support.hpp"
#include "gpu_texture.hpp"
#include "lf/synthetic.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

// 5x5 views of 24x24 of the soft-edged spheres (alpha), 8-bit, written view by view.
fs::path write_spheres(const fs::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 5;
  c.width = c.height = 24;
  c.spacing = 0.02;
  write_synthetic_capture(dir / "s.lf", synth_spheres(), c, /*opaque=*/false);
  return dir / "s.lf";
}

const char* kRefocus =
    "lightfield S = load(\"s.lf\")\n"
    "render sum(i in disk(center: (0, 0, 0), right: (0.04, 0, 0), up: (0, 0.04, 0), "
    "samples: 16)) project(i, plane(center: (0, 0, -0.8), right: (0.4, 0, 0), up: (0, 0.4, 0)), "
    "S)\n";

struct Rendered {
  Image image;
  RenderStats stats;
  std::string explain;
  int loaded_after = 0;  // views still decoded once the render is done
};

Rendered render_on(const fs::path& scene_file, Backend backend, bool preload, int max_layers = 0) {
  Scene scene = parse_scene(scene_file);
  RenderOptions o;
  o.width = o.height = 24;
  o.quiet = true;
  o.backend = backend;
  o.max_layers = max_layers;
  SceneNeeds needs = analyze_scene(scene, o);
  load_needed_views(needs, true);
  const auto& lf = needs.lightfields[0].lf;
  if (preload) lf->load_views(needs.lightfields[0].views, needs.lightfields[0].channels);
  Rendered r;
  if (backend == Backend::Cpu) {
    r.image = render_cpu(scene, needs, o, &r.stats);
  } else {
    GpuRenderer gpu(scene, needs, o, &r.stats);
    r.image = gpu.draw(&r.stats);
    r.explain = gpu.explain();
  }
  for (int v = 0; v < lf->info().view_count(); ++v) r.loaded_after += lf->view_loaded(v);
  return r;
}

// The explain line "bytes uploaded: ..." (the figure RenderStats and --explain report).
std::string uploaded_line(const std::string& explain) {
  const size_t at = explain.find("bytes uploaded:");
  return at == std::string::npos ? "" : explain.substr(at, explain.find('\n', at) - at);
}

TEST(GpuStreamUpload, BatchByBatchIsTheImageOfTheWholeUpload) {
  const fs::path dir = scratch_dir();
  write_spheres(dir);
  write_file_atomic(dir / "r.lfs", kRefocus);

  const Rendered cpu = render_on(dir / "r.lfs", Backend::Cpu, false);
  const Rendered whole = render_on(dir / "r.lfs", Backend::Gpu, /*preload=*/true);
  EXPECT_GT(whole.loaded_after, 0);  // loaded by the caller: the upload leaves them
  for (int max_layers : {0, 3}) {    // one view per layer; tiled with gutters
    // 24x24 views cost 24x24x(4 + 16 + 8) bytes in flight (15.75 KiB; 20.4 KiB with the tiles'
    // gutters; the 8 are the 16-bit copy a software rasterizer gets): a quarter of 256 KiB holds
    // four views a batch (three when tiled). The texture itself (on llvmpipe in host memory, 16
    // bits a channel, checked too) and one batch fit in the 256 KiB.
    {
      auto lf = LightField::open(dir / "s.lf");
      const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "256K");
      std::vector<int> all(size_t(lf->info().view_count()));
      for (int v = 0; v < lf->info().view_count(); ++v) all[size_t(v)] = v;
      TextureLayout layout = gpu::plan_layout("s", 24, 24, 25, all, max_layers ? 3 : 2048, 16384);
      const gpu::UploadBatches plan = gpu::plan_upload_batches(*lf, layout);
      EXPECT_EQ(plan.views, 25);
      EXPECT_GE(plan.batches.size(), 7u) << "max_layers " << max_layers;
      for (const auto& b : plan.batches) EXPECT_LE(b.size(), 4u);
    }
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "256K");
    const Rendered streamed = render_on(dir / "r.lfs", Backend::Gpu, false, max_layers);
    EXPECT_EQ(streamed.loaded_after, 0) << "every view decoded for the upload is dropped again";
    EXPECT_GE(psnr_rgba(streamed.image, cpu.image), 45.0) << "max_layers " << max_layers;
    if (max_layers == 0) {
      EXPECT_EQ(max_abs_diff(streamed.image, whole.image), 0.0f);
      EXPECT_EQ(uploaded_line(streamed.explain), uploaded_line(whole.explain));
      EXPECT_NE(uploaded_line(streamed.explain), "");
    }
  }
}

TEST(GpuStreamUpload, CpuBackendRefusesWhatDoesNotFitAndSaysWhatToDo) {
  const fs::path dir = scratch_dir();
  write_spheres(dir);
  write_file_atomic(dir / "r.lfs", kRefocus);
  Scene scene = parse_scene(dir / "r.lfs");
  RenderOptions o;
  o.width = o.height = 24;
  o.quiet = true;
  o.backend = Backend::Cpu;
  SceneNeeds needs = analyze_scene(scene, o);
  const size_t views = needs.lightfields[0].views.size();
  ASSERT_GT(views, 4u);
  const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "64K");
  const std::string e = error_of([&] { load_needed_views(needs, true); });
  EXPECT_EQ(e.rfind("render --backend cpu: needs ", 0), 0u) << e;
  EXPECT_NE(e.find(std::to_string(views) + " decoded views of 24x24, all in memory at once"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("64.0 KiB is available (LFEDIT_MEMORY_LIMIT)"), std::string::npos) << e;
  EXPECT_NE(e.find("use --backend gpu"), std::string::npos) << e;
  for (int v = 0; v < needs.lightfields[0].lf->info().view_count(); ++v)
    EXPECT_FALSE(needs.lightfields[0].lf->view_loaded(v)) << "nothing decoded before refusing";
  // The GPU backend renders it in less: a view or two at a time, and the texture.
  const ScopedEnv gpu_limit("LFEDIT_MEMORY_LIMIT", "256K");
  o.backend = Backend::Gpu;
  SceneNeeds gpu_needs = analyze_scene(scene, o);
  load_needed_views(gpu_needs, true);
  {
    GpuRenderer gpu(scene, gpu_needs, o);
    EXPECT_TRUE(all_finite(gpu.draw()));
  }
  // On a software rasterizer the texture is host memory too: a budget that holds a view but not
  // the texture is refused with the numbers before the texture is made.
  if (gpu_description().find("software rasterizer") != std::string::npos) {
    const ScopedEnv small("LFEDIT_MEMORY_LIMIT", "40K");
    SceneNeeds small_needs = analyze_scene(scene, o);
    load_needed_views(small_needs, true);
    const std::string e2 = error_of([&] { GpuRenderer refused(scene, small_needs, o); });
    EXPECT_NE(e2.find("in host memory (the GPU is a software rasterizer"), std::string::npos) << e2;
    EXPECT_NE(e2.find("40.0 KiB is available (LFEDIT_MEMORY_LIMIT)"), std::string::npos) << e2;
  }
}

}  // namespace
}  // namespace lf::test
