// The paper's figures as scenes (render/examples/*.lfs, `lfedit demo OUTDIR --figure NAME`):
// every scene is the file in the repository, loads only data the figure builder makes, renders on
// both backends to the same picture (llvmpipe GPU and CPU, 64x64 from 32-texel views and small
// ray tables), and shows what its figure is about.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

#include "demo_figures.hpp"
#include "lf/render.hpp"
#include "lf/scene.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

using figures::FigureScene;

constexpr int kSize = 64;

// The data a figure loads, small: 32-texel views, 16^2 x 8^2 ray tables.
figures::DataOptions small_data() {
  figures::DataOptions o;
  o.view_size = 32;
  o.lut_positions = 16;
  o.lut_slopes = 8;
  return o;
}

// Writes the figure's scene into a fresh folder with the data it loads; returns the scene file.
std::filesystem::path prepare(const FigureScene& f) {
  const std::filesystem::path dir = scratch_dir();
  for (const std::string& d : figures::datasets_of(f)) {
    figures::build_dataset(dir / "data", d, small_data());
  }
  const std::filesystem::path scene = dir / (f.stem + ".lfs");
  write_file_atomic(scene, f.text);
  return scene;
}

Image render_file(const std::filesystem::path& scene, Backend backend,
                  const std::vector<std::string>& set = {}) {
  RenderOptions o;
  o.width = o.height = kSize;
  o.quiet = true;
  o.backend = backend;
  RenderStats stats;
  Image im = render_scene_file(scene, o, set, &stats);
  EXPECT_EQ(stats.nonfinite_fixed, 0);
  return im;
}

// A scene text beside the figure's own (same data folder), rendered on the CPU.
Image render_text_beside(const std::filesystem::path& scene, const std::string& text,
                         Backend backend = Backend::Cpu) {
  const std::filesystem::path file = scene.parent_path() / "probe.lfs";
  write_file_atomic(file, text);
  return render_file(file, backend);
}

// The scene's declarations (everything before its `render`), to render something else from the
// same light fields, instances and params.
std::string declarations_of(const FigureScene& f) {
  const size_t at = f.text.rfind("\nrender ");
  EXPECT_NE(at, std::string::npos) << f.stem;
  return f.text.substr(0, at + 1);
}

double luminance(const Rgba& p) { return 0.2126 * p.r + 0.7152 * p.g + 0.0722 * p.b; }

double luminance_stddev(const Image& im) {
  double sum = 0.0, sq = 0.0;
  for (const Rgba& p : im.pixels) {
    sum += luminance(p);
    sq += luminance(p) * luminance(p);
  }
  const double n = double(im.pixels.size()), mean = sum / n;
  return std::sqrt(std::max(0.0, sq / n - mean * mean));
}

Image crop(const Image& im, int x0, int y0, int w, int h) {
  Image out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.at(x, y) = im.at(x0 + x, y0 + y);
  return out;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(Figures, EveryExampleSceneIsEmbeddedAsWrittenAndChecks) {
  // The program carries render/examples/*.lfs as they are in the repository, one per figure.
  std::set<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(LF_SOURCE_DIR) /
                                                           "render" / "examples")) {
    if (e.path().extension() == ".lfs") files.insert(e.path().stem().string());
  }
  std::set<std::string> stems;
  for (const FigureScene& f : figures::figure_scenes()) {
    stems.insert(f.stem);
    EXPECT_EQ(f.text, read_text(std::filesystem::path(LF_SOURCE_DIR) / "render" / "examples" /
                                (f.stem + ".lfs")))
        << f.stem;
    EXPECT_EQ(f.stem.rfind(f.name + "_", 0), 0u) << f.stem;
    EXPECT_FALSE(f.title.empty());
    // Each starts by saying which figure it stands in for and how to render it.
    EXPECT_EQ(f.text.rfind("# Figure ", 0), 0u) << f.stem;
    EXPECT_NE(f.text.find("lfedit demo OUT --figure " + f.name + "\n"), std::string::npos)
        << f.stem;
    EXPECT_NE(f.text.find("lfedit render OUT/figures/" + f.stem + ".lfs"), std::string::npos)
        << f.stem;
    // Parses and type-checks as it stands (no data is opened for that).
    EXPECT_NO_THROW(parse_scene_text(f.text, "/figures/" + f.stem + ".lfs")) << f.stem;
  }
  EXPECT_EQ(stems, files);
  EXPECT_EQ(figures::figure_scenes().size(), 10u);
  EXPECT_EQ(&figures::find_figure("fig4"), &figures::find_figure("fig4_refraction_highlight"));
  const std::string bad = error_of([] { figures::find_figure("fig3"); });
  EXPECT_NE(bad.find("no figure 'fig3'"), std::string::npos) << bad;
  EXPECT_NE(bad.find("fig1a, fig1b"), std::string::npos) << bad;
}

