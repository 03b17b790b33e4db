// The synthetic rig generator: its truth agrees with its own rendered images.
#include <gtest/gtest.h>

#include <cmath>

#include "calib_synth.hpp"

namespace lf {
namespace {

// Bilinear sample of an 8-bit grey code (decoded from the linear image) at an OpenCV point.
double grey_at(const Image& img, const Vec2& p) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  const double fx = p.x - x0, fy = p.y - y0;
  auto code = [&](int x, int y) { return double(linear_to_srgb8(img.at(x, y).r)); };
  return (1 - fy) * ((1 - fx) * code(x0, y0) + fx * code(x0 + 1, y0)) +
         fy * ((1 - fx) * code(x0, y0 + 1) + fx * code(x0 + 1, y0 + 1));
}

// Every edge between neighbouring inner corners passes through the true projection of its
// midpoint: the anti-aliased image there is halfway between black and white (a shift of d
// pixels across the edge moves it by about 200 d grey levels).
TEST(CalibSynth, TruthReprojectsToItsRenderedEdges) {
  synth::SynthRigSpec spec;
  spec.rows = 1;
  spec.cols = 2;
  spec.noise_sigma = 0.0;
  spec.shots = 3;
  spec.partial_shots = false;
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  const BoardSpec& b = spec.board;
  const double mid = (25.0 + 225.0) / 2.0;
  int checked = 0;
  double worst = 0.0;
  for (int c = 0; c < 2; ++c) {
    for (int s = 0; s < spec.shots; ++s) {
      ASSERT_TRUE(synth::sees_whole_board(rig, c, s, 2.0)) << "camera " << c << " shot " << s;
      const Image img = synth::render_board_shot(rig, c, s);
      for (int j = 0; j < b.rows; ++j) {
        for (int i = 0; i < b.cols; ++i) {
          for (const Vec3& q : {Vec3((i + 0.5) * b.square, j * b.square, 0.0),
                                Vec3(i * b.square, (j + 0.5) * b.square, 0.0)}) {
            if (q.x > (b.cols - 1) * b.square || q.y > (b.rows - 1) * b.square) continue;
            const auto p = project(rig.cameras[size_t(c)], rig.boards[size_t(s)].apply(q));
            ASSERT_TRUE(p.has_value());
            worst = std::max(worst, std::abs(grey_at(img, *p) - mid));
            ++checked;
          }
        }
      }
      // Inside a square, the colour of its parity.
      const auto dark = project(rig.cameras[size_t(c)],
                                rig.boards[size_t(s)].apply(Vec3(0.5, 0.5, 0.0) * b.square));
      const auto light = project(rig.cameras[size_t(c)],
                                 rig.boards[size_t(s)].apply(Vec3(1.5, 0.5, 0.0) * b.square));
      EXPECT_LT(grey_at(img, *light) - 0.0, 230.0);
      EXPECT_GT(grey_at(img, *light), 215.0);  // square (1, 0): odd parity, white
      EXPECT_LT(grey_at(img, *dark), 35.0);    // square (0, 0): even parity, black
    }
  }
  EXPECT_GT(checked, 400);
  // 12 grey levels: the edge is within about 0.06 px of the true projection.
  EXPECT_LT(worst, 12.0) << "largest deviation from mid grey at a projected edge midpoint";
}

// The side shots leave some cameras without the whole board; the others see every shot.
TEST(CalibSynth, SideShotsLeaveSomeCamerasWithoutTheBoard) {
  synth::SynthRigSpec spec;
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  int unseen = 0, seen = 0;
  for (size_t c = 0; c < rig.cameras.size(); ++c)
    for (size_t s = 0; s < rig.shots.size(); ++s)
      (synth::sees_whole_board(rig, int(c), int(s), 2.0) ? seen : unseen) += 1;
  EXPECT_GT(unseen, 0);
  EXPECT_GT(seen, int(rig.cameras.size()) * (spec.shots - 2));
}

}  // namespace
}  // namespace lf
