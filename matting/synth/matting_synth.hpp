// Synthetic matting problems with a known answer, for the matting tests, `lfedit bench matte`
// and the demo: a ground-truth alpha (alphamatting.com's training mattes, or any grey PNG) times
// a procedural, textured foreground over real background photographs, in linear light, with
// camera noise added to the image and (independently) to the plate, then rounded through 8-bit
// sRGB as a camera file would be.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <random>
#include <string>
#include <vector>

#include "lf/image.hpp"

namespace lf::matting {

struct CompositeOptions {
  double noise = 0.01;    // σ of the Gaussian noise, linear light, per channel and image
  bool quantize8 = true;  // round every image and plate through 8-bit sRGB
  uint32_t seed = 1;      // std::mt19937 seed of the noise
  // The noise added to the sRGB-encoded values instead (σ in code units / 255), as a camera's
  // JPEG or PNG carries it: far less in linear light in the shadows than in the highlights.
  bool noise_in_srgb = false;
};

struct Composite {
  std::string name;    // the alpha file's stem ("GT01") or the caller's choice
  Image image, plate;  // the object over plate 1, and plate 1 alone (opaque, linear)
  // The same object over a second, different plate (for triangulation), and that plate alone.
  Image image2, plate2;
  std::vector<float> alpha;           // the truth, row-major, [0, 1]
  std::vector<glm::vec3> foreground;  // the truth: straight linear F, every pixel
  Image new_background;               // another picture to composite the matte over
  Image truth_over_new;               // αF + (1 − α)·new_background, linear, noise-free
  bool hard = false;                  // the plate is made from the foreground's own colours
  std::string kind;                   // hard set: "dark", "flipped", "palette" or "plain"
  // The share of the object (α* ≥ 0.5) whose true F is within 0.05 (linear RGB, Euclidean) of
  // the plate behind it: where no single image can tell foreground from background.
  double plate_match = 0.0;
};

// Composes one problem of size w×h from an alpha of w·h values. Each picture is resized to w×h
// (centre-cropped to the aspect ratio, then area-averaged when shrinking, bilinear when
// growing); the composite C = αF + (1 − α)B is formed in linear light, noise of σ added
// independently to image, plate, image2 and plate2 (in that order, from one std::mt19937 seeded
// with options.seed), values clipped to [0, 1] as a sensor would, and, with quantize8, rounded
// through 8-bit sRGB (lf::linear_to_srgb8, then srgb8_to_linear_table). lf::Error when the
// alpha's size is not w·h or a picture is empty.
Composite make_composite(const std::vector<float>& alpha, int w, int h,
                         const Image& foreground_picture, const Image& background_picture,
                         const Image& background2_picture, const Image& new_background_picture,
                         const CompositeOptions& options);

// Reads a ground-truth alpha: a grey 8-bit PNG (RGB files: the green channel), alpha = code /
// 255 (not sRGB-decoded). lf::Error naming the file when it cannot be read.
std::vector<float> read_alpha_truth(const std::filesystem::path& file, int* w, int* h);

// Area-average (box filter with fractional overlaps) resampling of a single-channel image;
// bilinear along an axis that grows. Identity when the size is unchanged.
std::vector<float> resize_plane(const std::vector<float>& plane, int w, int h, int new_w,
                                int new_h);

// One composite per GT*.png in `gt_dir` (sorted by name; any number, any sizes), each alpha
// downscaled by `scale` ∈ (0, 1] (area average). Foregrounds are procedural (colourful,
// textured, different per composite); plates are real photographs found beside gt_dir
// (gt_dir/../hci/cotton/input_Cam0NN.png, gt_dir/../chessboard_stereo/leftNN.jpg; procedural
// pictures where those are absent). Every second composite (the 2nd, 4th, ...) is the hard
// case: its plate is the foreground picture mirrored left to right, so inside the object the
// image equals the plate along the mirror line and is close to it in places elsewhere. The
// second plate is the first with every linear channel moved by half the range (c ± 0.5), so
// ‖B1 − B2‖ = √3/2 everywhere. The noise seed of composite k is options.seed + k.
// lf::Error when the folder holds no GT*.png or scale is outside (0, 1].
std::vector<Composite> standard_composites(const std::filesystem::path& gt_dir, double scale,
                                           const CompositeOptions& options);

// The hard set (issue 23): composites like a studio's, where the plate shares the object's
// colours over much of it. Alphas: every alphamatting_gt/GT*.png of `data` (scaled by `scale`)
// and three synthetic ones of the same size class (hair-like strands round a core, a wide soft
// edge, an opaque shape with two real holes). Foregrounds: real photographs of `data` (the HCI
// views, the chessboard and Lytro shots; with Debian's opencv-doc installed, its sample
// photographs too), a different one per composite; procedural pictures where none is there.
// Each alpha is composited three times, each with its own plate:
//  - "dark":    a dark object on a dark wall: the foreground darkened to under 0.06 linear over
//               a band across it (30% of its height), the plate another photograph darkened to the
//               same range;
//  - "flipped": the plate is the foreground's photograph mirrored left to right;
//  - "palette": the plate is a mosaic of the foreground's own photograph (32-px tiles shuffled,
//               then blurred), so it carries the object's palette.
// Noise σ = options.noise on the encoded sRGB values of image and plate independently, 8-bit;
// the new background is flat linear (0.18, 0.45, 0.8). plate_match says how much of each
// object the plate matches. lf::Error when scale is outside (0, 1].
std::vector<Composite> hard_composites(const std::filesystem::path& data, double scale,
                                       const CompositeOptions& options);

// The synthetic alphas of the hard set, w×h: "strands", "soft" or "holes" (lf::Error for
// another name).
std::vector<float> synthetic_alpha(const std::string& name, int w, int h, uint32_t seed);

// The share of pixels with α ≥ 0.5 whose F is within `tolerance` (Euclidean, linear RGB) of B.
double plate_match_share(const std::vector<float>& alpha, const std::vector<glm::vec3>& foreground,
                         const Image& plate, double tolerance = 0.05);

// The pieces the sets are made of, for other synthetic problems (the array capture):
// The picture centre-cropped to the aspect ratio of w×h, then resampled to w×h (opaque);
// lf::Error naming `what` when it is empty.
Image fit_picture(const Image& picture, int w, int h, const char* what);
// A colourful, textured procedural picture, a function of the seed (where no photograph is).
Image procedural_picture(int w, int h, uint32_t seed);
// Camera noise: σ added in linear light (in_srgb: to the sRGB-encoded values), values clipped to
// [0, 1], with quantize8 rounded through 8-bit sRGB; alpha set to 1.
void add_noise(Image& image, double sigma, bool quantize8, std::mt19937& rng, bool in_srgb);
// The hard set's photographs under `data` (and opencv-doc's samples), those present, in a fixed
// order; empty when there are none.
std::vector<Image> hard_set_pictures(const std::filesystem::path& data);

}  // namespace lf::matting