TEST(Figures, OneCommandMakesAFigureAndItsSceneReRendersIt) {
  // `lfedit demo OUT --figure fig4` from nothing: only the data fig4 loads, its scene, its
  // picture; `lfedit render` of the scene written there gives the same picture.
  const std::filesystem::path dir = scratch_dir();
  auto r = run_lfedit("demo '" + dir.string() + "' --figure fig4 --size 48 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::set<std::string> data;
  for (const auto& e : std::filesystem::directory_iterator(dir / "figures" / "data")) {
    data.insert(e.path().filename().string());
  }
  EXPECT_EQ(data, (std::set<std::string>{"background.lf", "env.lf", "refl.lut", "refr.lut"}));
  EXPECT_FALSE(std::filesystem::exists(dir / "rig"));  // the pipeline's stages did not run
  const auto scene = dir / "figures" / "fig4_refraction_highlight.lfs";
  EXPECT_EQ(read_text(scene), figures::find_figure("fig4").text);
  const Image demo = read_image(dir / "figures" / "fig4_refraction_highlight.png");
  EXPECT_EQ(demo.width, 48);
  r = run_lfedit("render '" + scene.string() + "' -o '" + (dir / "again.png").string() +
                 "' --size 48x48 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::isinf(psnr_rgba(read_image(dir / "again.png"), demo)));
  // The CPU backend makes the same picture, up to 8-bit rounding.
  r = run_lfedit("demo '" + dir.string() + "' --figure fig4 --size 48 --cpu --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GE(psnr_rgba(read_image(dir / "figures" / "fig4_refraction_highlight.png"), demo), 45.0);
  // The demo's usage names every figure.
  r = run_lfedit("help demo");
  for (const FigureScene& f : figures::figure_scenes()) {
    EXPECT_TRUE(r.output.find(" " + f.name + " ") != std::string::npos ||
                r.output.find(" " + f.name + "\n") != std::string::npos)
        << f.name << "\n"
        << r.output;
  }
  // A wrong name fails before anything is written, naming the figures there are.
  r = run_lfedit("demo '" + (dir / "other").string() + "' --figure fig3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no figure 'fig3'"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "other"));
}

TEST(Figures, EachFigureLoadsOnlyTheDataItNeeds) {
  using V = std::vector<std::string>;
  EXPECT_EQ(figures::datasets_of(figures::find_figure("fig4")),
            (V{"background.lf", "env.lf", "refr.lut", "refl.lut"}));
  EXPECT_EQ(figures::datasets_of(figures::find_figure("fig1c")), (V{"background.lf", "refr.lut"}));
  EXPECT_EQ(figures::datasets_of(figures::find_figure("fig2")),
            (V{"flower.lf", "giraffe.lf", "background.lf"}));
  EXPECT_EQ(figures::datasets_of(figures::find_figure("fig8")),
            (V{"giraffe.lf", "flower.lf", "background.lf", "ambient.lf"}));
  // Every file any figure loads is one the builder makes.
  const std::filesystem::path dir = scratch_dir();
  const std::string bad = error_of([&] { figures::build_dataset(dir, "teapot.lf", small_data()); });
  EXPECT_NE(bad.find("no data file 'teapot.lf'"), std::string::npos) << bad;
  for (const FigureScene& f : figures::figure_scenes()) {
    for (const std::string& d : figures::datasets_of(f)) {
      EXPECT_TRUE(d == "flower.lf" || d == "giraffe.lf" || d == "table.lf" ||
                  d == "background.lf" || d == "env.lf" || d == "ambient.lf" || d == "refr.lut" ||
                  d == "refl.lut")
          << f.stem << " loads " << d;
    }
  }
}

class FigureRenders : public ::testing::TestWithParam<std::string> {};

TEST_P(FigureRenders, OnBothBackendsAlike) {
  const FigureScene& f = figures::find_figure(GetParam());
  const std::filesystem::path scene = prepare(f);
  const Image gpu = render_file(scene, Backend::Gpu);
  const Image cpu = render_file(scene, Backend::Cpu);
  ASSERT_TRUE(all_finite(gpu) && all_finite(cpu));
  const double db = psnr_rgba(gpu, cpu);
  std::cerr << f.stem << ": GPU against CPU " << db << " dB (colour " << psnr_srgb(gpu, cpu)
            << ", alpha " << psnr_alpha(gpu, cpu) << ")\n";
  EXPECT_GE(db, 45.0) << f.stem;
  // A picture, not a blank: every figure fills the frame with something textured.
  EXPECT_GT(luminance_stddev(cpu), 0.05) << f.stem;
  double alpha = 0.0;
  for (const Rgba& p : cpu.pixels) alpha += p.a;
  EXPECT_GT(alpha / double(cpu.pixels.size()), 0.99) << f.stem;  // the wall is behind it all
}

INSTANTIATE_TEST_SUITE_P(Figures, FigureRenders,
                         ::testing::Values("fig1a", "fig1b", "fig1c", "fig1d", "fig2", "fig4",
                                           "fig5", "fig6", "fig7", "fig8"));

TEST(Figures, Fig4HasABrightHighlightInTheUpperLeftOfTheBall) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig4"));
  const Image im = render_file(scene, Backend::Cpu);
  // The ball (radius 0.15 at 1 m) seen through a screen of half extent 0.3: a disk of radius
  // about 16 pixels around the centre. The window behind the viewer, up and to the left,
  // reflects in the ball's upper left, brighter than any wall texel (at most 0.8).
  const double c = kSize / 2.0, r = kSize * 0.15 / 0.6;
  double best = 0.0;
  int bx = 0, by = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const double d = std::hypot(x + 0.5 - c, y + 0.5 - c);
      const double l = luminance(im.at(x, y));
      if (d > r + 2.0) {
        EXPECT_LE(l, 0.81) << x << "," << y;  // the wall alone out there
      }
      if (d < r && l > best) {
        best = l;
        bx = x;
        by = y;
      }
    }
  }
  std::cerr << "fig4: brightest " << best << " at (" << bx << ", " << by << ")\n";
  EXPECT_GT(best, 0.9);
  EXPECT_LT(bx, c);
  EXPECT_LT(by, c);
  // Without the reflection the ball is the wall refracted: no such highlight.
  const Image refracted = render_text_beside(
      scene, declarations_of(figures::find_figure("fig4")) +
                 "render project((0, 0, 0), plane(center: (0, 0, -1), right: (0.3, 0, 0), up: "
                 "(0, 0.3, 0)), warp(bg, lut(\"data/refr.lut\")) over bg)\n");
  EXPECT_LT(luminance(refracted.at(bx, by)), best - 0.2);
  // Outside the ball both are the wall.
  EXPECT_GE(psnr_rgba(crop(im, 0, 0, 8, kSize), crop(refracted, 0, 0, 8, kSize)), 60.0);
}

