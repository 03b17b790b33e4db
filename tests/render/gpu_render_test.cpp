// The GPU backend against the CPU reference evaluator, scene by scene, on whatever GPU EGL
// offers (llvmpipe in CI).
#include <gtest/gtest.h>

#include "eval_support.hpp"
#include "glsl_check.hpp"
#include "glsl_gen.hpp"

namespace lf::test {
namespace {

// The same capture stored as 8-bit sRGB (as real light fields are) and as float.
std::shared_ptr<LightField> srgb_lightfield(const SynthScene& scene, int grid, int res) {
  CaptureOptions c;
  c.rows = c.cols = grid;
  c.width = c.height = res;
  c.spacing = 0.02;
  c.color_space = ColorSpace::Srgb;
  Capture cap = render_capture(scene, c);
  return LightField::from_views(cap.info, cap.views);
}

TEST(Comparisons, PsnrRgbaSeesAnAlphaOnlyDifference) {
  // The backends are compared with psnr_rgba: a wrong alpha with the right colour must fail
  // the comparison as a wrong colour does.
  Image a(8, 8, Rgba(0.2f, 0.3f, 0.4f, 1.0f)), b = a;
  for (auto& p : b.pixels) p.a = 0.9f;
  EXPECT_EQ(psnr_srgb(a, b), INFINITY);
  EXPECT_NEAR(psnr_alpha(a, b), 20.0, 1e-4);
  EXPECT_NEAR(psnr_rgba(a, b), 20.0, 1e-4);
  EXPECT_EQ(psnr_rgba(a, a), INFINITY);
  b = a;
  b.at(3, 3).r = 0.5f;
  EXPECT_EQ(psnr_rgba(a, b), psnr_srgb(a, b));
  EXPECT_EQ(psnr_rgba(a, Image(4, 8)), -INFINITY);  // sizes differ
}

class GpuVsCpu : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthScene both = synth_backdrop();
    both.spheres = synth_spheres().spheres;
    lfs_ = new LightFieldMap{
        {"/mem/s.lf", srgb_lightfield(synth_spheres(), 5, 32)},
        {"/mem/w.lf", srgb_lightfield(synth_backdrop(), 5, 32)},
        {"/mem/f.lf", synthetic_lightfield(both, 3, 32)},  // float storage
    };
  }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;

  void expect_same(const std::string& render_line, double min_psnr = 45.0) {
    const std::string text =
        "lightfield S = load(\"/mem/s.lf\")\nlightfield W = load(\"/mem/w.lf\")\n"
        "lightfield F = load(\"/mem/f.lf\")\nparam z = 0.9 in [0.1, 10]\n"
        "plane st = plane(center: (0, 0, -1), right: (0.5, 0, 0), up: (0, 0.5, 0))\n"
        "plane focal = plane(center: (0, 0, -z), right: (0.5 * z, 0, 0), up: (0, 0.5 * z, 0))\n"
        "render " +
        render_line + "\n";
    Image cpu = render_backend(text, *lfs_, Backend::Cpu);
    Image gpu = render_backend(text, *lfs_, Backend::Gpu);
    EXPECT_GE(psnr_rgba(gpu, cpu), min_psnr) << render_line;
  }
};
LightFieldMap* GpuVsCpu::lfs_ = nullptr;

TEST_F(GpuVsCpu, PinholesAtAndBetweenCameras) {
  expect_same("project((0, 0, 0), st, S)");
  expect_same("project((0.01, 0.013, 0), st, W)");
  expect_same("project((0.005, -0.01, 0.3), focal, F)");
  expect_same("project(S)");
}

TEST_F(GpuVsCpu, AllPorterDuffOperatorsAndComposite) {
  for (const char* op : {"over", "in", "out", "atop", "xor", "+"})
    expect_same(std::string("project((0.01, 0, 0), st, S ") + op + " W)");
  for (const char* f : {"clear(S, W)", "copy(S)", "dest(W)", "dest_over(S, W)", "dest_in(S, W)",
                        "dest_out(S, W)", "dest_atop(S, W)"})
    expect_same(std::string("project((0.01, 0, 0), st, ") + f + ")");
  expect_same("project((0, 0, 0), st, composite(alpha, 1-alpha, S, W))");
  expect_same("project((0, 0, 0), st, S) over project((0.02, 0, 0), st, W)");
}

