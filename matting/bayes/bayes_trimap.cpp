// The automatic trimap of the Bayes matting, from the plate difference in units of the noise.
//
// Per pixel z² = mean over channels of (C − B)² / (var C + var B), 1 on average where only
// noise differs. "Significant" is z > background_sigmas (isolated pixels, which noise makes
// about once in 10⁵, are dropped) or the 5×5 mean of z² above (background_sigmas / 2)² (faint
// soft regions: hair at a few percent α). The significant mask is closed (radius close_radius)
// and its holes filled: the object. Background is what lies farther than background_margin
// from the object, so soft edges and foreground that matches the plate inside the object stay
// unknown; foreground is farther than foreground_margin from the object's outside (a soft
// edge's width, which the noise does not tell) and than hole_margin from any insignificant
// pixel. A difference far above the noise says α > 0, never α = 1: only the shape does.
#include "bayes_trimap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "bayes_morph.hpp"
#include "lf/error.hpp"
#include "lf/matting.hpp"

namespace lf::matting {

namespace {

using bayes::kClip;

// Mean of v over the (2r+1)² box around each pixel, over the pixels inside the image.
std::vector<double> box_mean(const std::vector<double>& v, int width, int height, int r) {
  const size_t w1 = size_t(width) + 1;
  std::vector<double> sum(w1 * (size_t(height) + 1), 0.0);
  for (int y = 0; y < height; ++y) {
    double row = 0.0;
    for (int x = 0; x < width; ++x) {
      row += v[size_t(y) * size_t(width) + size_t(x)];
      sum[(size_t(y) + 1) * w1 + size_t(x) + 1] = sum[size_t(y) * w1 + size_t(x) + 1] + row;
    }
  }
  std::vector<double> out(v.size());
  for (int y = 0; y < height; ++y) {
    const int y0 = std::max(0, y - r), y1 = std::min(height, y + r + 1);
    for (int x = 0; x < width; ++x) {
      const int x0 = std::max(0, x - r), x1 = std::min(width, x + r + 1);
      const double s = sum[size_t(y1) * w1 + size_t(x1)] - sum[size_t(y0) * w1 + size_t(x1)] -
                       sum[size_t(y1) * w1 + size_t(x0)] + sum[size_t(y0) * w1 + size_t(x0)];
      out[size_t(y) * size_t(width) + size_t(x)] = s / double((y1 - y0) * (x1 - x0));
    }
  }
  return out;
}

}  // namespace

namespace bayes {

std::vector<double> plate_z2(const Image& image, const Image& plate, const NoiseModel& noise) {
  const size_t n = image.pixels.size();
  std::vector<double> z2(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double q = 0.0;
    int channels = 0;
    for (int c = 0; c < 3; ++c) {
      const float a = image.pixels[i][c], b = plate.pixels[i][c];
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      if (a >= kClip && b >= kClip) continue;  // both clipped: the difference says nothing
      const double var = std::max(noise.variance(c, a) + noise.variance(c, b), 1e-12);
      const double d = double(a) - double(b);
      q += d * d / var;
      ++channels;
    }
    z2[i] = channels > 0 ? q / channels : 0.0;
  }
  return z2;
}

AutoTrimap automatic_trimap(const Image& image, const Image& plate, const NoiseModel& noise,
                            const BayesOptions& options, const std::vector<uint8_t>* array) {
  if (image.width != plate.width || image.height != plate.height) {
    throw Error("image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                " but its plate is " + std::to_string(plate.width) + "x" +
                std::to_string(plate.height));
  }
  const int w = image.width, h = image.height;
  const size_t n = size_t(w) * size_t(h);
  AutoTrimap out;
  out.trimap = Trimap(w, h, Trimap::kBackground);
  out.object.assign(n, 0);
  Trimap& trimap = out.trimap;
  if (n == 0) return out;

  const std::vector<double> z2 = plate_z2(image, plate, noise);

  const double tb2 = options.background_sigmas * options.background_sigmas;
  const double tf2 = options.foreground_sigmas * options.foreground_sigmas;
  const std::vector<double> faint = box_mean(z2, w, h, 2);
  std::vector<uint8_t> significant(n, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      if (faint[i] > 0.25 * tb2) {
        significant[i] = 1;
        continue;
      }
      if (z2[i] <= tb2) continue;
      bool neighbour = z2[i] > tf2;  // a strong single pixel stands on its own
      for (int dy = -1; dy <= 1 && !neighbour; ++dy) {
        for (int dx = -1; dx <= 1 && !neighbour; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          neighbour = z2[size_t(yy) * size_t(w) + size_t(xx)] > tb2;
        }
      }
      significant[i] = neighbour ? 1 : 0;
    }
  }
  // A 1-pixel-wide image has no isolated-pixel test worth the name: keep its raw threshold.
  if (w == 1 || h == 1) {
    for (size_t i = 0; i < n; ++i) significant[i] = significant[i] || z2[i] > tb2 ? 1 : 0;
  }

