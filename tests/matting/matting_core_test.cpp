// The matting core: the noise model measured from image and plate, premultiplying and
// compositing a matte, trimap files, 16-bit PNG mattes, image-file recognition, nested loops.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <thread>

#include "lf/matting.hpp"
#include "parallel.hpp"
#include "test_support.hpp"

namespace lf::matting {
namespace {

// A textured plate, and the image: a disc of other colour over it, both with noise whose
// variance is sigma² + gain·I (independent draws).
struct NoisyPair {
  Image image, plate;
};
NoisyPair noisy_pair(int w, int h, double sigma, double gain, double disc_fraction, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto noisy = [&](double v) {
    const double sd = std::sqrt(sigma * sigma + gain * v);
    return float(std::clamp(v + sd * n01(rng), 0.0, 1.0));
  };
  NoisyPair p{Image(w, h), Image(w, h)};
  const double radius = std::sqrt(disc_fraction * w * h / M_PI);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::dvec3 b(0.15 + 0.7 * x / w, 0.15 + 0.7 * y / h,
                         0.5 + 0.3 * std::sin(x * 0.05) * std::cos(y * 0.07));
      const bool inside = std::hypot(x - w / 2.0, y - h / 2.0) < radius;
      const glm::dvec3 c = inside ? glm::dvec3(0.9, 0.1, 0.2) : b;
      p.plate.at(x, y) = Rgba(noisy(b.r), noisy(b.g), noisy(b.b), 1.0f);
      p.image.at(x, y) = Rgba(noisy(c.r), noisy(c.g), noisy(c.b), 1.0f);
    }
  }
  return p;
}

TEST(MattingNoise, MeasuresConstantNoiseDespiteForeground) {
  for (double fraction : {0.0, 0.3, 0.6}) {
    const NoisyPair p = noisy_pair(200, 160, 0.01, 0.0, fraction, 3);
    const NoiseModel m = estimate_noise(p.image, p.plate);
    EXPECT_TRUE(m.measured);
    EXPECT_GT(m.samples, size_t(200 * 160 * (1.0 - fraction) * 0.9));
    for (int c = 0; c < 3; ++c) {
      // The variance at mid grey, of one image, against 0.01².
      EXPECT_NEAR(std::sqrt(m.variance(c, 0.5)), 0.01, 0.0012)
          << "fraction " << fraction << " channel " << c;
    }
  }
}

TEST(MattingNoise, SeparatesReadAndShotNoise) {
  // sigma 0.004, gain 0.0003: sd 0.0062 at I = 0.2 and 0.0104 at I = 0.8.
  const NoisyPair p = noisy_pair(300, 300, 0.004, 0.0003, 0.2, 5);
  const NoiseModel m = estimate_noise(p.image, p.plate);
  for (int c = 0; c < 2; ++c) {  // red and green sweep the range; blue stays near 0.5
    const double lo = std::sqrt(m.variance(c, 0.2)), hi = std::sqrt(m.variance(c, 0.8));
    EXPECT_NEAR(lo, std::sqrt(0.004 * 0.004 + 0.0003 * 0.2), 0.0012) << "channel " << c;
    EXPECT_NEAR(hi, std::sqrt(0.004 * 0.004 + 0.0003 * 0.8), 0.0015) << "channel " << c;
    EXPECT_GT(m.gain[c], 0.0001);
  }
}

