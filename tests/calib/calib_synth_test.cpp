// The synthetic rig generator: its truth agrees with its own rendered images.
#include "calib_synth.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace lf {
namespace {

double code_at(const Image& img, int x, int y) { return double(linear_to_srgb8(img.at(x, y).r)); }

// Where an edge of the rendered board crosses the pixel column (or row) through `p`, from the
// column's summed coverage (exact for an area-sampled step, whatever the edge's slope): the
// distance from the true projection along the column, pixels.
double edge_offset(const Image& img, const Vec2& p, const Vec2& dir, double black, double white) {
  const bool mostly_horizontal = std::abs(dir.x) >= std::abs(dir.y);
  const int u = int(std::lround(mostly_horizontal ? p.x : p.y));
  // The edge's crossing of that column (row) by its local direction.
  const double along =
      mostly_horizontal ? p.y + (u - p.x) * dir.y / dir.x : p.x + (u - p.y) * dir.x / dir.y;
  const int k0 = int(std::lround(along)) - 4, k1 = k0 + 8;
  double cover = 0.0;
  auto value = [&](int k) { return mostly_horizontal ? code_at(img, u, k) : code_at(img, k, u); };
  for (int k = k0; k <= k1; ++k) cover += (value(k) - black) / (white - black);
  // Bright towards k1: the edge is cover pixels before the strip's far end; else after its start.
  const double edge = value(k1) > value(k0) ? (k1 + 0.5) - cover : (k0 - 0.5) + cover;
  return edge - along;
}

// Every edge between neighbouring inner corners passes through the true projection of its
// midpoint, within a small fraction of a pixel (4x4 supersampling quantises coverage to 1/16).
TEST(CalibSynth, TruthReprojectsToItsRenderedEdges) {
  synth::SynthRigSpec spec;
  spec.rows = 1;
  spec.cols = 2;
  spec.noise_sigma = 0.0;
  spec.shots = 3;
  spec.partial_shots = false;
  const synth::SynthRig rig = synth::make_synth_rig(spec);
  const BoardSpec& b = spec.board;
  int checked = 0;
  double worst = 0.0, sum = 0.0;
  for (int c = 0; c < 2; ++c) {
    for (int s = 0; s < spec.shots; ++s) {
      ASSERT_TRUE(synth::sees_whole_board(rig, c, s, 2.0)) << "camera " << c << " shot " << s;
      const Image img = synth::render_board_shot(rig, c, s);
      const CameraModel& cam = rig.cameras[size_t(c)];
      const Pose& board = rig.boards[size_t(s)];
      auto at = [&](double i, double j) {
        return *project(cam, board.apply(Vec3(i * b.square, j * b.square, 0.0)));
      };
      for (int j = 0; j < b.rows; ++j) {
        for (int i = 0; i < b.cols; ++i) {
          if (i + 1 < b.cols) {  // the edge from corner (i, j) to (i + 1, j)
            const double e =
                edge_offset(img, at(i + 0.5, j), at(i + 0.6, j) - at(i + 0.4, j), 25.0, 225.0);
            worst = std::max(worst, std::abs(e));
            sum += std::abs(e);
            ++checked;
            if (std::abs(e) > 0.03 && false)
              std::printf("h c%d s%d i%d j%d e %.3f\n", c, s, i, j, e);
          }
          if (j + 1 < b.rows) {
            const double e =
                edge_offset(img, at(i, j + 0.5), at(i, j + 0.6) - at(i, j + 0.4), 25.0, 225.0);
            worst = std::max(worst, std::abs(e));
            sum += std::abs(e);
            ++checked;
          }
        }
      }
      // Inside a square, the colour of its parity: square (0, 0) black, (1, 0) white.
      EXPECT_LT(code_at(img, int(std::lround(at(0.5, 0.5).x)), int(std::lround(at(0.5, 0.5).y))),
                30.0);
      EXPECT_GT(code_at(img, int(std::lround(at(1.5, 0.5).x)), int(std::lround(at(1.5, 0.5).y))),
                220.0);
    }
  }
  EXPECT_GT(checked, 400);
  std::printf("rendered edges vs truth: mean %.4f px, max %.4f px over %d edges\n", sum / checked,
              worst, checked);
  EXPECT_LT(worst, 0.08);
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
