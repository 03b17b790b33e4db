// Matting against known backgrounds: a camera image of an object in front of a background, and
// a clean plate of that background from the same camera, become a foreground colour F and an
// alpha per pixel, so the object composites over anything else.
//
// Model (linear light, per pixel p):   C(p) = α(p)·F(p) + (1 − α(p))·B(p) + noise
// with C the image, B the plate. Three methods:
//  - Bayes:          B fixed to the plate (known-background Bayesian matting, after Chuang,
//                    Curless, Salesin and Szeliski 2001): a foreground prior from the
//                    neighbourhood, alternating F and α solves, from the known regions inward.
//  - Triangulation:  the same object over two different plates (Smith and Blinn 1996): the exact
//                    per-pixel least squares; the ground truth of the tests.
//  - Difference:     keying on the plate difference; the simple baseline.
//
// All images are lf::Image (linear light). Inputs are opaque photographs: their alpha is
// ignored. Solves run in double precision; no result ever holds NaN or Inf, α ∈ [0, 1], and
// F ∈ [0, 1] per channel.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lf/image.hpp"
#include "lf/lightfield.hpp"

namespace lf::matting {

// What a method decided for a pixel; the summary counts them.
enum class PixelState : uint8_t {
  Background = 0,      // α = 0 by the trimap (known background)
  Foreground = 1,      // α = 1 by the trimap (known foreground)
  Solved = 2,          // an unknown pixel, solved
  IllConditioned = 3,  // an unknown pixel where ‖F − B‖ is within a few σ: α from the prior
};

// The result of a method: straight (not premultiplied) linear foreground colour and alpha.
struct Matte {
  int width = 0;
  int height = 0;
  std::vector<float> alpha;           // [0, 1]
  std::vector<glm::vec3> foreground;  // straight linear F, [0, 1]; 0 where α = 0
  std::vector<PixelState> state;

  Matte() = default;
  Matte(int w, int h);
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

// Premultiplied RGBA (αF, α): what ingest reads and the renderer composites.
Image matte_to_image(const Matte& matte);
// The matte composited over a background image of the same size, in linear light (opaque).
Image composite_over(const Matte& matte, const Image& background);

// A trimap: per pixel background (0), foreground (255) or unknown (anything else; 128 written).
// On disk a single-channel (or grey RGB) 8-bit image, black / white / grey.
struct Trimap {
  static constexpr uint8_t kBackground = 0;
  static constexpr uint8_t kForeground = 255;
  static constexpr uint8_t kUnknown = 128;
  int width = 0;
  int height = 0;
  std::vector<uint8_t> label;

