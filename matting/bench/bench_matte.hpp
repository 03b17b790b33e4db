// The matting benchmark (`lfedit bench matte`): every method on the standard composites
// (matting_synth.hpp), each matte's Rhemann et al. errors against the truth, seconds per
// megapixel, and the PSNR of the matte composited over a new background; OpenCV's
// cv::alphamat::infoFlow (Aksoy et al., a natural-image method: no plate) as the peer, given a
// trimap made from the truth. Private to the lfedit program and the tests (lf_matting_bench).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lf/matting.hpp"

namespace lf::matting {

// The trimap a user would draw from the truth: background where α* = 0, foreground where
// α* = 1, unknown elsewhere, and the unknown band then grown by `dilate` pixels (every pixel
// within Euclidean distance `dilate` of an unknown pixel is unknown).
Trimap trimap_from_truth(const std::vector<float>& truth, int width, int height, int dilate);

// cv::alphamat::infoFlow on `image` (sent as 8-bit linear BGR: round(255·v), where the
// compositing equation holds) and `trimap` (0/128/255):
// α per pixel (code / 255; the trimap's known pixels exactly 0 or 1). lf::Error when the
// sizes differ.
std::vector<float> infoflow_alpha(const Image& image, const Trimap& trimap);

enum class BenchMethod { Difference, Triangulation, Bayes, InfoFlow };
const char* bench_method_name(BenchMethod m);

struct BenchMatteOptions {
  std::filesystem::path data;  // folder of GT*.png (photographs beside it, as in synth)
  double scale = 0.5;          // the mattes downscaled by this (area average)
  std::vector<BenchMethod> methods{BenchMethod::Difference, BenchMethod::Triangulation,
                                   BenchMethod::Bayes, BenchMethod::InfoFlow};
  bool sweep = true;          // Bayes also with window 15/41, clusters 1/3, iterations 5
  int trimap_dilate = 3;      // infoFlow's trimap: the truth's unknown band grown by this (px)
  uint32_t seed = 1;          // noise seed of the composites
  std::filesystem::path out;  // folder for bench_matte.md, .csv and .png; empty: none
  bool quiet = false;
};

// --- the hard suite (issue 23): `lfedit bench matte --suite hard` -----------------------------

// One method on one composite of hard_composites(): errors split by the truth's regions.
struct HardMatteRow {
  std::string method;           // "lfedit" (matte_bayes, defaults), "propagate" (with
                                // propagation_weight 10), "difference", "infoflow"
  std::string image;            // "GT01-dark"
  std::string kind;             // "dark", "flipped", "palette"
  double plate_match = 0.0;     // share of the object within 0.05 of the plate (0..1)
  double sad = 0.0;             // thousands, every pixel
  double sad_foreground = 0.0;  // where α* = 1
  double sad_background = 0.0;  // where α* = 0
  double sad_mixed = 0.0;       // where 0 < α* < 1
  double psnr_db = 0.0;         // the matte over the flat new background against the truth's
  double seconds = 0.0, seconds_per_mpix = 0.0;
};

struct HardMatteOptions {
  std::filesystem::path data;  // ../shared/data
  double scale = 0.4;          // alphamatting_gt's mattes scaled by this
  int trimap_dilate = 7;       // infoFlow's true trimap grown by this (a 15×15 square's reach)
  bool infoflow = true;        // also run infoFlow (the slowest by far)
  bool propagate = true;       // also run lfedit with propagation
  uint32_t seed = 1;
  bool quiet = false;
};

// The difference-keying baseline of the issue: α = clip(‖C − P‖₂ / 0.12) on the sRGB values,
// F = C where α > 0.
Matte difference_key_srgb(const Image& image, const Image& plate, double full = 0.12);
// The foreground colour a known plate gives for α: F = clip((C − (1 − α)B) / α), 0 where α = 0.
Matte matte_from_alpha(const std::vector<float>& alpha, const Image& image, const Image& plate);
// Every method on every composite of the hard set.
std::vector<HardMatteRow> bench_matte_hard_rows(const HardMatteOptions& options);
// The table: per image and method, then the medians and the targets, met or not.
std::string bench_matte_hard(const std::vector<HardMatteRow>& rows);

// --- the array suite (issue 23): `lfedit bench matte --suite array` --------------------------

// One view of an array capture (matting_capture.hpp: a flat object with a real hole and a
// plate-coloured patch before a wall), matted alone ("single": matte_bayes, defaults) or with
// the array's evidence ("array").
struct ArrayMatteRow {
  std::string capture;  // "3x3 photographs", "1x5 procedural"
  std::string method;   // "single", "array"
  int view = 0;
  double sad = 0.0, sad_foreground = 0.0, sad_background = 0.0, sad_mixed = 0.0;
  double psnr_db = 0.0;      // over the flat new background (linear 0.18, 0.45, 0.8)
  double hole_alpha = 0.0;   // mean α 2 px inside the hole (truth 0)
  double patch_alpha = 0.0;  // mean α 2 px inside the patch (truth 1)
  double seconds = 0.0;      // array: its share of the evidence's time included
};
struct ArraySuiteOptions {
  std::filesystem::path data;  // the photographs (../shared/data); procedural without
  int size = 240;              // view side
  bool quiet = false;
};
std::vector<ArrayMatteRow> bench_matte_array_rows(const ArraySuiteOptions& options);
std::string bench_matte_array(const std::vector<ArrayMatteRow>& rows);

// One matte of one image.
struct BenchMatteRow {
  BenchMethod method = BenchMethod::Difference;
  std::string config;     // "-" or the Bayes settings ("w25 k5 it20")
  std::string image;      // "GT01"
  bool hard = false;      // the composite's plate shares the foreground's colours
  MatteErrors errors;     // over every pixel
  double band_sad = 0.0;  // SAD over the true trimap's unknown band (infoFlow's trimap)
  double seconds = 0.0;
  double seconds_per_mpix = 0.0;
  double psnr_db = 0.0;  // composite over the new background vs the truth's; NaN for infoFlow
  size_t ill_conditioned = 0;
};

// Runs the benchmark: the rows, one per method configuration and image.
std::vector<BenchMatteRow> bench_matte_rows(const BenchMatteOptions& options);
// The table: every row, then the medians per method configuration; with options.out, the same
// as markdown (bench_matte.md), the rows as CSV (bench_matte.csv) and, through gnuplot, the
// median errors against seconds per megapixel (bench_matte.png; skipped, and said so, without
// gnuplot).
std::string bench_matte(const BenchMatteOptions& options);

// lfedit bench matte [...]: the arguments after "matte".
int run_bench_matte(const std::vector<std::string>& args);
extern const char* const kBenchMatteUsageText;

}  // namespace lf::matting