TEST(Figures, Fig4TablesAreWhatTheCommandsInItsCommentMake) {
  // The scene's comment gives the `lfedit lut sphere` commands for its tables: they write, byte
  // for byte, what the demo builds at its default resolution.
  const FigureScene& f = figures::find_figure("fig4");
  const std::filesystem::path dir = scratch_dir();
  int commands = 0;
  for (size_t at = f.text.find("#   lfedit lut sphere "); at != std::string::npos;
       at = f.text.find("#   lfedit lut sphere ", at + 1)) {
    std::string args = f.text.substr(at + 11, f.text.find('\n', at) - at - 11);
    const size_t out = args.find("-o data/");
    ASSERT_NE(out, std::string::npos) << args;
    const std::string name = args.substr(out + 8);
    args = args.substr(0, out) + "-o '" + (dir / "cli" / name).string() + "' --quiet";
    std::filesystem::create_directories(dir / "cli");
    const auto r = run_lfedit(args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
    figures::build_dataset(dir / "demo", name, figures::DataOptions{});
    EXPECT_EQ(read_text(dir / "cli" / name), read_text(dir / "demo" / name)) << name;
    ++commands;
  }
  EXPECT_EQ(commands, 2);
}

// The shadow on the wall, where the occluders do not cover it: each pixel's luminance over the
// unshadowed wall's. The umbra is the wall under ambient light alone (0.3), the penumbra between
// that and lit; `edges` sums the squared steps of the ratio between neighbouring wall pixels,
// large for a hard outline, small for a soft one.
struct ShadowStats {
  int umbra = 0, penumbra = 0;
  double edges = 0.0;
};
ShadowStats shadow_stats(const Image& shadowed, const Image& lit, const Image& occluders) {
  ShadowStats s;
  const int w = shadowed.width, h = shadowed.height;
  std::vector<double> ratio(size_t(w) * size_t(h), -1.0);
  for (size_t i = 0; i < shadowed.pixels.size(); ++i) {
    if (occluders.pixels[i].a > 0.001f) continue;
    ratio[i] = luminance(shadowed.pixels[i]) / std::max(1e-6, luminance(lit.pixels[i]));
    if (ratio[i] < 0.33) {
      ++s.umbra;
    } else if (ratio[i] < 0.95) {
      ++s.penumbra;
    }
  }
  for (int y = 0; y + 1 < h; ++y) {
    for (int x = 0; x + 1 < w; ++x) {
      const double r = ratio[size_t(y) * w + x], right = ratio[size_t(y) * w + x + 1],
                   down = ratio[size_t(y + 1) * w + x];
      if (r < 0.0) continue;
      if (right >= 0.0) s.edges += (right - r) * (right - r);
      if (down >= 0.0) s.edges += (down - r) * (down - r);
    }
  }
  return s;
}

TEST(Figures, Fig8SoftShadowHasAWiderPenumbraThanTheHardOne) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig8"));
  const Image soft = render_file(scene, Backend::Cpu);
  const Image hard = render_file(scene, Backend::Cpu, {"light_radius=0"});
  const std::string head =
      declarations_of(figures::find_figure("fig8")) +
      "plane view = plane(center: (0, 0, -1), right: (0.4, 0, 0), up: (0, 0.4, 0))\n";
  const Image lit = render_text_beside(scene, head +
                                                  "render project((0, 0, 0), view, occluders "
                                                  "over background)\n");
  const Image occ =
      render_text_beside(scene, head + "render project((0, 0, 0), view, occluders)\n");
  const ShadowStats h = shadow_stats(hard, lit, occ), s = shadow_stats(soft, lit, occ);
  std::cerr << "fig8: hard umbra " << h.umbra << " penumbra " << h.penumbra << " px, edges "
            << h.edges << "; soft umbra " << s.umbra << " penumbra " << s.penumbra << " px, edges "
            << s.edges << "\n";
  // The point light casts a shadow with an umbra and sharp outlines (its only partial pixels
  // are the occluders' soft edges, thin legs and the texel blend); 32 lights on a disk of radius
  // 7 cm spread it: less umbra, more penumbra, gentler steps.
  EXPECT_GT(h.umbra, 60);
  EXPECT_LT(s.umbra, h.umbra / 2);
  EXPECT_GT(s.penumbra, h.penumbra + 150);
  EXPECT_GT(h.edges, 2.0 * s.edges);
  // The occluders themselves are the same in both: only the wall is shadowed.
  int covered = 0;
  for (size_t i = 0; i < occ.pixels.size(); ++i) {
    if (occ.pixels[i].a < 0.999f) continue;
    ++covered;
    EXPECT_NEAR(luminance(soft.pixels[i]), luminance(hard.pixels[i]), 1e-3) << i;
  }
  EXPECT_GT(covered, 100);
}