TEST_F(GpuVsCpu, MultiplyAndApply) {
  expect_same("project((0, 0, 0), st, S * W)");
  for (const char* f : {"multiply", "screen", "add", "min", "max"})
    expect_same(std::string("project((0.01, 0.01, 0), st, apply(") + f + ", S, W))");
}

TEST_F(GpuVsCpu, InstancesAndWarps) {
  expect_same(
      "project((0, 0, 0), st, (S at translate(0.05, 0, 0) * rotate(axis: (0, 1, 0), degrees: 10)) "
      "over W)");
  expect_same("project((0, 0, 0), st, warp(S, transform(translate(0.01, 0.02, 0))))");
  expect_same(
      "project((0, 0, 0), st, warp(S, twist(axis: (0, 1, 0), origin: (0, 0, -1), "
      "degrees_per_metre: 120)) over W)");
  expect_same(
      "project((0, 0, 0), st, warp(S at scale(1.1), blend(transform(translate(0.01, 0, 0)), "
      "twist(axis: (0, 1, 0), origin: (0, 0, -1), degrees_per_metre: 60), w1: (-0.2, 0, -1), "
      "w2: (0.2, 0, -1))))");
}

TEST_F(GpuVsCpu, LensesAndRefocus) {
  expect_same("sum(i in cameras(S)) project(i, focal, S over W)");
  expect_same(
      "sum(i in disk(center: (0, 0, 0), right: (0.03, 0, 0), up: (0, 0.03, 0), samples: 24)) "
      "project(i, focal, F)");
  expect_same("sum(i in points((0.01, 0, 0), (-0.02, 0.01, 0), (0, 0, 0.2))) project(i, focal, S)");
  expect_same(
      "sum(i in cameras(S)) sum(j in points((0, 0, 0), (0.01, 0, 0))) project(i + j, focal, W)");
}

TEST_F(GpuVsCpu, StabilityScenes) {
  // Rays parallel to the planes, an eye on the ST plane, focal planes at 1 micron and 1000 km.
  expect_same(
      "project((0, 0, -0.5), plane(center: (1, 0, -0.5), right: (0, 0.5, 0), up: (0, 0, 0.5)), S)");
  expect_same(
      "project((0, 0, -1), plane(center: (0, 0, -2), right: (0.5, 0, 0), up: (0, 0.5, 0)), W)");
  expect_same(
      "sum(i in cameras(S)) project(i, plane(center: (0, 0, -1e-6), right: (5e-7, 0, 0), up: (0, "
      "5e-7, 0)), S)");
  expect_same(
      "sum(i in cameras(S)) project(i, plane(center: (0, 0, -1e6), right: (5e5, 0, 0), up: (0, "
      "5e5, 0)), W)");
}

TEST(GpuBackend, OneByOneOneByNAndOnePixelGrids) {
  LightFieldMap lfs = {
      {"/mem/one.lf",
       make_lightfield(1, 1, 4, 4,
                       [](int, int x, int y) { return Rgba(0.1f * x, 0.2f * y, 0.3f, 1.0f); })},
      {"/mem/row.lf",
       make_lightfield(1, 3, 4, 4,
                       [](int v, int x, int) { return Rgba(0.25f * v, 0.1f * x, 0.0f, 1.0f); })},
      {"/mem/dot.lf", make_lightfield(2, 2, 1, 1, [](int v, int, int) {
         return Rgba(0.2f * v, 0.5f, 0.1f, 1.0f);
       })}};
  for (const char* name : {"one", "row", "dot"})
    for (const char* eye :
         {"(0, 0, 0)", "(0.01, 0, 0)", "(-0.01, 0.01, 0)", "(0.003, 0.002, 0.4)"}) {
      const std::string text =
          std::string("lightfield L = load(\"/mem/") + name + ".lf\")\nrender project(" + eye +
          ", plane(center: (0, 0, -1), right: (0.5, 0, 0), up: (0, 0.5, 0)), L)\n";
      EXPECT_GE(psnr_rgba(render_backend(text, lfs, Backend::Gpu, 8),
                          render_backend(text, lfs, Backend::Cpu, 8)),
                45.0)
          << name << " " << eye;
    }
}

