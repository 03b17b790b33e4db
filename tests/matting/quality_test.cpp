// Acceptance of the matting stage on the standard composites (matting_synth.hpp: the
// alphamatting.com training mattes × a textured foreground over photographs, noise σ = 0.01
// on image and plate, 8-bit; every second plate made from the foreground's colours). Nothing
// here is tuned to these mattes: any GT*.png folder gives the same checks.
//  - triangulation (two plates) recovers α within 0.01 mean absolute error, noise-free;
//  - difference keying runs and measures finitely;
//  - known-background Bayes: SAD below difference keying's on every image; median SAD at most
//    half of OpenCV infoFlow's given the true trimap; the matte over a new background within
//    33 dB of the true composite (median).
// Speed is not asserted here: `lfedit bench matte` reports each method's s/Mpix beside its
// errors (README), as the matting benchmark's rows; a unit test's timing would say as much about
// the machine (and under the sanitizers, where lfedit is instrumented and OpenCV is not, nothing).
// Errors are over every pixel (lf::matting::matte_errors without a region). Scale 0.5 for the
// mattes; the comparison with infoFlow at the mattes' own resolution (scale 1), where it holds:
// downscaled, the bands of mixed pixels are relatively wider and smoother, and the ratio of the
// medians grows (measured 0.32 at scale 1, 0.55 at 0.5, 0.68 at 0.25; README). infoFlow takes
// about 20 s per megapixel on one core, so this one test takes about a minute.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "bench_matte.hpp"
#include "lf/matting.hpp"
#include "matting_synth.hpp"
#include "test_support.hpp"

namespace lf::matting {
namespace {

namespace fs = std::filesystem;

fs::path gt_dir() { return test::shared_data() / "alphamatting_gt"; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The composites and each method's matte at one scale, computed once for the suite (Bayes on
// first use, so that the other methods' tests do not wait for it).
struct MethodRun {
  std::vector<Composite> composites;
  std::vector<Matte> difference;
  bool has_bayes = false;
  std::vector<Matte> bayes;
};

const MethodRun& run_at(double scale, bool with_bayes) {
  static std::vector<std::pair<double, MethodRun>> cache;
  MethodRun* r = nullptr;
  for (auto& [s, run] : cache)
    if (s == scale) r = &run;
  if (!r) {
    MethodRun fresh;
    fresh.composites = standard_composites(gt_dir(), scale, {});
    for (const Composite& c : fresh.composites) {
      fresh.difference.push_back(matte_difference(c.image, c.plate, DifferenceOptions{}));
    }
    cache.emplace_back(scale, std::move(fresh));
    r = &cache.back().second;
  }
  if (with_bayes && !r->has_bayes) {
    for (const Composite& c : r->composites) {
      r->bayes.push_back(matte_bayes(c.image, c.plate, BayesOptions{}));
    }
    r->has_bayes = true;
  }
  return *r;
}

MatteErrors errors_of(const Matte& m, const Composite& c) {
  return matte_errors(m.alpha, c.alpha, c.image.width, c.image.height);
}

TEST(MattingQuality, TriangulationRecoversAlphaOnNoiseFreeComposites) {
  LF_REQUIRE_DATA("alphamatting_gt");
  CompositeOptions o;
  o.noise = 0.0;
  o.quantize8 = false;
  for (const Composite& c : standard_composites(gt_dir(), 0.5, o)) {
    MatteStats stats;
    const Matte m = matte_triangulation(c.image, c.plate, c.image2, c.plate2, &stats);
    double mae = 0.0;
    for (size_t i = 0; i < c.alpha.size(); ++i) mae += std::abs(m.alpha[i] - c.alpha[i]);
    mae /= double(c.alpha.size());
    EXPECT_LE(mae, 0.01) << c.name;
    EXPECT_EQ(stats.ill_conditioned, 0u) << c.name;
  }
}

TEST(MattingQuality, DifferenceKeyingMeasuresFinitely) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const MethodRun& r = run_at(0.5, false);
  for (size_t k = 0; k < r.composites.size(); ++k) {
    const MatteErrors e = errors_of(r.difference[k], r.composites[k]);
    EXPECT_TRUE(std::isfinite(e.sad) && std::isfinite(e.mse) && std::isfinite(e.gradient) &&
                std::isfinite(e.connectivity))
        << r.composites[k].name;
    EXPECT_GT(e.sad, 0.0) << r.composites[k].name;  // noise and the soft edges: never exact
    EXPECT_EQ(e.pixels, r.composites[k].alpha.size());
  }
}

TEST(MattingQuality, BayesBeatsDifferenceKeyingOnEveryImage) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const MethodRun& r = run_at(0.5, true);
  for (size_t k = 0; k < r.composites.size(); ++k) {
    const double bayes = errors_of(r.bayes[k], r.composites[k]).sad;
    const double diff = errors_of(r.difference[k], r.composites[k]).sad;
    EXPECT_LT(bayes, diff) << r.composites[k].name << (r.composites[k].hard ? " (hard)" : "");
  }
}

TEST(MattingQuality, BayesOverANewBackgroundMatchesTheTrueComposite) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const MethodRun& r = run_at(0.5, true);
  std::vector<double> psnr;
  for (size_t k = 0; k < r.composites.size(); ++k) {
    const Composite& c = r.composites[k];
    psnr.push_back(psnr_srgb(composite_over(r.bayes[k], c.new_background), c.truth_over_new));
  }
  EXPECT_GE(median(psnr), 33.0);
}