TEST(Figures, Fig1dShadowsTheWallTableAndFlower) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig1d"));
  const Image shadowed = render_file(scene, Backend::Cpu);
  const Image lit = render_text_beside(
      scene, declarations_of(figures::find_figure("fig1d")) +
                 "render project((0, 0, 0), plane(center: (0, -0.05, -1), right: (0.38, 0, 0), "
                 "up: (0, 0.38, 0)), occluder over flower_behind over table over background)\n");
  // Darker somewhere, never brighter: a shadow only takes light away.
  int darker = 0;
  for (size_t i = 0; i < lit.pixels.size(); ++i) {
    const double a = luminance(shadowed.pixels[i]), b = luminance(lit.pixels[i]);
    EXPECT_LE(a, b + 1e-3) << i;
    if (a < 0.7 * b) ++darker;
  }
  std::cerr << "fig1d: " << darker << " pixels darker by 30% or more\n";
  EXPECT_GT(darker, 100);
}

TEST(Figures, Fig5TwistsOnlyTheRightGiraffe) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig5"));
  const Image twisted = render_file(scene, Backend::Cpu);
  const Image straight = render_file(scene, Backend::Cpu, {"k=0"});
  // The left third (the giraffe as captured) is the same; the right half is not.
  const double left = psnr_rgba(crop(twisted, 0, 0, 20, kSize), crop(straight, 0, 0, 20, kSize));
  const double right = psnr_rgba(crop(twisted, 36, 0, 28, kSize), crop(straight, 36, 0, 28, kSize));
  std::cerr << "fig5: twisted against k=0, left " << left << " dB, right " << right << " dB\n";
  EXPECT_GE(left, 60.0);
  EXPECT_LT(right, 30.0);
}