TEST(GpuBackend, GlslBodiesMatchTheBuiltinsTheyRewrite) {
  LightFieldMap lfs = {{"/mem/s.lf", srgb_lightfield(synth_spheres(), 3, 16)},
                       {"/mem/w.lf", srgb_lightfield(synth_backdrop(), 3, 16)}};
  const std::string decls =
      "lightfield S = load(\"/mem/s.lf\")\nlightfield W = load(\"/mem/w.lf\")\n"
      "glsl apply screen2(vec4 a, vec4 b) { return a + b - a * b; }\n"
      "glsl warp shift(Ray r) { r.origin.x += 0.01; return r; }\n"
      "glsl blend half(vec4 c) { return 0.5; }\n";
  auto both = [&](const std::string& gpu_expr, const std::string& cpu_expr) {
    Image g =
        render_backend(decls +
                           "render project((0, 0, 0), plane(center: (0,0,-1), right: (0.5,0,0), "
                           "up: (0,0.5,0)), " +
                           gpu_expr + ")\n",
                       lfs, Backend::Gpu, 16);
    Image c =
        render_backend(decls +
                           "render project((0, 0, 0), plane(center: (0,0,-1), right: (0.5,0,0), "
                           "up: (0,0.5,0)), " +
                           cpu_expr + ")\n",
                       lfs, Backend::Cpu, 16);
    EXPECT_GE(psnr_rgba(g, c), 45.0) << gpu_expr;
  };
  both("apply(screen2, S, W)", "apply(screen, S, W)");
  both("warp(S, shift)", "warp(S, transform(translate(0.01, 0, 0)))");
  // composite(half, half, S, W) = S / 2 + W / 2: the mean of the two projections.
  const std::string pin =
      "render project((0, 0, 0), plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0)), ";
  Image g = render_backend(decls + pin + "composite(half, half, S, W))\n", lfs, Backend::Gpu, 16);
  Image s = render_backend(decls + pin + "S)\n", lfs, Backend::Cpu, 16);
  Image w = render_backend(decls + pin + "W)\n", lfs, Backend::Cpu, 16);
  for (size_t k = 0; k < s.pixels.size(); ++k) s.pixels[k] = 0.5f * (s.pixels[k] + w.pixels[k]);
  EXPECT_GE(psnr_rgba(g, s), 45.0);
}

TEST(GpuBackend, TiledLayersEqualOneViewPerLayer) {
  LightFieldMap lfs = {{"/mem/s.lf", srgb_lightfield(synth_spheres(), 5, 24)}};
  const std::string base = "lightfield S = load(\"/mem/s.lf\")\n";
  for (const char* r : {"render project((0.01, 0.01, 0), plane(center: (0,0,-1), right: (0.5,0,0), "
                        "up: (0,0.5,0)), S)\n",
                        "render sum(i in cameras(S)) project(i, plane(center: (0,0,-0.8), right: "
                        "(0.4,0,0), up: (0,0.4,0)), S)\n"}) {
    Image plain = render_backend(base + r, lfs, Backend::Gpu, 48);
    Image tiled = render_backend(base + r, lfs, Backend::Gpu, 48, 4);
    EXPECT_GE(psnr_rgba(tiled, plain), 50.0) << r;
  }
}