// infoFlow is given the true trimap (the truth's unknown band grown by 3 pixels); Bayes only the
// plate.
TEST(MattingQuality, BayesHasAtMostHalfOfInfoFlowsError) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const MethodRun& r = run_at(1.0, true);
  std::vector<double> sad_bayes, sad_flow;
  for (size_t k = 0; k < r.composites.size(); ++k) {
    const Composite& c = r.composites[k];
    const Trimap trimap = trimap_from_truth(c.alpha, c.image.width, c.image.height, 3);
    const std::vector<float> flow = infoflow_alpha(c.image, trimap);
    sad_flow.push_back(matte_errors(flow, c.alpha, c.image.width, c.image.height).sad);
    sad_bayes.push_back(errors_of(r.bayes[k], c).sad);
  }
  EXPECT_LE(median(sad_bayes), 0.5 * median(sad_flow))
      << "Bayes " << median(sad_bayes) << ", infoFlow " << median(sad_flow);
}

// The true trimap: known where α* is 0 or 1, the unknown band grown by a Euclidean disc.
TEST(MattingQuality, TrimapFromTruthGrowsTheUnknownBand) {
  std::vector<float> truth(size_t(11) * 11, 0.0f);
  for (size_t i = 0; i < 11; ++i) truth[i] = 1.0f;  // the top row: foreground
  truth[5 * 11 + 5] = 0.5f;                         // one unknown pixel at (5, 5)
  const Trimap none = trimap_from_truth(truth, 11, 11, 0);
  EXPECT_EQ(std::count(none.label.begin(), none.label.end(), Trimap::kUnknown), 1);
  EXPECT_EQ(none.label[3], Trimap::kForeground);
  const Trimap t = trimap_from_truth(truth, 11, 11, 2);
  const auto at = [&](int x, int y) { return t.label[size_t(y) * 11 + size_t(x)]; };
  EXPECT_EQ(at(7, 5), Trimap::kUnknown);     // distance 2
  EXPECT_EQ(at(6, 6), Trimap::kUnknown);     // √2
  EXPECT_EQ(at(8, 5), Trimap::kBackground);  // 3
  EXPECT_EQ(at(7, 7), Trimap::kBackground);  // √8 > 2
  EXPECT_EQ(at(7, 6), Trimap::kBackground);  // √5 > 2
  EXPECT_EQ(std::count(t.label.begin(), t.label.end(), Trimap::kUnknown), 13);
}