  Trimap() = default;
  Trimap(int w, int h, uint8_t fill = kUnknown);
  bool unknown(size_t i) const { return label[i] != kBackground && label[i] != kForeground; }
};
// Reads a trimap; lf::Error naming the file if it cannot be read. Values < 64 are background,
// > 191 foreground, the rest unknown.
Trimap read_trimap(const std::filesystem::path& file);
void write_trimap(const std::filesystem::path& file, const Trimap& trimap);

// Camera noise, per channel, in linear light: the variance of one image's pixel of linear
// intensity I is sigma² + gain·I (a Poisson–Gaussian model: read noise and shot noise). The
// image and its plate are taken to have the same model, independently drawn.
struct NoiseModel {
  glm::dvec3 sigma{0.0};
  glm::dvec3 gain{0.0};
  size_t samples = 0;     // pixels the estimate rests on (0 when given by the user)
  bool measured = false;  // false: given with --noise
  double variance(int channel, double intensity) const {
    return sigma[channel] * sigma[channel] + gain[channel] * std::max(intensity, 0.0);
  }
};

// --- Bayes ---------------------------------------------------------------------------------

struct BayesOptions {
  // Noise: measured from the pixels where image and plate agree unless given here (σ of one
  // image, linear light, the same for all channels).
  std::optional<double> noise;
  // Automatic trimap thresholds, in units of the plate difference's measured σ: a pixel whose
  // difference is below `background_sigmas` is background unless it is near foreground; above
  // `foreground_sigmas` (and away from background) foreground; the rest unknown. (The Bayes
  // trimap: above background_sigmas is significant, above foreground_sigmas significant even
  // as a single isolated pixel; foreground is decided by the shapes below.)
  double background_sigmas = 3.0;
  double foreground_sigmas = 12.0;
  // The automatic trimap's shapes, in pixels: gaps in the significant difference narrower than
  // twice `close_radius` are closed and the holes it then encloses filled: the object. Regions
  // inside it that match the plate (holes, or foreground of the plate's colour) are unknown,
  // never background. Background is only farther than `background_margin` from the object;
  // foreground only farther than `foreground_margin` from the object's outside (soft edges are
  // about that wide) and farther than `hole_margin` from any pixel below background_sigmas.
  double close_radius = 4.0;
  double background_margin = 6.0;
  double foreground_margin = 7.0;
  double hole_margin = 1.5;
  // The neighbourhood: a square window of this side (odd), grown when it holds too few samples.
  int window = 15;
  double gaussian_sigma = 2.5;  // the α²·Gaussian sample weights' spatial falloff, pixels
  int min_samples = 10;
  int max_clusters = 3;     // Orchard–Bouman splits of the foreground samples
  int iterations = 20;      // alternating F/α solves per pixel at most
  double tolerance = 1e-5;  // stop when α changes by less
  // ‖F − B‖ below this many σ (of the pixel's noise) makes the α step ill-conditioned.
  double ill_conditioned_sigmas = 3.0;
  // The α prior: a Gaussian of this standard deviation around the neighbourhood's mean α
  // (0 outside the automatic trimap's object). It decides α where ‖F − B‖ is small and
  // picks among clusters that explain C equally well.
  double alpha_prior_sigma = 0.4;
  // With the automatic trimap every unknown pixel is solved twice: first with the prior above
  // (its partial pixels next to the foreground grow the solved region), then, inward again,
  // with a prior as narrow as the spread of the neighbours' α, down to this.
  double coherent_prior_sigma = 0.1;
  // Propagation: after the per-pixel solves, the unknown pixels' α together under the matting
  // Laplacian (Levin et al.), the per-pixel α a data term of up to this weight where the plate
  // decides it well and none where it does not (image ≈ plate): there α follows its
  // surroundings. 0 (the default) leaves it out: measured with 10 (`lfedit bench matte --suite
  // hard`, the README), it gained 0.3 dB of composite PSNR for 3% more SAD and a third more
  // time.
  double propagation_weight = 0.0;
};

struct MatteStats {
  size_t pixels = 0;
  size_t unknown = 0;          // pixels the method had to solve
  size_t ill_conditioned = 0;  // of those, α from the prior
  size_t saturated = 0;        // pixels with a channel clipped in the image or plate
  NoiseModel noise;
  double seconds = 0.0;
};

// Estimates the noise model from image and plate (pixels where they agree). lf::Error when the
// sizes differ.
NoiseModel estimate_noise(const Image& image, const Image& plate);

// The automatic trimap from the plate difference (thresholds in units of the noise).
Trimap trimap_from_plate(const Image& image, const Image& plate, const NoiseModel& noise,
                         const BayesOptions& options);

// What the other cameras of an array say of a pixel the image alone cannot decide (one that
// matches its plate inside the object): array_evidence below.
enum class ArrayLabel : uint8_t {
  None = 0,    // not such a pixel, or the array cannot tell either
  Hole = 1,    // it shows the plate: in the other views no surface in the object's depth
               // range has its colour
  Object = 2,  // object of the plate's colour: the other views see the same colour at one
               // depth in the range, and there it differs from their plates
};

// Known-background Bayesian matting. `trimap`: a user trimap (else automatic). `array`: per
// pixel an ArrayLabel (array_evidence) that the automatic trimap follows: a hole is background,
// an Object pixel foreground (ignored with a user trimap). lf::Error when sizes differ.
Matte matte_bayes(const Image& image, const Image& plate, const BayesOptions& options,
                  const Trimap* trimap = nullptr, MatteStats* stats = nullptr,
                  const std::vector<uint8_t>* array = nullptr);

// --- Camera arrays -------------------------------------------------------------------------

// The views of a rectified array (all of one size, on the ST rectangle of `layout`, in its
// row-major order), each with its own plate, and the array's geometry.
struct ArrayOptions {
  // The object's depth range, metres from the camera plane; unset: estimated by a plane sweep
  // of the clearly foreground pixels of the central views (lf::Error when they have too little
  // texture to say, naming --depth).
  std::optional<double> near, far;
  int window = 5;  // the photo-consistency window's side, pixels (odd)
  // Views compared with each view: all others up to this many, else this many spread over the
  // distances.
  int max_views = 8;
  bool quiet = true;  // false: progress on a terminal (pixels swept of all)
};

struct ArrayViewCounts {
  size_t candidates = 0;  // pixels inside the object that match the plate
  size_t object = 0;      // of those, labelled Object
  size_t hole = 0;        // labelled Hole
};

struct ArrayEvidence {
  std::vector<std::vector<uint8_t>> labels;  // per view, per pixel an ArrayLabel
  std::vector<ArrayViewCounts> counts;
  double near = 0.0, far = 0.0;  // the depth range swept, metres
  bool estimated = false;        // the range was estimated (not given)
  double seconds = 0.0;
};

// The array's evidence on every view's pixels that match their plate inside the object (the
// automatic trimap's object, deeper than foreground_margin): a plane sweep over the object's
// depth range compares the pixel's window with the other views' windows where a surface at that
// depth would appear (their images bilinear, differences in units of both noises plus half a
// pixel of the local gradient; the best half of the views, for occlusions). Object: at the best
// depth the views agree, and in at least a quarter of them (one at least) an agreeing view's
// pixel differs from its plate. Hole: no depth in the range comes near agreement, or depths
// behind it (the wall's) explain the pixel clearly better and the views agreeing there all see
// their plate. Otherwise None (a wall of one colour, say: nothing moves against it). A
// connected region of such pixels of which a fifth is decided takes the label of 90% of those
// decided. Noise as matte_bayes measures it (options.noise if given). lf::Error when views or
// plates differ in size or count from the layout, or there is only one view.
ArrayEvidence array_evidence(const std::vector<const Image*>& images,
                             const std::vector<const Image*>& plates, const LightFieldInfo& layout,
                             const BayesOptions& bayes, const ArrayOptions& options);

// --- Triangulation -------------------------------------------------------------------------

// The same object over two plates: image1 over plate1, image2 over plate2 (all one size).
// Per pixel the least-squares α and F of the 6 equations in 4 unknowns. Where the plates agree
// (‖B1 − B2‖ within the noise) α is ill-conditioned: counted, and taken from the difference.
Matte matte_triangulation(const Image& image1, const Image& plate1, const Image& image2,
                          const Image& plate2, MatteStats* stats = nullptr);

// --- Difference keying ---------------------------------------------------------------------

struct DifferenceOptions {
  std::optional<double> noise;  // as BayesOptions::noise
  // α rises linearly from 0 at `low_sigmas` to 1 at `high_sigmas` of plate difference.
  double low_sigmas = 3.0;
  double high_sigmas = 12.0;
};
Matte matte_difference(const Image& image, const Image& plate, const DifferenceOptions& options,
                       MatteStats* stats = nullptr);

// --- Errors against ground truth (Rhemann et al., CVPR 2009) --------------------------------

struct MatteErrors {
  double sad = 0.0;       // sum |α − α*|, in thousands (as alphamatting.com reports)
  double mse = 0.0;       // mean (α − α*)²
  double gradient = 0.0;  // sum (|∇α| − |∇α*|)² of Gaussian-derivative gradients, thousands
  double connectivity = 0.0;  // sum (φ − φ*) weighted differences, thousands
  size_t pixels = 0;          // pixels evaluated
};
// Over the pixels where `region` is unknown (all pixels when region is null).
MatteErrors matte_errors(const std::vector<float>& alpha, const std::vector<float>& truth,
                         int width, int height, const Trimap* region = nullptr);

}  // namespace lf::matting