TEST(GpuBackend, ThousandViewsInFiveHundredTwelveLayersEqualUntiled) {
  // The paper's limit: 32x32 = 1024 views, at most 512 layers: two views share a layer.
  auto lf = make_lightfield(
      32, 32, 8, 8,
      [](int v, int x, int y) {
        return Rgba(float(v % 32) / 31.0f, float(v / 32) / 31.0f, float(x + y) / 14.0f, 1.0f);
      },
      AlphaMode::Opaque);
  LightFieldMap lfs = {{"/mem/k.lf", lf}};
  const std::string text =
      "lightfield K = load(\"/mem/k.lf\")\n"
      "render sum(i in disk(center: (0.003, 0, 0), right: (0.3, 0, 0), up: (0, 0.3, 0), samples: "
      "64)) "
      "project(i, plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0)), K)\n";
  Image plain = render_backend(text, lfs, Backend::Gpu, 32);
  Image tiled = render_backend(text, lfs, Backend::Gpu, 32, 512);
  Image cpu = render_backend(text, lfs, Backend::Cpu, 32);
  EXPECT_GE(psnr_rgba(tiled, plain), 50.0);
  EXPECT_GE(psnr_rgba(tiled, cpu), 45.0);
}

TEST(GpuBackend, RefusesALensDependingOnASumVariableAtItsPlace) {
  LightFieldMap lfs = {{"/mem/s.lf", srgb_lightfield(synth_spheres(), 3, 8)}};
  const std::string text =
      "lightfield S = load(\"/mem/s.lf\")\n"
      "render sum(i in cameras(S)) sum(j in disk(center: i, right: (0.01, 0, 0), up: (0, 0.01, 0), "
      "samples: 4)) project(j, plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0)), S)\n";
  const std::string e = error_of([&] { render_backend(text, lfs, Backend::Gpu, 8); });
  // The inner sum's lens, `disk(` at line 2, column 38.
  EXPECT_NE(e.find("/mem/scene.lfs:2:38: error: the GPU backend needs lenses that do not depend on "
                   "an enclosing sum's variable"),
            std::string::npos)
      << e;
  // The CPU evaluator renders it.
  EXPECT_TRUE(all_finite(render_backend(text, lfs, Backend::Cpu, 8)));
}

// Renders on the GPU with at most `budget` samples a draw; the draw calls of the frame in
// `passes`. The general program's passes: the direct path splits its own way
// (gpu_direct_test.cpp).
Image render_split(const std::string& text, const LightFieldMap& lfs, int size, long long budget,
                   int* passes) {
  RenderOptions o;
  o.width = o.height = size;
  o.quiet = true;
  o.backend = Backend::Gpu;
  o.max_samples_per_draw = budget;
  o.direct_path = false;
  RenderStats stats;
  Image im = render_scene_text(text, "/mem/split.lfs", lfs, o, &stats);
  *passes = stats.passes;
  return im;
}

TEST(GpuBackend, FramesSplitIntoTilesAndPassesEqualTheUnsplitFrame) {
  LightFieldMap lfs = {{"/mem/s.lf", srgb_lightfield(synth_spheres(), 5, 16)}};
  const std::string decl = "lightfield S = load(\"/mem/s.lf\")\n";
  const std::string st = "plane(center: (0,0,-0.9), right: (0.45,0,0), up: (0,0.45,0))";
  // A pinhole, 128 x 128 pixels, one sample each: tiles of 64 x 64 beyond 4096 samples a draw.
  const std::string pinhole = decl + "render project((0.01, 0, 0), " + st + ", S)\n";
  int passes = 0;
  const Image whole = render_split(pinhole, lfs, 128, 1LL << 26, &passes);
  EXPECT_EQ(passes, 1);
  const Image tiled = render_split(pinhole, lfs, 128, 4096, &passes);
  EXPECT_EQ(passes, 4);
  EXPECT_EQ(max_abs_diff(tiled, whole), 0.0f);
  // The 25-camera refocus: with one sample of budget, four tiles of 25 passes (one lens sample
  // each, added up by blending); with room for the whole frame's 5 samples, one tile of 5
  // passes.
  const std::string refocus = decl + "render sum(i in cameras(S)) project(i, " + st + ", S)\n";
  const Image one_draw = render_split(refocus, lfs, 128, 1LL << 26, &passes);
  EXPECT_EQ(passes, 1);
  const Image split = render_split(refocus, lfs, 128, 1, &passes);
  EXPECT_EQ(passes, 4 * 25);
  const Image chunks = render_split(refocus, lfs, 128, 5 * 128 * 128, &passes);
  EXPECT_EQ(passes, 5);
  // The same sums in another order: equal to float rounding.
  EXPECT_LE(max_abs_diff(split, one_draw), 1e-6f);
  EXPECT_LE(max_abs_diff(chunks, one_draw), 1e-6f);
  EXPECT_GT(max_abs_diff(one_draw, whole), 0.01f);  // and the refocus is not the pinhole
}