TEST(Figures, Fig6BendsTheNeckNotTheRoom) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig6"));
  const Image bent = render_file(scene, Backend::Cpu);
  const Image captured = render_file(scene, Backend::Cpu, {"bend=0"});
  // The head moves (the top middle of the frame changes); the bottom rows, the table in front of
  // the giraffe's feet, do not.
  const double head = psnr_rgba(crop(bent, 30, 0, 24, 24), crop(captured, 30, 0, 24, 24));
  const double floor = psnr_rgba(crop(bent, 0, 56, kSize, 8), crop(captured, 0, 56, kSize, 8));
  std::cerr << "fig6: bent against bend=0, head " << head << " dB, floor " << floor << " dB\n";
  EXPECT_LT(head, 30.0);
  EXPECT_GE(floor, 60.0);
}

TEST(Figures, Fig2PanelsShowFourDifferentOperators) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig2"));
  const Image im = render_file(scene, Backend::Cpu);
  const Image q[4] = {crop(im, 0, 0, 32, 32), crop(im, 32, 0, 32, 32), crop(im, 0, 32, 32, 32),
                      crop(im, 32, 32, 32, 32)};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_LT(psnr_rgba(q[i], q[j]), 30.0) << i << " " << j;
}

TEST(Figures, Fig1bFocusesWhereItsParamSays) {
  const std::filesystem::path scene = prepare(figures::find_figure("fig1b"));
  const Image far = render_file(scene, Backend::Cpu);
  const Image near = render_file(scene, Backend::Cpu, {"depth=0.75"});
  EXPECT_LT(psnr_rgba(far, near), 35.0);
}

}  // namespace
}  // namespace lf::test
