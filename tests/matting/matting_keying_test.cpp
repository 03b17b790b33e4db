// Difference keying and triangulation matting: exact answers on hand-made pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lf/matting.hpp"
#include "test_support.hpp"

namespace lf::matting {
namespace {

Image flat_image(int w, int h, glm::vec3 c) { return Image(w, h, Rgba(c, 1.0f)); }

TEST(MattingDifference, ThresholdsInUnitsOfTheNoise) {
  const float sigma = 0.01f;
  const glm::vec3 b(0.3f, 0.4f, 0.5f);
  Image plate = flat_image(4, 1, b), image = plate;
  // z = ‖d‖ / (σ·√2): pixel 0 equal (α 0), pixel 1 at z = 7.5 (α 0.5), pixel 2 at z = 12
  // (α 1), pixel 3 far (α 1).
  const float half = 7.5f * sigma * std::sqrt(2.0f);
  image.pixels[1].r += half;
  image.pixels[2].g += 12.0f * sigma * std::sqrt(2.0f) + 1e-4f;
  image.pixels[3] = Rgba(0.9f, 0.1f, 0.9f, 1.0f);
  DifferenceOptions o;
  o.noise = sigma;
  MatteStats stats;
  const Matte m = matte_difference(image, plate, o, &stats);
  EXPECT_EQ(m.alpha[0], 0.0f);
  EXPECT_EQ(m.state[0], PixelState::Background);
  EXPECT_EQ(m.foreground[0], glm::vec3(0.0f));
  EXPECT_NEAR(m.alpha[1], 0.5f, 1e-4);
  EXPECT_EQ(m.state[1], PixelState::Solved);
  EXPECT_NEAR(m.foreground[1].r, b.r + half / 0.5f, 1e-3);  // C = αF + (1 − α)B
  EXPECT_NEAR(m.foreground[1].g, b.g, 1e-5);
  EXPECT_EQ(m.alpha[2], 1.0f);
  EXPECT_EQ(m.state[3], PixelState::Foreground);
  EXPECT_NEAR(m.foreground[3].b, 0.9f, 1e-6);
  EXPECT_EQ(stats.pixels, 4u);
  EXPECT_EQ(stats.unknown, 1u);
  EXPECT_FALSE(stats.noise.measured);

  EXPECT_NE(test::error_of([&] { matte_difference(image, flat_image(3, 1, b), o); }).find("3x1"),
            std::string::npos);
  o.noise = -1.0;
  EXPECT_NE(test::error_of([&] { matte_difference(image, plate, o); }).find("noise"),
            std::string::npos);
}

// Random α, F and two different plates, noise-free: the least squares is exact.
TEST(MattingTriangulation, ExactOnNoiseFreePixels) {
  const int w = 64, h = 48;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image c1(w, h), b1(w, h), c2(w, h), b2(w, h);
  std::vector<float> alpha(size_t(w) * h);
  std::vector<glm::vec3> fg(alpha.size());
  for (size_t i = 0; i < alpha.size(); ++i) {
    const float a = i % 5 == 0 ? 0.0f : i % 5 == 1 ? 1.0f : u(rng);
    const glm::vec3 f(u(rng), u(rng), u(rng));
    glm::vec3 p(u(rng), u(rng), u(rng)), q;
    for (int c = 0; c < 3; ++c) q[c] = p[c] < 0.5f ? p[c] + 0.5f : p[c] - 0.5f;
    alpha[i] = a;
    fg[i] = f;
    b1.pixels[i] = Rgba(p, 1.0f);
    b2.pixels[i] = Rgba(q, 1.0f);
    c1.pixels[i] = Rgba(a * f + (1 - a) * p, 1.0f);
    c2.pixels[i] = Rgba(a * f + (1 - a) * q, 1.0f);
  }
  MatteStats stats;
  const Matte m = matte_triangulation(c1, b1, c2, b2, &stats);
  EXPECT_EQ(stats.ill_conditioned, 0u);
  for (size_t i = 0; i < alpha.size(); ++i) {
    ASSERT_NEAR(m.alpha[i], alpha[i], 2e-6) << i;
    if (alpha[i] > 0.05f) {
      ASSERT_NEAR(glm::length(m.foreground[i] - fg[i]), 0.0f, 1e-4f) << i;
    } else if (alpha[i] == 0.0f) {
      ASSERT_EQ(m.foreground[i], glm::vec3(0.0f));
    }
    ASSERT_EQ(m.state[i], PixelState::Solved);
  }
}

// Where the two plates agree the pixel is ill-conditioned: counted, keyed by difference,
// finite. Out-of-range least squares are clamped.
TEST(MattingTriangulation, IllConditionedWherePlatesAgree) {
  const glm::vec3 b(0.2f, 0.5f, 0.7f), f(0.9f, 0.1f, 0.4f);
  Image b1 = flat_image(3, 1, b), b2 = flat_image(3, 1, glm::vec3(0.7f, 0.0f, 0.2f));
  b2.pixels[0] = b1.pixels[0];  // pixel 0: same plate twice
  Image c1 = flat_image(3, 1, 0.5f * f + 0.5f * b), c2 = c1;
  c2.pixels[1] = Rgba(0.5f * f + 0.5f * glm::vec3(b2.pixels[1]), 1.0f);
  // Pixel 2: image 2 brighter than any α could make it: α clamps, no NaN.
  c2.pixels[2] = Rgba(1.0f, 1.0f, 1.0f, 1.0f);
  c1.pixels[2] = Rgba(0.0f, 0.0f, 0.0f, 1.0f);
  MatteStats stats;
  const Matte m = matte_triangulation(c1, b1, c2, b2, &stats);
  EXPECT_EQ(stats.ill_conditioned, 1u);
  EXPECT_EQ(m.state[0], PixelState::IllConditioned);
  DifferenceOptions d;
  const Matte key = matte_difference(c1, b1, d);
  EXPECT_EQ(m.alpha[0], key.alpha[0]);
  EXPECT_NEAR(m.alpha[1], 0.5f, 1e-6);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(m.alpha[i] >= 0.0f && m.alpha[i] <= 1.0f) << i;
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(m.foreground[i][c] >= 0.0f && m.foreground[i][c] <= 1.0f) << i;
    }
  }
  EXPECT_NE(test::error_of([&] {
              matte_triangulation(c1, b1, flat_image(2, 2, b), b2);
            }).find("second image"),
            std::string::npos);
}

}  // namespace
}  // namespace lf::matting