TEST(GpuBackend, GeneratedProgramsPassGlslangAndMatchTheGolden) {
  LightFieldMap lfs = {{"/mem/s.lf", srgb_lightfield(synth_spheres(), 3, 8)}};
  Scene scene = parse_scene_text(
      "lightfield S = load(\"/mem/s.lf\")\nparam z = 1\n"
      "render sum(i in cameras(S)) project(i, plane(center: (0,0,-z), right: (0.5*z,0,0), up: "
      "(0,0.5*z,0)), "
      "S over S at translate(0.1, 0, 0))\n",
      "/mem/golden.lfs");
  RenderOptions o;
  o.width = o.height = 8;
  SceneNeeds needs = analyze_scene(scene, o, &lfs);
  std::vector<gpu::LightFieldBinding> bindings(1);
  bindings[0].lf = needs.lightfields[0].lf.get();
  bindings[0].layout = gpu::plan_layout("S", 8, 8, 9, needs.lightfields[0].views, 2048, 16384);
  bindings[0].unit = 0;
  gpu::GeneratedProgram p = gpu::generate_program(scene, *scene.render, bindings);
  EXPECT_TRUE(glsl::check_fragment_shader(p.source).empty()) << p.source;
  const std::string main_part =
      gpu::normalize_temporaries(p.source.substr(p.source.find("void main()")));
  EXPECT_EQ(main_part,
            "void main() {\n"
            "  vec2 ndc = gl_FragCoord.xy / u_size * 2.0 - 1.0;\n"
            "  vec4 acc_0 = vec4(0.0);\n"
            "  for (int s_0 = u_lens0_begin; s_0 < u_lens0_end; ++s_0) {\n"
            "    vec3 lv0 = lens0[s_0].xyz;\n"
            "    vec3 e_0 = lv0;\n"
            "    Ray r_0 = Ray(e_0, vec3(0.0, 0.0, (-u_param0)) + ndc.x * vec3((0.5 * u_param0), "
            "0.0, 0.0) + "
            "ndc.y * vec3(0.0, (0.5 * u_param0), 0.0) - e_0);\n"
            "    Taps q_0 = fast0[s_0];\n"
            "    vec4 t_0;\n"
            "    if (q_0.slot.x == -2) t_0 = lf_sample0(r_0);\n"
            "    else t_0 = lf_sample_st0(r_0, q_0);\n"
            "    Ray r_1 = r_0;\n"
            "    bool ok_0 = true;\n"
            "    r_1 = lf_xform(inverse(lf_translate(vec3(0.100000001, 0.0, 0.0))), r_1);\n"
            "    Taps q_1 = fast1[s_0];\n"
            "    vec4 t_1;\n"
            "    if (q_1.slot.x == -2) t_1 = lf_sample0(r_1);\n"
            "    else t_1 = lf_sample_st0(r_1, q_1);\n"
            "    vec4 t_2 = pd_over(t_0, t_1);\n"
            "    acc_0 += lens0[s_0].w * t_2;\n"
            "  }\n"
            "  frag = acc_0;\n"
            "}\n");
  EXPECT_NE(p.source.find("uniform float u_param0;  // z"), std::string::npos);
  EXPECT_EQ(p.operators, (std::set<std::string>{"at", "over", "project", "sum"}));
  // Both leaves sit behind rigid, sample-independent transforms: both take the fast path.
  ASSERT_EQ(p.fast_leaves.size(), 2u);
  EXPECT_EQ(p.fast_leaves[1].chain.size(), 1u);
  EXPECT_TRUE(p.fast_leaves[1].chain[0].second);
}

}  // namespace
}  // namespace lf::test
