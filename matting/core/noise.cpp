// The camera noise model from an image and its plate: where the two agree, their difference is
// noise alone, with variance var(I) + var(B) = 2·(σ² + gain·I) per channel.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "lf/error.hpp"
#include "lf/matting.hpp"
#include "matte_checks.hpp"

namespace lf::matting {

namespace {

// Pixels clipped at either end of the range carry no noise to measure.
bool clipped(float v) { return v <= 0.0f || v >= 0.999f; }
// A channel whose image and plate values both carry their noise: finite and not clipped.
bool usable(float a, float b) {
  return std::isfinite(a) && std::isfinite(b) && !clipped(a) && !clipped(b);
}

// The noise floor, about one 8-bit sRGB step near black: below this no 8-bit camera image is
// measured (a noise-free
// synthetic image measures 0, and σ = 0 would make every difference infinitely significant).
constexpr double kMinSigma = 3e-4;
// The assumption where nothing agrees (an image that is all foreground, a 1x1 image): the
// quantisation noise of an 8-bit sRGB image near white, about 0.26% of full scale.
constexpr double kDefaultSigma = 0.0026;
constexpr size_t kMinSamples = 16;

}  // namespace

NoiseModel estimate_noise(const Image& image, const Image& plate) {
  detail::check_same_size(image, "image", plate, "its plate");
  NoiseModel model;
  model.measured = true;

  // 4×4 blocks of the difference D = C − B, per channel: where the block shows background,
  // D is noise alone and its variance (about its own mean) is the noise's; where it shows the
  // object, texture adds variance, but a smooth offset does not. Blocks are binned by the plate's
  // sRGB-encoded intensity (a camera's noise follows its encoding: far less in linear light in
  // the shadows than in the highlights), and in each bin the 5% quantile of the blocks'
  // variances (of a χ² with 15 degrees of freedom: 0.484 of the mean) is the first estimate.
  // Unlike a quantile of |D| per pixel, it holds where the object covers most of the frame,
  // or differs from the plate by a smooth offset (a dark object on a dark wall).
  constexpr int kBins = 16;
  constexpr int kBlock = 4;
  const auto bin_of_level = [](float linear) {
    return std::clamp(int(linear_to_srgb(linear) * kBins), 0, kBins - 1);
  };
  constexpr double kQuantile = 0.05, kQuantileOfMean = 0.484;
  struct Block {
    size_t x0, y0;
    std::array<double, 3> mean, var, level;
    std::array<int, 3> bin;
  };
  std::vector<Block> blocks;
  const int bw = image.width / kBlock, bh = image.height / kBlock;
  blocks.reserve(size_t(std::max(bw, 0)) * size_t(std::max(bh, 0)));
  for (int by = 0; by < bh; ++by) {
    for (int bx = 0; bx < bw; ++bx) {
      Block blk{size_t(bx * kBlock), size_t(by * kBlock), {}, {}, {}, {}};
      bool ok = true;
      for (int c = 0; c < 3 && ok; ++c) {
        double s = 0.0, s2 = 0.0, level = 0.0;
        for (int y = 0; y < kBlock && ok; ++y) {
          for (int x = 0; x < kBlock; ++x) {
            const float a = image.at(bx * kBlock + x, by * kBlock + y)[c];
            const float b = plate.at(bx * kBlock + x, by * kBlock + y)[c];
            if (!usable(a, b)) {
              ok = false;
              break;
            }
            const double d = double(a) - double(b);
            s += d;
            s2 += d * d;
            level += b;
          }
        }
        if (!ok) break;
        constexpr double m = kBlock * kBlock;
        blk.mean[c] = s / m;
        blk.var[c] = std::max(0.0, (s2 - s * s / m) / (m - 1.0));
        blk.level[c] = level / m;
        blk.bin[c] = bin_of_level(float(blk.level[c]));
      }
      if (ok) blocks.push_back(blk);
    }
  }
  // Per channel and bin: the difference's variance; bins with too few blocks take the
  // nearest bin's that has them.
  std::array<std::array<double, kBins>, 3> bin_var{};
  for (int c = 0; c < 3; ++c) {
    std::array<std::vector<double>, kBins> v, mean2;
    for (const Block& blk : blocks) {
      v[size_t(blk.bin[c])].push_back(blk.var[c]);
      mean2[size_t(blk.bin[c])].push_back(blk.mean[c] * blk.mean[c]);
    }
    std::array<bool, kBins> have{};
    for (int k = 0; k < kBins; ++k) {
      auto& list = v[size_t(k)];
      if (list.size() < 4) continue;
      have[size_t(k)] = true;
      std::vector<double> sorted = list;
      const size_t q = size_t(kQuantile * double(sorted.size() - 1));
      std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(q), sorted.end());
      double var = sorted[q] / kQuantileOfMean;
      // A low quantile of a mixture overstates the quiet blocks' variance when they are few
      // (the 5% quantile of a bin that is 10% background is its median): the mean of the
      // blocks below 2.5 times the estimate (the 99.9% point of χ²₁₅ / 15), four times,
      // settles on the quiet population.
      for (int round = 0; round < 4; ++round) {
        double sum = 0.0, n = 0.0;
        for (size_t j = 0; j < list.size(); ++j)
          if (list[j] <= 2.5 * var && mean2[size_t(k)][j] <= 9.0 * var / 16.0) {
            sum += list[j];
            n += 1.0;
          }
        if (n < 4.0) break;
        var = sum / n / 0.998;
      }
      bin_var[size_t(c)][size_t(k)] = var;
    }
    for (int k = 0; k < kBins; ++k) {
      if (have[size_t(k)]) continue;
      for (int d = 1; d < kBins; ++d) {
        if (k - d >= 0 && have[size_t(k - d)]) {
          bin_var[size_t(c)][size_t(k)] = bin_var[size_t(c)][size_t(k - d)];
          break;
        }
        if (k + d < kBins && have[size_t(k + d)]) {
          bin_var[size_t(c)][size_t(k)] = bin_var[size_t(c)][size_t(k + d)];
          break;
        }
      }
    }
  }
  // Each pixel's bin per channel, and whether every channel is usable.
  std::vector<std::array<int, 3>> bin_of(image.pixels.size());
  std::vector<uint8_t> ok_pixel(image.pixels.size(), 0);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      const float a = image.pixels[i][c], b = plate.pixels[i][c];
      if (!usable(a, b)) ok = false;
      bin_of[i][size_t(c)] = ok ? bin_of_level(b) : 0;
    }
    ok_pixel[i] = ok ? 1 : 0;
  }
  // The pixels' own view: in each bin the 25% quantile of |D| (0.3186 σ for a Gaussian). It is
  // too high where the object covers most of the bin, the blocks' too high where every block
  // holds some object (a picture of independent random pixels): the lower of the two.
  for (int c = 0; c < 3; ++c) {
    std::array<std::vector<float>, kBins> d;
    for (size_t i = 0; i < image.pixels.size(); ++i) {
      const float a = image.pixels[i][c], b = plate.pixels[i][c];
      if (!usable(a, b)) continue;
      d[size_t(bin_of_level(b))].push_back(std::abs(a - b));
    }
    for (int k = 0; k < kBins; ++k) {
      auto& list = d[size_t(k)];
      if (list.size() < 4 * kMinSamples) continue;
      const size_t q = list.size() / 4;
      std::nth_element(list.begin(), list.begin() + std::ptrdiff_t(q), list.end());
      const double sd = double(list[q]) / 0.3186;
      bin_var[size_t(c)][size_t(k)] = std::min(bin_var[size_t(c)][size_t(k)], sd * sd);
    }
  }
  // Trimmed refinement, per bin, over the pixels of blocks whose variance is the noise's (below
  // the 99.9% point of χ²₁₅ / 15, 2.5 times it, in every channel): keep those within 3σ of the
  // plate in every channel and measure again (a Gaussian cut at ±3σ keeps 97.33% of its
  // variance), twice. Object pixels that happen to come near the plate stay out with their block.
  // A bin's variance, never below the floor's (of a difference: twice one image's).
  const auto floored = [&](int c, int bin) {
    return std::max(bin_var[size_t(c)][size_t(bin)], 2.0 * kMinSigma * kMinSigma);
  };
  std::vector<uint8_t> quiet(image.pixels.size(), 0);
  for (const Block& blk : blocks) {
    bool noise_like = true;
    for (int c = 0; c < 3 && noise_like; ++c)
      noise_like = blk.var[c] <= 2.5 * floored(c, blk.bin[c]);
    if (!noise_like) continue;
    for (int y = 0; y < kBlock; ++y)
      for (int x = 0; x < kBlock; ++x)
        quiet[(blk.y0 + size_t(y)) * size_t(image.width) + blk.x0 + size_t(x)] = 1;
  }
  for (size_t i = 0; i < image.pixels.size(); ++i) ok_pixel[i] = ok_pixel[i] && quiet[i] ? 1 : 0;
  std::array<std::array<double, kBins>, 3> level{}, kept{};
  size_t count = 0;
  for (int round = 0; round < 2; ++round) {
    std::array<std::array<double, kBins>, 3> sum2{};
    level = {};
    kept = {};
    count = 0;
    for (size_t i = 0; i < image.pixels.size(); ++i) {
      if (!ok_pixel[i]) continue;
      bool agree = true;
      for (int c = 0; c < 3 && agree; ++c) {
        agree = std::abs(double(image.pixels[i][c]) - plate.pixels[i][c]) <
                3.0 * std::sqrt(floored(c, bin_of[i][size_t(c)]));
      }
      if (!agree) continue;
      ++count;
      for (int c = 0; c < 3; ++c) {
        const size_t k = size_t(bin_of[i][size_t(c)]);
        const double d = double(image.pixels[i][c]) - plate.pixels[i][c];
        sum2[size_t(c)][k] += d * d;
        level[size_t(c)][k] += plate.pixels[i][c];
        kept[size_t(c)][k] += 1.0;
      }
    }
    if (count < kMinSamples) break;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < kBins; ++k)
        if (kept[size_t(c)][size_t(k)] >= 8.0)
          bin_var[size_t(c)][size_t(k)] =
              sum2[size_t(c)][size_t(k)] / kept[size_t(c)][size_t(k)] / 0.9733;
  }
  model.samples = count >= kMinSamples ? count : 0;
  if (model.samples == 0) {
    model.sigma = glm::dvec3(kDefaultSigma);
    return model;
  }

  // The intensity dependence: var = a + b·I with a, b ≥ 0 (one image's: half the difference's)
  // by least squares over the bins, weighted by the pixels each kept, at their mean level.
  for (int c = 0; c < 3; ++c) {
    double w = 0, wx = 0, wy = 0, wxx = 0, wxy = 0;
    int bins = 0;
    for (int k = 0; k < kBins; ++k) {
      const double n = kept[size_t(c)][size_t(k)];
      if (n < 32.0) continue;
      const double x = level[size_t(c)][size_t(k)] / n, y = bin_var[size_t(c)][size_t(k)];
      w += n;
      wx += n * x;
      wy += n * y;
      wxx += n * x * x;
      wxy += n * x * y;
      ++bins;
    }
    if (!(w > 0.0)) {
      model.sigma[c] = kDefaultSigma;
      continue;
    }
    double a = wy / w, b = 0.0;
    const double det = w * wxx - wx * wx;
    if (bins >= 3 && det > 1e-12 * w * w) {
      b = (w * wxy - wx * wy) / det;
      a = (wy - b * wx) / w;
      if (b < 0.0) {  // noise does not fall with intensity: a constant
        b = 0.0;
        a = wy / w;
      } else if (a < 0.0) {  // pure shot noise through the origin
        a = 0.0;
        b = wxy / wxx;
      }
    }
    model.sigma[c] = std::max(std::sqrt(a / 2.0), kMinSigma);
    model.gain[c] = b / 2.0;
  }
  return model;
}

namespace detail {

void check_same_size(const Image& a, const std::string& a_name, const Image& b,
                     const std::string& b_name) {
  if (a.width != b.width || a.height != b.height) {
    throw Error(a_name + " is " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                " but " + b_name + " is " + std::to_string(b.width) + "x" +
                std::to_string(b.height));
  }
}

NoiseModel noise_model(const Image& image, const Image& plate, const std::optional<double>& given) {
  if (!given) return estimate_noise(image, plate);
  if (!(*given > 0.0) || !std::isfinite(*given)) {
    throw Error("noise: expected a σ > 0, got " + std::to_string(*given));
  }
  NoiseModel model;
  model.sigma = glm::dvec3(*given);
  model.measured = false;
  return model;
}

}  // namespace detail

}  // namespace lf::matting
