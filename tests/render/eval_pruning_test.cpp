// Pruning: the views, channels and light fields a scene reads.
#include <gtest/gtest.h>

#include "eval_support.hpp"

namespace lf::test {
namespace {

SceneNeeds analyze(const std::string& text, const LightFieldMap& lfs) {
  Scene scene = parse_scene_text(text, "/mem/p.lfs");
  RenderOptions o;
  o.width = o.height = 16;
  return analyze_scene(scene, o, &lfs);
}

LightFieldMap grid5() {
  return {{"/mem/l.lf",
           make_lightfield(
               5, 5, 8, 8,
               [](int v, int x, int y) { return Rgba(0.1f * (v % 5), 0.02f * x, 0.03f * y, 1.0f); },
               AlphaMode::Opaque)}};
}

const char* kSt = "plane(center: (0, 0, -1), right: (0.5, 0, 0), up: (0, 0.5, 0))";

TEST(Pruning, PinholeAtACameraReadsOneViewBetweenCamerasFour) {
  auto lfs = grid5();
  auto at =
      analyze(std::string("lightfield L = load(\"/mem/l.lf\")\nrender project((0.02, 0, 0), ") +
                  kSt + ", L)\n",
              lfs);
  ASSERT_EQ(at.lightfields.size(), 1u);
  EXPECT_EQ(at.lightfields[0].views, std::vector<int>{13});  // row 2, col 3
  auto between =
      analyze(std::string("lightfield L = load(\"/mem/l.lf\")\nrender project((0.01, 0.01, 0), ") +
                  kSt + ", L)\n",
              lfs);
  EXPECT_EQ(between.lightfields[0].views, (std::vector<int>{7, 8, 12, 13}));
}

TEST(Pruning, OpaqueLightFieldsNeverReadAlpha) {
  auto lfs = grid5();
  auto n = analyze(std::string("lightfield L = load(\"/mem/l.lf\")\nrender project(L)\n"), lfs);
  EXPECT_EQ(n.lightfields[0].channels, Channels::Rgb);
}

TEST(Pruning, AlphaReadByOperatorsOnlyWhereOneWeighsByIt) {
  LightFieldMap lfs = {{"/mem/a.lf", make_lightfield(2, 2, 4, 4, [](int, int, int) {
                          return Rgba(0.2f, 0.1f, 0.1f, 0.5f);
                        })}};
  auto read = [&](const std::string& expr) {
    return analyze("lightfield A = load(\"/mem/a.lf\")\nrender project(" + expr + ")\n", lfs)
        .lightfields[0]
        .alpha_read_by_operators;
  };
  EXPECT_FALSE(read("A"));
  EXPECT_FALSE(read("A + A"));
  EXPECT_FALSE(read("warp(A, transform(translate(0.01, 0, 0)))"));
  EXPECT_TRUE(read("A over A"));
  EXPECT_TRUE(read("A * A"));
  EXPECT_TRUE(read("composite(1, 1-alpha, A, A)"));
}

TEST(Pruning, UnreferencedLightFieldsAreNeverOpened) {
  auto lfs = grid5();
  // The second file does not exist: opening it would fail.
  auto n = analyze(std::string("lightfield L = load(\"/mem/l.lf\")\n"
                               "lightfield unused = load(\"/nonexistent/never.lf\")\n"
                               "render project(L)\n"),
                   lfs);
  ASSERT_EQ(n.lightfields.size(), 2u);
  EXPECT_EQ(n.lightfields[1].lf, nullptr);
  EXPECT_TRUE(n.lightfields[1].views.empty());
}

TEST(Pruning, CamerasOnlyReadsTheManifest) {
  auto lfs = grid5();
  lfs["/mem/m.lf"] = lfs.at("/mem/l.lf");
  auto n =
      analyze(std::string("lightfield L = load(\"/mem/l.lf\")\nlightfield M = load(\"/mem/m.lf\")\n"
                          "render sum(i in cameras(M)) project(i, ") +
                  kSt + ", L)\n",
              lfs);
  EXPECT_FALSE(n.lightfields[1].views_read);
  EXPECT_TRUE(n.lightfields[1].views.empty());
  // 25 eyes on the camera positions of L (the same grid): every view, once each.
  EXPECT_EQ(n.lightfields[0].views.size(), 25u);
}

TEST(Pruning, EyeAwayFromTheUvPlaneReadsTheViewsUnderItsFootprint) {
  auto lfs = grid5();
  // From z = 1 through a small screen near the axis: the rays meet z = 0 close to the centre.
  auto n = analyze(
      std::string("lightfield L = load(\"/mem/l.lf\")\nrender project((0, 0, 1), "
                  "plane(center: (0, 0, 0.9), right: (0.001, 0, 0), up: (0, 0.001, 0)), L)\n"),
      lfs);
  // Footprint: |x|, |y| <= 0.01 on z = 0: cameras at -0.02..0.02 bracket it: the central 3x3
  // at most.
  EXPECT_LE(n.lightfields[0].views.size(), 9u);
  EXPECT_GE(n.lightfields[0].views.size(), 1u);
  for (int v : n.lightfields[0].views) {
    int r = v / 5, c = v % 5;
    EXPECT_TRUE(r >= 1 && r <= 3 && c >= 1 && c <= 3) << "view " << v;
  }
}

TEST(Pruning, NonRigidWarpReadsEveryView) {
  auto lfs = grid5();
  auto n = analyze(
      std::string("lightfield L = load(\"/mem/l.lf\")\nrender project((0.02, 0, 0), ") + kSt +
          ", warp(L, twist(axis: (0,1,0), origin: (0,0,-1), degrees_per_metre: 30)))\n",
      lfs);
  EXPECT_EQ(n.lightfields[0].views.size(), 25u);
  EXPECT_TRUE(n.all_views_reason_warp);
}

TEST(Pruning, PrunedRenderEqualsFullRender) {
  // Rendering with only the pruned views loaded must give the image of the full light field.
  auto lfs = grid5();
  const std::string text = std::string(
                               "lightfield L = load(\"/mem/l.lf\")\n"
                               "render sum(i in disk(center: (0.005, 0, 0), right: (0.015, 0, 0), "
                               "up: (0, 0.015, 0), samples: 16)) project(i, ") +
                           kSt + ", L)\n";
  auto n = analyze(text, lfs);
  EXPECT_LT(n.lightfields[0].views.size(), 25u);
  // A light field with only the listed views present (others zero) renders the same image.
  auto full = lfs.at("/mem/l.lf");
  std::set<int> keep(n.lightfields[0].views.begin(), n.lightfields[0].views.end());
  std::vector<Image> views;
  for (int v = 0; v < 25; ++v)
    views.push_back(keep.count(v) ? full->view_image(v) : Image(8, 8, Rgba(100.0f)));
  LightFieldMap pruned = {{"/mem/l.lf", LightField::from_views(full->info(), views)}};
  expect_images_near(render_text(text, pruned), render_text(text, lfs), 1e-6f, "pruned render");
}

}  // namespace
}  // namespace lf::test