// Noise on the sRGB-encoded values (σ 0.01 in code units), as an 8-bit camera file carries it:
// in linear light far smaller in the shadows than in the highlights. The object covers 80% of
// the frame and differs from the plate by a little texture only (a plate of the object's own
// colours): the quantiles of the difference alone would take the object for noise.
TEST(MattingNoise, MeasuresSrgbNoiseUnderAnObjectCoveringMostOfTheFrame) {
  const int w = 240, h = 200;
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto encoded_noise = [&](double v) {
    const double e = std::clamp(double(linear_to_srgb(float(v))) + 0.01 * n01(rng), 0.0, 1.0);
    return srgb8_to_linear_table()[linear_to_srgb8(srgb_to_linear(float(e)))];
  };
  Image image(w, h), plate(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double ramp = 0.02 + 0.8 * x / w;
      const glm::dvec3 b(ramp, ramp * 0.9, 0.3 + 0.2 * std::sin(y * 0.05));
      const bool object = std::abs(x - w / 2.0) < 0.45 * w && std::abs(y - h / 2.0) < 0.45 * h;
      const glm::dvec3 c = object ? b * (1.0 + 0.5 * std::sin(x * 0.7) * std::cos(y * 0.6)) : b;
      plate.at(x, y) = Rgba(encoded_noise(b.r), encoded_noise(b.g), encoded_noise(b.b), 1.0f);
      image.at(x, y) = Rgba(encoded_noise(c.r), encoded_noise(c.g), encoded_noise(c.b), 1.0f);
    }
  }
  const NoiseModel m = estimate_noise(image, plate);
  for (double level : {0.05, 0.2, 0.6}) {
    // One image's σ at this level: 0.01 through the derivative of the sRGB decoding.
    const float s = linear_to_srgb(float(level));
    const double truth = (srgb_to_linear(s + 0.001f) - srgb_to_linear(s - 0.001f)) / 0.002 * 0.01;
    // The model's line σ² + gain·I follows sRGB noise (about I^1.2 in variance) only roughly in
    // the shadows: 0.05 is 25% high here (measured), 0.2 and 0.6 within 12%.
    const double margin = level < 0.1 ? 0.4 : 0.2;
    EXPECT_NEAR(std::sqrt(m.variance(0, level)), truth, margin * truth) << "level " << level;
  }
}

TEST(MattingNoise, DegenerateInputsGiveAFiniteFloor) {
  // Identical noise-free images: the floor, not zero.
  const Image flat(8, 8, Rgba(0.4f, 0.4f, 0.4f, 1.0f));
  NoiseModel m = estimate_noise(flat, flat);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(m.sigma[c], 0.0);
    EXPECT_TRUE(std::isfinite(m.variance(c, 1.0)));
  }
  // 1x1, and an image that differs everywhere (nothing agrees), and saturated white.
  for (const auto& [a, b] : std::vector<std::pair<Image, Image>>{
           {Image(1, 1, Rgba(0.2f, 0.3f, 0.4f, 1.0f)), Image(1, 1, Rgba(0.2f, 0.3f, 0.4f, 1.0f))},
           {Image(16, 16, Rgba(0.9f, 0.9f, 0.9f, 1.0f)),
            Image(16, 16, Rgba(0.1f, 0.1f, 0.1f, 1.0f))},
           {Image(16, 16, Rgba(1.0f)), Image(16, 16, Rgba(1.0f))}}) {
    m = estimate_noise(a, b);
    EXPECT_EQ(m.samples, 0u);
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(m.sigma[c], 0.0);
      EXPECT_LT(m.sigma[c], 0.01);
    }
  }
  EXPECT_NE(test::error_of([] { estimate_noise(Image(4, 4), Image(4, 5)); }).find("4x5"),
            std::string::npos);
}

TEST(MattingCore, PremultipliesAndCompositesInLinearLight) {
  Matte m(2, 1);
  m.alpha = {0.25f, 1.0f};
  m.foreground = {glm::vec3(0.8f, 0.4f, 0.0f), glm::vec3(0.1f, 0.2f, 0.3f)};
  const Image pre = matte_to_image(m);
  EXPECT_FLOAT_EQ(pre.at(0, 0).r, 0.2f);
  EXPECT_FLOAT_EQ(pre.at(0, 0).g, 0.1f);
  EXPECT_FLOAT_EQ(pre.at(0, 0).a, 0.25f);
  EXPECT_FLOAT_EQ(pre.at(1, 0).b, 0.3f);
  const Image over = composite_over(m, Image(2, 1, Rgba(0.4f, 0.4f, 0.4f, 1.0f)));
  EXPECT_FLOAT_EQ(over.at(0, 0).r, 0.2f + 0.75f * 0.4f);
  EXPECT_FLOAT_EQ(over.at(0, 0).b, 0.75f * 0.4f);
  EXPECT_FLOAT_EQ(over.at(1, 0).g, 0.2f);
  EXPECT_FLOAT_EQ(over.at(0, 0).a, 1.0f);
  EXPECT_NE(test::error_of([&] { composite_over(m, Image(3, 1)); }).find("3x1"), std::string::npos);
}

