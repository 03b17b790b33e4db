// The lfedit program end to end: bad input gives a clear error, a non-zero exit and no output;
// the demo's pictures have the known answer of their synthetic capture.
#include <gtest/gtest.h>

#include <fstream>

#include "lf/lightfield.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

std::filesystem::path write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

// A small light field on disk, for scenes to load.
std::filesystem::path small_lf(const std::filesystem::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 3;
  c.width = c.height = 8;
  Capture cap = render_capture(synth_spheres(), c);
  write_lightfield(dir / "s.lf", cap.info, cap.views);
  return dir / "s.lf";
}

TEST(Cli, SceneWithAnUndefinedNameFailsWithItsPlaceAndWritesNothing) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "bad.lfs", "lightfield s = load(\"s.lf\")\nrender project(flowr)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.lfs:2:16: error:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("flowr"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("^"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, SceneWithATypeErrorFailsAndWritesNothing) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "type.lfs",
                     "lightfield s = load(\"s.lf\")\nrender project(s) over s\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("type.lfs:2:"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, ManifestWithAWrongGridFailsNamingTheFileAndField) {
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  std::string json;
  {
    std::ifstream in(lf / "lightfield.json");
    json.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto pos = json.find("\"rows\": 3");
  ASSERT_NE(pos, std::string::npos) << json.substr(0, 200);
  json.replace(pos, 9, "\"rows\": 4");
  write(lf / "lightfield.json", json);
  auto scene = write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nrender project(s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("lightfield.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("s.lfs:1:"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
  // lfedit info names it too.
  auto info = run_lfedit("info '" + lf.string() + "'");
  EXPECT_NE(info.exit_code, 0);
  EXPECT_NE(info.output.find("grid"), std::string::npos) << info.output;
}

TEST(Cli, MissingViewFileFailsNamingTheViewAndWritesNothing) {
  auto dir = scratch_dir();
  auto lf = small_lf(dir);
  std::filesystem::remove(lf / "views" / "r001_c001.png");
  auto scene = write(dir / "s.lfs",
                     "lightfield s = load(\"s.lf\")\nrender sum(i in cameras(s)) project(i, "
                     "plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0)), s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("r001_c001.png"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, AnUnusedLightFieldIsNeverOpened) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "s.lfs",
                     "lightfield s = load(\"s.lf\")\nlightfield gone = load(\"missing.lf\")\n"
                     "render project(s)\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() +
                      "' --size 8x8 --explain --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("never opened"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, GlslBodiesAreReportedAsUnsupportedOnTheCpuAtTheirPlace) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "g.lfs",
                     "lightfield s = load(\"s.lf\")\n"
                     "glsl apply screen2(vec4 a, vec4 b) { return a + b - a * b; }\n"
                     "render project(apply(screen2, s, s))\n");
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() +
                      "' --backend cpu");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("g.lfs:3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPU"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(Cli, BadOptionsAreErrors) {
  auto dir = scratch_dir();
  small_lf(dir);
  auto scene = write(dir / "s.lfs", "lightfield s = load(\"s.lf\")\nparam z = 1 in [0.5, 2]\nrender project(s)\n");
  for (const char* opts : {"--size 512", "--set q=1", "--set z=9", "--set z", "--backend vulkan",
                           "--frobnicate"}) {
    auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.png").string() + "' " + opts);
    EXPECT_NE(r.exit_code, 0) << opts;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.png")) << opts;
  }
  auto r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "out.jpg2").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unsupported output format"), std::string::npos) << r.output;
}

TEST(Demo, CompositeMatchesTheSyntheticGroundTruth) {
  auto dir = scratch_dir() / "demo";
  auto r = run_lfedit("demo '" + dir.string() + "' --size 96 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"composite.png", "twist.png", "aperture.png", "refocus_0.8.png",
                        "refocus_1.3.png", "refocus_2.0.png", "refocus_sweep.png", "composite.lfs",
                        "refocus.lfs", "backdrop.lf/lightfield.json", "spheres.lf/lightfield.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // The composite looks from the centre camera through the ST plane: it is the centre view of the
  // spheres over the centre view of the backdrop, each the exact radiance of the synthetic scene.
  CaptureOptions c;
  c.rows = c.cols = 9;
  c.spacing = 0.02;
  c.width = c.height = 96;
  Capture spheres = render_capture(synth_spheres(), c);
  Capture backdrop = render_capture(synth_backdrop(), c);
  Image want(96, 96);
  for (size_t k = 0; k < want.pixels.size(); ++k) {
    Rgba a = spheres.views[40].pixels[k], b = backdrop.views[40].pixels[k];
    want.pixels[k] = a + b * (1.0f - a.a);
  }
  Image got = read_image(dir / "composite.png");
  // The demo packs its light fields (BC1 and BC3, stb_dxt high quality) before rendering, so the
  // composite carries the compression's error: about 4x4-texel blocks of 96x96 views.
  const double psnr = psnr_rgba(got, want);
  EXPECT_GE(psnr, 30.0);
  std::cerr << "demo composite against the exact scene: " << psnr << " dB\n";
  // Refocusing at different depths gives different pictures; the sweep holds all three.
  Image near = read_image(dir / "refocus_0.8.png"), far = read_image(dir / "refocus_2.0.png");
  EXPECT_LT(psnr_srgb(near, far), 35.0);
  EXPECT_EQ(read_image(dir / "refocus_sweep.png").width, 3 * 96);
  EXPECT_TRUE(std::filesystem::exists(dir / "spheres.lf" / "texture.ktx2"));
  EXPECT_TRUE(std::filesystem::exists(dir / "backdrop.lf" / "texture.ktx2"));
  // lfedit info shows the packed texture: BC3 for the spheres' alpha, BC1 for the opaque wall.
  auto info = run_lfedit("info '" + (dir / "spheres.lf").string() + "'");
  EXPECT_NE(info.output.find("packed        texture.ktx2: bc3 (stb-hq), 81 layers of 96 x 96"),
            std::string::npos)
      << info.output;
  info = run_lfedit("info '" + (dir / "backdrop.lf").string() + "'");
  EXPECT_NE(info.output.find("packed        texture.ktx2: bc1 (stb-hq)"), std::string::npos) << info.output;
}

}  // namespace
}  // namespace lf::test