// The infoFlow wrapper hands OpenCV the image and trimap and returns α in [0, 1]: on a soft
// vertical edge between two flat colours, the known sides come back exactly, α rises along every
// row and crosses ½ inside the unknown band. (infoFlow makes this ramp about twice as steep as
// the truth; that is OpenCV's answer, not the wrapper's.)
TEST(MattingQuality, InfoFlowWrapperKeepsTheTrimapAndOrder) {
  const int w = 48, h = 32;
  Image image(w, h);
  std::vector<float> truth(size_t(w) * h);
  const glm::vec3 f(0.8f, 0.3f, 0.05f), b(0.05f, 0.2f, 0.6f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float a = std::clamp((x - 18) / 12.0f, 0.0f, 1.0f);
      truth[size_t(y) * w + x] = a;
      image.at(x, y) = Rgba(a * f + (1 - a) * b, 1.0f);
    }
  }
  const Trimap trimap = trimap_from_truth(truth, w, h, 2);
  const std::vector<float> alpha = infoflow_alpha(image, trimap);
  ASSERT_EQ(alpha.size(), truth.size());
  for (int y = 0; y < h; ++y) {
    int crossing = -1;
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (trimap.label[i] == Trimap::kBackground) {
        ASSERT_EQ(alpha[i], 0.0f);
      } else if (trimap.label[i] == Trimap::kForeground) {
        ASSERT_EQ(alpha[i], 1.0f);
      }
      if (x > 0) {
        ASSERT_GE(alpha[i] + 2.0f / 255.0f, alpha[i - 1]) << x << "," << y;
      }
      if (crossing < 0 && alpha[i] >= 0.5f) crossing = x;
    }
    EXPECT_GE(crossing, 17) << y;
    EXPECT_LE(crossing, 31) << y;
  }
  EXPECT_NE(test::error_of([&] { infoflow_alpha(image, Trimap(3, 3)); }).find("3x3"),
            std::string::npos);
}

TEST(MattingQuality, BenchMatteCommandWritesTableMarkdownAndCsv) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const fs::path out = test::scratch_dir() / "bench";
  const test::CommandResult r =
      test::run_lfedit("bench matte -q --scale 0.1 --methods difference,triangulation --data '" +
                       gt_dir().string() + "' -o '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("medians over 5 images"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("triangulation"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "bench_matte.md"));
  EXPECT_TRUE(fs::exists(out / "bench_matte.csv"));
  const test::CommandResult help = test::run_lfedit("help bench");
  EXPECT_NE(help.output.find("lfedit bench matte"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("lfedit bench calib"), std::string::npos) << help.output;
  const test::CommandResult bad = test::run_lfedit("bench matte --methods nope");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("unknown method 'nope'"), std::string::npos) << bad.output;
}

// --- The hard set (issue 23) ------------------------------------------------------------------

// What the set is: 24 composites, three plates for each of 8 alphas, each plate sharing the
// object's colours over a real share of it; the same every time; the synthetic alphas as named.
TEST(MattingQuality, HardSetPlatesShareTheObjectsColours) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const std::vector<Composite> a = hard_composites(test::shared_data(), 0.2, {});
  ASSERT_EQ(a.size(), 24u);
  std::map<std::string, std::vector<double>> by_kind;
  for (const Composite& c : a) {
    EXPECT_TRUE(c.hard);
    by_kind[c.kind].push_back(c.plate_match);
    EXPECT_EQ(c.image.width, c.plate.width);
    for (const Rgba& p : c.image.pixels) ASSERT_TRUE(std::isfinite(p.r) && p.r >= 0 && p.r <= 1);
  }
  ASSERT_EQ(by_kind.size(), 3u);
  EXPECT_GT(median(by_kind["dark"]), 0.25);
  EXPECT_GT(median(by_kind["flipped"]), 0.1);
  EXPECT_GT(median(by_kind["palette"]), 0.08);
  const std::vector<Composite> b = hard_composites(test::shared_data(), 0.2, {});
  EXPECT_EQ(a[5].image.pixels[100].g, b[5].image.pixels[100].g);
  EXPECT_EQ(a[17].plate.pixels[333].b, b[17].plate.pixels[333].b);

  const std::vector<float> holes = synthetic_alpha("holes", 200, 120, 1);
  EXPECT_EQ(holes[size_t(66) * 200 + 100], 1.0f);  // the body, between the holes
  EXPECT_EQ(holes[size_t(66) * 200 + 80], 0.0f);   // the round hole
  EXPECT_EQ(holes[size_t(5) * 200 + 5], 0.0f);     // outside
  const std::vector<float> strands = synthetic_alpha("strands", 200, 120, 1);
  const size_t partial = size_t(
      std::count_if(strands.begin(), strands.end(), [](float v) { return v > 0.0f && v < 1.0f; }));
  EXPECT_GT(partial, size_t(200 * 120 / 50)) << "hair is mostly partial coverage";
  EXPECT_NE(test::error_of([] { synthetic_alpha("cloud", 4, 4, 1); }).find("cloud"),
            std::string::npos);
}