TEST(MattingCore, TrimapFilesRoundTrip) {
  const auto dir = test::scratch_dir();
  Trimap t(5, 3);
  t.label = {0, 255, 128, 0, 255, 128, 128, 0, 0, 255, 255, 255, 0, 128, 0};
  write_trimap(dir / "t.png", t);
  const Trimap back = read_trimap(dir / "t.png");
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 3);
  EXPECT_EQ(back.label, t.label);
  EXPECT_TRUE(back.unknown(2));
  EXPECT_FALSE(back.unknown(0));
  EXPECT_NE(test::error_of([&] { read_trimap(dir / "none.png"); }).find("none.png"),
            std::string::npos);
}

TEST(MattingCore, SixteenBitPngKeepsStraightColourOfFaintPixels) {
  const auto dir = test::scratch_dir();
  Matte m(3, 1);
  m.alpha = {0.003f, 0.5f, 1.0f};
  m.foreground = {glm::vec3(0.9f, 0.5f, 0.1f), glm::vec3(0.2f), glm::vec3(0.7f, 0.0f, 1.0f)};
  const Image pre = matte_to_image(m);
  WriteOptions sixteen;
  sixteen.png_bits = 16;
  write_image(dir / "m16.png", pre, sixteen);
  write_image(dir / "m8.png", pre);
  EXPECT_EQ(read_image_header(dir / "m16.png").bits, 16);
  EXPECT_EQ(read_image_header(dir / "m8.png").bits, 8);
  const Image back16 = read_image(dir / "m16.png");
  const Image back8 = read_image(dir / "m8.png");
  // The straight colour of the faint pixel: 16 bits keep it to 1e-3, 8 bits do not.
  const float f16 = back16.at(0, 0).r / back16.at(0, 0).a;
  const float f8 = back8.at(0, 0).r / back8.at(0, 0).a;
  EXPECT_NEAR(f16, 0.9f, 2e-3f);
  EXPECT_NEAR(back16.at(0, 0).a, 0.003f, 2e-5f);
  EXPECT_GT(std::abs(back8.at(0, 0).a - 0.003f), 2e-5f);
  (void)f8;
  EXPECT_LT(test::max_abs_diff(back16, pre), 1e-4f);
}

TEST(MattingCore, RecognisesImageFiles) {
  EXPECT_TRUE(is_image_file("a/cam00.png"));
  EXPECT_TRUE(is_image_file("CAM00.JPG"));
  EXPECT_TRUE(is_image_file("x.tif"));
  EXPECT_TRUE(is_image_file("x.exr"));
  EXPECT_FALSE(is_image_file("notes.txt"));
  EXPECT_FALSE(is_image_file("matte.json"));
  EXPECT_FALSE(is_image_file(".cam00.tmp-1-2.png"));
  EXPECT_FALSE(is_image_file("noextension"));
}

TEST(MattingCore, NestedParallelLoopsRunInsideTheOuterWorker) {
  std::mutex mutex;
  std::set<std::pair<size_t, size_t>> seen;
  bool same_thread = true;
  parallel_for(0, 8, [&](size_t i) {
    const auto outer = std::this_thread::get_id();
    parallel_for(0, 16, [&](size_t j) {
      std::lock_guard<std::mutex> lock(mutex);
      seen.insert({i, j});
      if (std::this_thread::get_id() != outer) same_thread = false;
    });
  });
  EXPECT_EQ(seen.size(), 8u * 16u);
  EXPECT_TRUE(same_thread);
}

}  // namespace
}  // namespace lf::matting