  std::vector<uint8_t> object = significant;
  if (options.close_radius > 0.0) {
    object = erode(dilate(significant, w, h, options.close_radius), w, h, options.close_radius);
    for (size_t i = 0; i < n; ++i) object[i] = object[i] || significant[i] ? 1 : 0;
  }
  object = fill_holes(object, w, h);

  // Ambiguous pixels (issue 23): a region that matches the plate, enclosed by the object, whose
  // every neighbour differs from the plate strongly (above foreground_sigmas: opaque object, not
  // hair) and which lies deeper in the object than foreground_margin. Such a patch may be a hole
  // showing the plate or a part of the object of the plate's colour, and one image cannot tell
  // them apart (the other cameras of an array can: a hole shows the plate moving with the plate).
  // What surrounds it decides: it is the object. Regions in hair, or open to the background,
  // are left to the solve.
  // Deep in the object: farther than foreground_margin from its outside (the foreground label's
  // first condition too).
  const std::vector<uint8_t> inside = erode(object, w, h, options.foreground_margin);
  out.ambiguous.assign(n, 0);
  {
    std::vector<uint8_t> seen(n, 0);
    std::vector<size_t> stack, members;
    for (size_t start = 0; start < n; ++start) {
      if (seen[start] || !object[start] || z2[start] > tb2) continue;
      // One 4-connected region of object pixels that match the plate.
      members.clear();
      stack.assign(1, start);
      seen[start] = 1;
      bool enclosed = true;
      size_t rim = 0, strong = 0;
      while (!stack.empty()) {
        const size_t i = stack.back();
        stack.pop_back();
        members.push_back(i);
        if (!inside[i]) enclosed = false;
        const int x = int(i % size_t(w)), y = int(i / size_t(w));
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) {
            enclosed = false;
            continue;
          }
          const size_t j = size_t(ny[k]) * size_t(w) + size_t(nx[k]);
          if (object[j] && z2[j] <= tb2) {
            if (!seen[j]) {
              seen[j] = 1;
              stack.push_back(j);
            }
            continue;
          }
          ++rim;
          if (object[j] && z2[j] > tf2) ++strong;
        }
      }
      if (enclosed && rim > 0 && double(strong) >= 0.9 * double(rim)) {
        for (size_t i : members) out.ambiguous[i] = 1;
      }
    }
  }
  // The other cameras' evidence (bayes_array.cpp) overrides what this image cannot tell: a hole
  // is background, object of the plate's colour foreground.
  std::vector<uint8_t> hole(n, 0);
  if (array) {
    LF_CHECK(array->size() == n, "automatic_trimap: array labels of another size");
    for (size_t i = 0; i < n; ++i) {
      if ((*array)[i] == uint8_t(ArrayLabel::Hole) && object[i] && z2[i] <= tb2) {
        hole[i] = 1;
        out.ambiguous[i] = 0;
      } else if ((*array)[i] == uint8_t(ArrayLabel::Object) && object[i]) {
        out.ambiguous[i] = 1;
      }
    }
  }
  const std::vector<uint8_t> near = dilate(object, w, h, std::max(options.background_margin, 0.0));

  std::vector<uint8_t> inside_clear(n, 0);
  // Foreground: deep inside the object and clear of every pixel that matches the plate but is
  // not ambiguous (a hole's edge is soft); ambiguous pixels are foreground too.
  std::vector<uint8_t> matches(n, 0);
  for (size_t i = 0; i < n; ++i) matches[i] = z2[i] > tb2 || out.ambiguous[i] ? 0 : 1;
  const std::vector<float> to_match = distance_to(matches, w, h);
  for (size_t i = 0; i < n; ++i) {
    inside_clear[i] = inside[i] && double(to_match[i]) > options.hole_margin ? 1 : 0;
  }
  for (size_t i = 0; i < n; ++i) {
    trimap.label[i] = hole[i]                               ? Trimap::kBackground
                      : inside_clear[i] || out.ambiguous[i] ? Trimap::kForeground
                      : near[i]                             ? Trimap::kUnknown
                                                            : Trimap::kBackground;
  }
  out.object = std::move(object);
  return out;
}

}  // namespace bayes

Trimap trimap_from_plate(const Image& image, const Image& plate, const NoiseModel& noise,
                         const BayesOptions& options) {
  return bayes::automatic_trimap(image, plate, noise, options, nullptr).trimap;
}

}  // namespace lf::matting
