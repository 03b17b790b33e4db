// Spatially coherent α over the unknown pixels (issue 23): the closed-form matting Laplacian of
// Levin, Lischinski and Weiss (each 3×3 window's α an affine function of its colours) as the
// smoothness term, the per-pixel solve's α as a data term weighted by how well the plate decides
// it there, the trimap's known pixels fixed. Where a pixel's colour matches what could be behind
// it, the data term is 0 and α comes from what surrounds it along the image's colour lines.
#pragma once

#include <cstdint>
#include <vector>

#include "lf/image.hpp"

namespace lf::matting::bayes {

struct PropagateOptions {
  double epsilon = 1e-5;     // the windows' colour-covariance regulariser (sRGB-encoded units²)
  int max_iterations = 400;  // conjugate-gradient iterations at most
  double tolerance = 1e-5;   // stop when the residual falls below this (relative to the rhs)
};

struct PropagateStats {
  size_t unknown = 0;     // pixels solved
  int iterations = 0;     // conjugate-gradient iterations taken
  double residual = 0.0;  // the final relative residual
};

// Minimises Σ_windows αᵀL_wα + Σ_i weight_i (α_i − alpha_i)² over the pixels with unknown_i != 0,
// the others fixed at alpha_i; writes the result into alpha (clamped to [0, 1]; a non-finite
// result keeps the input). `weight` per pixel, ≥ 0 (0: no data term). Double precision; memory
// about 100 bytes per unknown pixel; all cores. The image's colours are taken sRGB-encoded.
PropagateStats propagate_alpha(const Image& image, const std::vector<uint8_t>& unknown,
                               const std::vector<double>& weight, std::vector<float>& alpha,
                               const PropagateOptions& options = {});

}  // namespace lf::matting::bayes