// lfedit matte's default on the hard set (bench matte --suite hard without infoFlow), at the
// figures the README gives less their margin: composite PSNR median 22.4 dB (1 dB margin),
// SAD median 3.25 (10%), foreground SAD median 2.22 (10%), and better than difference keying
// on every image.
TEST(MattingQuality, HardSetFiguresAsTheReadmeStates) {
  LF_REQUIRE_DATA("alphamatting_gt");
  HardMatteOptions o;
  o.data = test::shared_data();
  o.infoflow = false;
  o.propagate = false;
  o.quiet = true;
  const std::vector<HardMatteRow> rows = bench_matte_hard_rows(o);
  std::vector<double> psnr, sad, fg;
  std::map<std::string, double> keyed;
  for (const HardMatteRow& r : rows)
    if (r.method == "difference") keyed[r.image] = r.sad;
  for (const HardMatteRow& r : rows) {
    if (r.method != "lfedit") continue;
    psnr.push_back(r.psnr_db);
    sad.push_back(r.sad);
    fg.push_back(r.sad_foreground);
    EXPECT_LT(r.sad, keyed[r.image]) << r.image << ": no better than difference keying";
  }
  ASSERT_EQ(psnr.size(), 24u);
  EXPECT_GE(median(psnr), 22.4 - 1.0);
  EXPECT_LE(median(sad), 3.25 * 1.1);
  EXPECT_LE(median(fg), 2.22 * 1.1);
  std::printf("[ hard     ] lfedit: composite median %.2f dB, SAD median %.3f (fg %.3f)\n",
              median(psnr), median(sad), median(fg));
}

TEST(MattingQuality, BenchMatteHardSuiteCommand) {
  LF_REQUIRE_DATA("alphamatting_gt");
  const fs::path out = test::scratch_dir() / "hard";
  const test::CommandResult r =
      test::run_lfedit("bench matte -q --suite hard --scale 0.1 --no-infoflow --data '" +
                       test::shared_data().string() + "' -o '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("targets: composite median"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("holes-palette"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "bench_matte_hard.txt"));
  const test::CommandResult bad = test::run_lfedit("bench matte --suite nope");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--suite"), std::string::npos) << bad.output;
}

// The array suite through the command: the table, and the array's medians against the single
// views' (the figures themselves are asserted in tests/matting/array_test.cpp).
TEST(MattingQuality, BenchMatteArraySuiteCommand) {
  const fs::path out = test::scratch_dir() / "array";
  const test::CommandResult r =
      test::run_lfedit("bench matte -q --suite array --scale 0.5 --data '" +
                       test::shared_data().string() + "' -o '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1x5 procedural   array"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("targets (array)"), std::string::npos) << r.output;
  const std::vector<ArrayMatteRow> rows = bench_matte_array_rows({test::shared_data(), 120, true});
  double single = 0.0, array = 0.0;
  for (const ArrayMatteRow& row : rows) (row.method == "array" ? array : single) += row.sad;
  EXPECT_LT(array, 0.6 * single);
  EXPECT_TRUE(fs::exists(out / "bench_matte_array.txt"));
}

}  // namespace
}  // namespace lf::matting
