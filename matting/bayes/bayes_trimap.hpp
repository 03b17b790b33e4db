// The automatic trimap with what the solve also wants: the object mask it was made from.
#pragma once

#include <cstdint>
#include <vector>

#include "lf/matting.hpp"

namespace lf::matting::bayes {

// A channel at or above this is clipped (the sensor's white): where the image or the plate is
// clipped, their difference says nothing of α.
inline constexpr double kClip = 0.999;

struct AutoTrimap {
  Trimap trimap;
  // The significant plate difference, closed, its holes filled: where the object may be. An
  // unknown pixel outside it (in the background margin) has no evidence of foreground, so its
  // α prior is 0; inside, the neighbourhood's mean α.
  std::vector<uint8_t> object;
  // Ambiguous (issue 23): a region matching the plate within the noise, deep in the object and
  // ringed by strong differences, which may as well be object of the plate's colour as a hole.
  // Its surroundings decide: the trimap calls it foreground (the propagation gives any of it
  // that is solved again no data term).
  std::vector<uint8_t> ambiguous;
};

// z² per pixel: the mean over the channels of (C − B)² / (var C + var B) (1 on average where
// only noise differs); channels clipped in both say nothing.
std::vector<double> plate_z2(const Image& image, const Image& plate, const NoiseModel& noise);

// `array`: per pixel an ArrayLabel from the other cameras (array_evidence), or null.
AutoTrimap automatic_trimap(const Image& image, const Image& plate, const NoiseModel& noise,
                            const BayesOptions& options, const std::vector<uint8_t>* array);

}  // namespace lf::matting::bayes
