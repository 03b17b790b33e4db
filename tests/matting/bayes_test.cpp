// Known-background Bayesian matting (matting/bayes): synthetic composites with known answers
// (a soft disc over texture; the alphamatting.com GT mattes over real pictures where
// ../shared/data is present), the automatic trimap, and the numerical edge cases: foreground
// equal to the plate, exact 0/1 regions, a plate without foreground, clipped highlights, a
// uniform plate, 1×1 and 1×N images, a user trimap, thread-count independence.
// Developer aids (not used by CTest): LF_BAYES_DUMP=folder writes each GT problem's α, truth,
// states and error as PNG; the disabled GroundTruthReport runs all five composites, with
// LF_BAYES_SCALE (default 0.5), LF_BAYES_TRUE_TRIMAP=1 (give the truth's trimap) and
// LF_BAYES_OPTS (comma-separated option values, see the test) for tuning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bayes_propagate.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/matting.hpp"
#include "matting_synth.hpp"

namespace lf::matting {
namespace {

// --- A small composite maker (this file only) ---------------------------------------------

struct Problem {
  Image image, plate;            // 8-bit sRGB-quantised, noisy, linear in memory
  Image foreground, background;  // the clean pictures
  std::vector<float> alpha;      // the truth
  int width = 0, height = 0;
};

float quantise(float v) {
  return srgb8_to_linear_table()[linear_to_srgb8(std::clamp(v, 0.0f, 1.0f))];
}

// C = αF + (1 − α)B in linear light, N(0, σ) added to the image and independently to the plate,
// both quantised to 8-bit sRGB.
Problem compose(const std::vector<float>& alpha, const Image& f, const Image& b, double sigma,
                unsigned seed) {
  Problem out;
  out.width = f.width;
  out.height = f.height;
  out.alpha = alpha;
  out.foreground = f;
  out.background = b;
  out.image = Image(f.width, f.height);
  out.plate = Image(f.width, f.height);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, float(sigma));
  for (size_t i = 0; i < alpha.size(); ++i) {
    const float a = alpha[i];
    for (int c = 0; c < 3; ++c) {
      out.image.pixels[i][c] = quantise(a * f.pixels[i][c] + (1.0f - a) * b.pixels[i][c] + n(rng));
      out.plate.pixels[i][c] = quantise(b.pixels[i][c] + n(rng));
    }
    out.image.pixels[i].a = out.plate.pixels[i].a = 1.0f;
  }
  return out;
}

// A smooth procedural texture: a few random sinusoids per channel, in [lo, hi].
Image texture(int w, int h, unsigned seed, float lo = 0.05f, float hi = 0.9f, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Wave {
    double kx, ky, phase;
  };
  std::vector<Wave> waves[3];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 4; ++k)
      waves[c].push_back(
          {(u(rng) - 0.5) * 0.4 * scale, (u(rng) - 0.5) * 0.4 * scale, u(rng) * 6.283});
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Rgba p(1.0f);
      for (int c = 0; c < 3; ++c) {
        double s = 0.0;
        for (const Wave& wv : waves[c]) s += std::sin(wv.kx * x + wv.ky * y + wv.phase);
        p[c] = lo + (hi - lo) * float(0.5 + s / 8.0);
      }
      img.at(x, y) = p;
    }
  return img;
}

Image uniform(int w, int h, glm::vec3 c) { return Image(w, h, Rgba(c, 1.0f)); }

// A disc of radius r at (cx, cy) with a Gaussian-blurred edge of standard deviation s.
std::vector<float> soft_disc(int w, int h, double cx, double cy, double r, double s) {
  std::vector<float> a(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double d = std::hypot(x - cx, y - cy) - r;
      a[size_t(y) * size_t(w) + size_t(x)] = float(0.5 * std::erfc(d / (s * std::sqrt(2.0))));
    }
  return a;
}

double sad(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += std::abs(double(a[i]) - b[i]);
  return s / 1000.0;
}

// The true composite over a new background, and the matte's.
double composite_psnr(const Matte& m, const Problem& c, const Image& fresh) {
  Image truth(c.width, c.height);
  for (size_t i = 0; i < c.alpha.size(); ++i) {
    const float a = c.alpha[i];
    truth.pixels[i] =
        Rgba(a * glm::vec3(c.foreground.pixels[i]) + (1.0f - a) * glm::vec3(fresh.pixels[i]), 1.0f);
  }
  return psnr_srgb(composite_over(m, fresh), truth);
}

// The trivial baseline α = clamp(|C − B| / k), the best k of a few.
double baseline_sad(const Problem& c) {
  double best = 1e300;
  for (double k : {0.05, 0.1, 0.2, 0.3, 0.5}) {
    std::vector<float> a(c.alpha.size());
    for (size_t i = 0; i < a.size(); ++i) {
      const glm::vec3 d = glm::vec3(c.image.pixels[i]) - glm::vec3(c.plate.pixels[i]);
      a[i] = float(std::clamp(double(glm::length(d)) / k, 0.0, 1.0));
    }
    best = std::min(best, sad(a, c.alpha));
  }
  return best;
}

void expect_valid(const Matte& m, int w, int h) {
  ASSERT_EQ(m.width, w);
  ASSERT_EQ(m.height, h);
  ASSERT_EQ(m.alpha.size(), size_t(w) * size_t(h));
  ASSERT_EQ(m.foreground.size(), m.alpha.size());
  ASSERT_EQ(m.state.size(), m.alpha.size());
  for (size_t i = 0; i < m.alpha.size(); ++i) {
    ASSERT_TRUE(std::isfinite(m.alpha[i])) << "pixel " << i;
    ASSERT_GE(m.alpha[i], 0.0f);
    ASSERT_LE(m.alpha[i], 1.0f);
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(m.foreground[i][c])) << "pixel " << i;
      ASSERT_GE(m.foreground[i][c], 0.0f);
      ASSERT_LE(m.foreground[i][c], 1.0f);
    }
  }
}

// With LF_BAYES_DUMP=folder set, the truth, the result and the states as PNG (for a person).
void dump(const std::string& name, const Matte& m, const std::vector<float>& truth) {
  const char* dir = std::getenv("LF_BAYES_DUMP");
  if (!dir) return;
  Image a(m.width, m.height), t(m.width, m.height), st(m.width, m.height);
  for (size_t i = 0; i < truth.size(); ++i) {
    a.pixels[i] = Rgba(glm::vec3(m.alpha[i]), 1.0f);
    t.pixels[i] = Rgba(glm::vec3(truth[i]), 1.0f);
    const float v = float(int(m.state[i])) / 3.0f;
    st.pixels[i] = Rgba(v, v, v, 1.0f);
  }
  write_image(std::string(dir) + "/" + name + "_alpha.png", a);
  write_image(std::string(dir) + "/" + name + "_truth.png", t);
  write_image(std::string(dir) + "/" + name + "_state.png", st);
  Image e(m.width, m.height);
  for (size_t i = 0; i < truth.size(); ++i) {
    const float d = m.alpha[i] - truth[i];
    e.pixels[i] = Rgba(std::max(d, 0.0f) * 4.0f, std::max(-d, 0.0f) * 4.0f, 0.0f, 1.0f);
  }
  write_image(std::string(dir) + "/" + name + "_error.png", e);
}

// Mean |α − α*| over the pixels the method solved.
double unknown_error(const Matte& m, const std::vector<float>& truth) {
  double s = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (m.state[i] != PixelState::Solved && m.state[i] != PixelState::IllConditioned) continue;
    s += std::abs(double(m.alpha[i]) - truth[i]);
    ++n;
  }
  return n ? s / double(n) : 0.0;
}

// Error of the pixels the trimap called known.
double known_sad(const Matte& m, const std::vector<float>& truth) {
  double s = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (m.state[i] == PixelState::Solved || m.state[i] == PixelState::IllConditioned) continue;
    s += std::abs(double(m.alpha[i]) - truth[i]);
  }
  return s / 1000.0;
}

// --- Quality -------------------------------------------------------------------------------

TEST(MattingBayes, SoftDiscOverTexture) {
  const int w = 160, h = 128;
  const std::vector<float> alpha = soft_disc(w, h, 80, 64, 40, 2.0);
  const Problem c = compose(alpha, texture(w, h, 11, 0.3f, 0.95f), texture(w, h, 12), 0.01, 1);
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &stats);
  expect_valid(m, w, h);
  dump("disc", m, alpha);
  const double bayes = sad(m.alpha, alpha), base = baseline_sad(c);
  const double psnr = composite_psnr(m, c, texture(w, h, 13));
  std::printf(
      "soft disc: SAD %.3f (baseline %.3f), unknown mean |a-a*| %.4f, PSNR %.2f dB, "
      "known-region SAD %.3f, unknown %zu ill %zu of %zu, noise %.4f, %.3f s\n",
      bayes, base, unknown_error(m, alpha), psnr, known_sad(m, alpha), stats.unknown,
      stats.ill_conditioned, stats.pixels, stats.noise.sigma.x, stats.seconds);
  EXPECT_LT(bayes, 0.2 * base);
  EXPECT_LT(unknown_error(m, alpha), 0.06);  // measured 0.050 (the band includes α = 0, 1)
  EXPECT_GE(psnr, 33.0);
  EXPECT_NEAR(stats.noise.sigma.x, 0.01, 0.003);
  EXPECT_GT(stats.unknown, 0u);
  EXPECT_LT(stats.unknown, stats.pixels / 3);  // only the edge is solved
}

// The acceptance problems: lf_matting_synth's standard composites (the alphamatting.com GT
// mattes × a procedural foreground over real photographs; every second one the hard case, its
// plate the foreground's own picture mirrored), here at half size.
std::string data_dir() { return std::string(LF_SOURCE_DIR) + "/../shared/data"; }

bool have_gt() { return std::filesystem::exists(data_dir() + "/alphamatting_gt/GT01.png"); }

std::vector<Composite> gt_composites() {
  CompositeOptions o;
  o.noise = 0.01;
  const char* scale = std::getenv("LF_BAYES_SCALE");  // the report at another size
  return standard_composites(data_dir() + "/alphamatting_gt", scale ? std::atof(scale) : 0.5, o);
}

struct GtResult {
  double sad = 0, base = 0, psnr = 0, known = 0, seconds = 0;
  size_t pixels = 0, unknown = 0, ill = 0;
};

// The trivial baseline on a standard composite.
double baseline_sad(const Composite& c) {
  Problem p;
  p.image = c.image;
  p.plate = c.plate;
  p.alpha = c.alpha;
  return baseline_sad(p);
}

// A trimap from the truth: unknown within 3 pixels of a partial α (LF_BAYES_TRUE_TRIMAP=1: to
// compare with methods that are given the true trimap).
Trimap true_trimap(const std::vector<float>& alpha, int w, int h) {
  Trimap t(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool soft = false;
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
          const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          const float a = alpha[size_t(yy) * size_t(w) + size_t(xx)];
          soft = soft || (a > 0.004f && a < 0.996f);
        }
      const float a = alpha[size_t(y) * size_t(w) + size_t(x)];
      t.label[size_t(y) * size_t(w) + size_t(x)] = soft       ? Trimap::kUnknown
                                                   : a > 0.5f ? Trimap::kForeground
                                                              : Trimap::kBackground;
    }
  return t;
}

GtResult run_gt(const Composite& c, const BayesOptions& options = {}) {
  const int w = c.image.width, h = c.image.height;
  MatteStats stats;
  const Trimap truth = true_trimap(c.alpha, w, h);
  const bool given = std::getenv("LF_BAYES_TRUE_TRIMAP") != nullptr;
  const Matte m = matte_bayes(c.image, c.plate, options, given ? &truth : nullptr, &stats);
  expect_valid(m, w, h);
  dump(c.name, m, c.alpha);
  if (const char* dir = std::getenv("LF_BAYES_DUMP")) {
    write_image(std::string(dir) + "/" + c.name + "_image.png", c.image);
    write_image(std::string(dir) + "/" + c.name + "_image.tif", c.image);
    write_image(std::string(dir) + "/" + c.name + "_plate.tif", c.plate);
  }
  GtResult r;
  r.sad = sad(m.alpha, c.alpha);
  r.base = baseline_sad(c);
  r.psnr = psnr_srgb(composite_over(m, c.new_background), c.truth_over_new);
  r.known = known_sad(m, c.alpha);
  r.seconds = stats.seconds;
  r.pixels = stats.pixels;
  r.unknown = stats.unknown;
  r.ill = stats.ill_conditioned;
  std::printf(
      "%s%s %dx%d: SAD %.3f (baseline %.3f, known-region %.3f), PSNR %.2f dB, "
      "unknown %.1f%% ill %.2f%%, noise %.4f, %.3f s (%.2f s/MP)\n",
      c.name.c_str(), c.hard ? " (hard)" : "", w, h, r.sad, r.base, r.known, r.psnr,
      100.0 * double(r.unknown) / double(r.pixels), 100.0 * double(r.ill) / double(r.pixels),
      stats.noise.sigma.y, r.seconds, r.seconds / (double(r.pixels) * 1e-6));
  return r;
}

TEST(MattingBayes, GroundTruthMattes) {
  if (!have_gt()) GTEST_SKIP() << "no " << data_dir() << "/alphamatting_gt";
  const std::vector<Composite> all = gt_composites();
  ASSERT_GE(all.size(), 2u);
  // GT01 (a plain plate) and GT02 (the hard case: the plate shares the foreground's colours).
  for (size_t k = 0; k < 2; ++k) {
    const GtResult r = run_gt(all[k]);
    EXPECT_LT(r.sad, 0.25 * r.base) << all[k].name;
    EXPECT_GE(r.psnr, 30.0) << all[k].name;
    EXPECT_LT(r.known, 0.1 * r.sad + 0.05)
        << all[k].name << ": the trimap's known pixels are wrong";
  }
}

// All five, for the figures of the report (not run by CTest: it takes a few seconds more).
TEST(MattingBayes, DISABLED_GroundTruthReport) {
  if (!have_gt()) GTEST_SKIP() << "no " << data_dir() << "/alphamatting_gt";
  BayesOptions o;
  if (const char* e = std::getenv("LF_BAYES_OPTS")) {
    std::sscanf(e, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%d,%d,%d", &o.foreground_sigmas,
                &o.foreground_margin, &o.alpha_prior_sigma, &o.close_radius, &o.background_margin,
                &o.background_sigmas, &o.hole_margin, &o.gaussian_sigma, &o.window, &o.min_samples,
                &o.max_clusters);
  }
  double sad = 0, psnr = 0, known = 0;
  for (const Composite& c : gt_composites()) {
    const GtResult r = run_gt(c, o);
    sad += r.sad;
    psnr += r.psnr;
    known += r.known;
  }
  std::printf("total SAD %.2f known %.2f mean PSNR %.2f\n", sad, known, psnr / 5);
}

// --- Ambiguous pixels (issue 23) ----------------------------------------------------------------

// An opaque object over a textured plate whose centre has exactly the plate's colours (a patch
// painted like the wall behind it), surrounded by clear foreground: with the automatic trimap
// the patch is the object (α 1). One image cannot tell such a patch from a real hole of the same
// shape (which shows the plate too): a hole deep in an opaque object is taken for object as well,
// and only the other views of an array tell it apart (a hole shows the plate moving with the
// plate). A gap in hair, or a notch open to the background, stays background.
TEST(MattingBayes, APatchOfThePlatesColourInsideTheObjectIsTheObject) {
  const int w = 120, h = 80;
  Image plate_picture(w, h), f(w, h);
  std::vector<float> alpha(size_t(w) * size_t(h), 0.0f);
  auto patch = [](int x, int y) { return std::abs(x - 40) < 9 && std::abs(y - 40) < 9; };
  // A notch cut into the object's right side, as deep as the patch is wide.
  auto notch = [](int x, int y) { return x >= 88 && std::abs(y - 40) < 9; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec3 b(0.10f + 0.03f * std::sin(x * 0.4f), 0.12f,
                        0.18f + 0.03f * std::cos(y * 0.3f));
      plate_picture.at(x, y) = Rgba(b, 1.0f);
      const bool inside = x >= 15 && x < 105 && y >= 12 && y < 68 && !notch(x, y);
      alpha[size_t(y) * size_t(w) + size_t(x)] = inside ? 1.0f : 0.0f;
      const glm::vec3 own(0.7f + 0.1f * std::sin(y * 0.5f), 0.3f,
                          0.1f + 0.05f * std::cos(x * 0.6f));
      f.at(x, y) = Rgba(patch(x, y) ? b : own, 1.0f);
    }
  const Problem c = compose(alpha, f, plate_picture, 0.005, 21);
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &stats);
  expect_valid(m, w, h);
  dump("ambiguous", m, alpha);
  double in_patch = 0.0, in_notch = 0.0;
  size_t count = 0, notch_count = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (patch(x, y)) {
        in_patch += m.alpha[m.index(x, y)];
        ++count;
        EXPECT_NEAR(glm::length(m.foreground[m.index(x, y)] - glm::vec3(c.image.at(x, y))), 0.0f,
                    1e-6f);
      }
      if (notch(x, y) && x < 105) {
        in_notch += m.alpha[m.index(x, y)];
        ++notch_count;
      }
    }
  EXPECT_GT(in_patch / double(count), 0.95) << "the patch of the plate's colour";
  EXPECT_LT(in_notch / double(notch_count), 0.05) << "the notch open to the background";
}

// --- Propagation (bayes_propagate.hpp) ----------------------------------------------------------

// A strip of one colour, α fixed to 0 in its first column and 1 in its last, nothing said in
// between: the Laplacian of a flat image is a smoothness term alone, and α a ramp.
TEST(MattingPropagate, AFlatStripBetweenKnownEndsIsARamp) {
  const int w = 41, h = 7;
  const Image image(w, h, Rgba(0.3f, 0.4f, 0.5f, 1.0f));
  std::vector<uint8_t> unknown(size_t(w) * h, 1);
  std::vector<float> alpha(unknown.size(), 0.5f);
  for (int y = 0; y < h; ++y) {
    unknown[size_t(y) * w] = unknown[size_t(y) * w + w - 1] = 0;
    alpha[size_t(y) * w] = 0.0f;
    alpha[size_t(y) * w + w - 1] = 1.0f;
  }
  bayes::PropagateOptions o;
  o.max_iterations = 2000;
  o.tolerance = 1e-10;
  const bayes::PropagateStats st =
      bayes::propagate_alpha(image, unknown, std::vector<double>(unknown.size(), 0.0), alpha, o);
  EXPECT_EQ(st.unknown, size_t((w - 2) * h));
  EXPECT_LT(st.residual, 1e-8);
  // Rising from end to end, symmetric about the middle, close to the straight line (each pixel
  // of the border rows and columns lies in fewer windows, which bends it a little there).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double a = alpha[size_t(y) * w + x];
      EXPECT_NEAR(a, double(x) / (w - 1), 0.05) << x << "," << y;
      EXPECT_NEAR(a + alpha[size_t(y) * w + (w - 1 - x)], 1.0, 1e-4) << x << "," << y;
      if (x > 0) {
        EXPECT_GT(a, alpha[size_t(y) * w + x - 1]) << x << "," << y;
      }
    }
}

// Two colours side by side, α known only at the far ends (0 on the left, 1 on the right): the
// matting Laplacian lets α change where the colour does, so each half takes its end's value.
TEST(MattingPropagate, AlphaChangesWhereTheColourDoes) {
  const int w = 40, h = 9;
  Image image(w, h);
  std::vector<uint8_t> unknown(size_t(w) * h, 1);
  std::vector<float> alpha(unknown.size(), 0.5f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Mild texture in each half: a flat half would leave the solve a pure smoothness term.
      const float t = 0.02f * float((x * 7 + y * 3) % 5);
      image.at(x, y) =
          x < w / 2 ? Rgba(0.8f + t, 0.2f, 0.1f, 1.0f) : Rgba(0.1f, 0.3f + t, 0.9f, 1.0f);
      if (x == 0 || x == w - 1) {
        unknown[size_t(y) * w + x] = 0;
        alpha[size_t(y) * w + x] = x == 0 ? 0.0f : 1.0f;
      }
    }
  bayes::PropagateOptions o;
  o.max_iterations = 3000;
  o.tolerance = 1e-10;
  bayes::propagate_alpha(image, unknown, std::vector<double>(unknown.size(), 0.0), alpha, o);
  for (int y = 0; y < h; ++y) {
    EXPECT_LT(alpha[size_t(y) * w + w / 2 - 3], 0.1) << y;
    EXPECT_GT(alpha[size_t(y) * w + w / 2 + 2], 0.9) << y;
  }
}

// A data term holds a pixel to its own α against its neighbours'; zero weight everywhere and no
// known pixel leaves α as it was (the Laplacian's null space: nothing moves it); NaN in, finite
// out.
TEST(MattingPropagate, DataTermsHoldAndDegenerateInputsStayFinite) {
  const int w = 15, h = 15;
  const Image image(w, h, Rgba(0.5f, 0.5f, 0.5f, 1.0f));
  std::vector<uint8_t> unknown(size_t(w) * h, 1);
  std::vector<float> alpha(unknown.size(), 0.0f);
  std::vector<double> weight(unknown.size(), 0.0);
  for (int x = 0; x < w; ++x) unknown[size_t(x)] = 0;  // the top row known, α 0
  const size_t centre = size_t(7) * w + 7;
  alpha[centre] = 1.0f;
  weight[centre] = 1e6;
  bayes::propagate_alpha(image, unknown, weight, alpha);
  EXPECT_NEAR(alpha[centre], 1.0, 1e-3);
  for (float a : alpha) EXPECT_TRUE(std::isfinite(a) && a >= 0.0f && a <= 1.0f);

  std::vector<float> free_alpha(unknown.size(), 0.3f);
  bayes::propagate_alpha(image, std::vector<uint8_t>(unknown.size(), 1),
                         std::vector<double>(unknown.size(), 0.0), free_alpha);
  for (float a : free_alpha) EXPECT_NEAR(a, 0.3f, 1e-4f);

  Image bad = image;
  bad.pixels[centre] = Rgba(NAN, INFINITY, -1.0f, 1.0f);
  std::vector<float> nan_alpha(unknown.size(), NAN);
  for (int x = 0; x < w; ++x) nan_alpha[size_t(x)] = 0.0f;
  std::vector<double> nan_weight(unknown.size(), NAN);
  bayes::propagate_alpha(bad, unknown, nan_weight, nan_alpha);
  for (float a : nan_alpha) EXPECT_TRUE(std::isfinite(a) && a >= 0.0f && a <= 1.0f);
}

// --- Stability -----------------------------------------------------------------------------

// An object whose left half has the plate's own colour (F = B: C = B there whatever α is) over
// a flat plate.
// With the automatic trimap: valid values. With a trimap that calls the object's core
// foreground and leaves a patch inside it unknown: the patch is ill-conditioned, its α comes
// from the prior and is close to 1 (it is surrounded by foreground), while the patch in the
// right half (F far from B) is solved normally.
TEST(MattingBayes, ForegroundEqualToPlate) {
  const int w = 96, h = 64;
  const Image plate_picture = uniform(w, h, glm::vec3(0.4f, 0.45f, 0.5f));
  std::vector<float> alpha(size_t(w) * size_t(h), 0.0f);
  Image f(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool inside = x >= 16 && x < 80 && y >= 12 && y < 52;
      alpha[size_t(y) * size_t(w) + size_t(x)] = inside ? 1.0f : 0.0f;
      f.at(x, y) = x < 48 ? plate_picture.at(x, y) : Rgba(0.9f, 0.2f, 0.6f, 1.0f);
    }
  const Problem c = compose(alpha, f, plate_picture, 0.01, 3);

  MatteStats automatic;
  expect_valid(matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &automatic), w, h);

  Trimap t(w, h, Trimap::kBackground);
  auto patch = [](int x, int y, int cx) { return std::abs(x - cx) < 6 && std::abs(y - 32) < 6; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool core = x >= 20 && x < 76 && y >= 16 && y < 48;
      const bool band = x >= 12 && x < 84 && y >= 8 && y < 56;
      uint8_t l = core ? Trimap::kForeground : band ? Trimap::kUnknown : Trimap::kBackground;
      if (patch(x, y, 32) || patch(x, y, 64)) l = Trimap::kUnknown;
      t.label[size_t(y) * size_t(w) + size_t(x)] = l;
    }
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, &t, &stats);
  expect_valid(m, w, h);
  dump("equal", m, alpha);
  double left = 0.0, right = 0.0;
  size_t count = 0, ill = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (patch(x, y, 32)) {
        left += m.alpha[m.index(x, y)];
        ill += m.state[m.index(x, y)] == PixelState::IllConditioned ? 1 : 0;
        ++count;
      }
      if (patch(x, y, 64)) {
        right += m.alpha[m.index(x, y)];
        EXPECT_EQ(m.state[m.index(x, y)], PixelState::Solved);
      }
    }
  EXPECT_GT(ill, count * 3 / 4) << "where F = B the α step is ill-conditioned";
  EXPECT_GE(stats.ill_conditioned, ill);
  EXPECT_GT(left / double(count), 0.9);
  EXPECT_GT(right / double(count), 0.97);
}

// Hard-edged regions of α = 0 and α = 1 come back exactly.
TEST(MattingBayes, ExactZeroAndOne) {
  const int w = 120, h = 80;
  std::vector<float> alpha(size_t(w) * size_t(h), 0.0f);
  for (int y = 20; y < 60; ++y)
    for (int x = 30; x < 90; ++x) alpha[size_t(y) * size_t(w) + size_t(x)] = 1.0f;
  const Problem c =
      compose(alpha, texture(w, h, 5, 0.5f, 0.95f), texture(w, h, 6, 0.02f, 0.4f), 0.01, 4);
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{});
  expect_valid(m, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = m.index(x, y);
      if (x >= 36 && x < 84 && y >= 26 && y < 54) {
        ASSERT_EQ(m.alpha[i], 1.0f) << x << "," << y;
        ASSERT_EQ(m.state[i], PixelState::Foreground);
      }
      if (x < 16 || x >= 104 || y < 6 || y >= 74) {
        ASSERT_EQ(m.alpha[i], 0.0f) << x << "," << y;
        ASSERT_EQ(m.foreground[i], glm::vec3(0.0f));
      }
    }
  EXPECT_LT(sad(m.alpha, alpha), 0.05);
}

// A noisy plate and an image of the same background: nothing is foreground.
TEST(MattingBayes, NoForeground) {
  const int w = 200, h = 150;
  const std::vector<float> alpha(size_t(w) * size_t(h), 0.0f);
  const Problem c = compose(alpha, texture(w, h, 7), texture(w, h, 8), 0.02, 5);
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &stats);
  expect_valid(m, w, h);
  const size_t above =
      size_t(std::count_if(m.alpha.begin(), m.alpha.end(), [](float a) { return a > 0.1f; }));
  EXPECT_LE(above, m.alpha.size() / 1000);
  EXPECT_LE(stats.unknown, m.alpha.size() / 100);
  EXPECT_NEAR(stats.noise.sigma.y, 0.02, 0.005);
}

// A foreground brighter than white in red and green (clipped in the image) over a plate with
// a clipped sky at the top: the clipped channels leave the likelihood, α stays right.
TEST(MattingBayes, SaturatedHighlights) {
  const int w = 128, h = 96;
  const std::vector<float> alpha = soft_disc(w, h, 64, 52, 30, 1.5);
  Image f(w, h), b = texture(w, h, 9, 0.05f, 0.6f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      f.at(x, y) = Rgba(1.5f, 1.2f, 0.3f + 0.002f * float(x), 1.0f);
      if (y < 30) b.at(x, y) = Rgba(1.0f, 1.0f, 1.0f, 1.0f);
    }
  const Problem c = compose(alpha, f, b, 0.01, 6);
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &stats);
  expect_valid(m, w, h);
  EXPECT_GT(stats.saturated, size_t(w * 30));
  // Inside the disc and away from the sky α is 1; in the lower background 0.
  for (int y = 40; y < 70; ++y)
    for (int x = 50; x < 78; ++x) EXPECT_GT(m.alpha[m.index(x, y)], 0.95f) << x << "," << y;
  for (int y = 90; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_LT(m.alpha[m.index(x, y)], 0.05f) << x << "," << y;
}

// A noise-free uniform plate: the noise model falls to its floor; α is still right.
TEST(MattingBayes, UniformPlate) {
  const int w = 100, h = 100;
  const std::vector<float> alpha = soft_disc(w, h, 50, 50, 25, 1.5);
  const Problem c = compose(alpha, texture(w, h, 10, 0.5f, 0.9f),
                            uniform(w, h, glm::vec3(0.1f, 0.2f, 0.3f)), 0.0, 7);
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &stats);
  expect_valid(m, w, h);
  dump("uniform", m, alpha);
  EXPECT_LT(unknown_error(m, alpha), 0.03);
  EXPECT_LT(sad(m.alpha, alpha), 0.01 * double(w * h) / 1000.0);
}

// 1×1, 1×N, N×1, all-foreground and all-background images: no crash, valid values.
TEST(MattingBayes, TinyAndDegenerateImages) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 17}, std::pair{23, 1}, std::pair{2, 2}}) {
    for (int kind = 0; kind < 3; ++kind) {
      Image image(w, h), plate(w, h);
      for (size_t i = 0; i < image.pixels.size(); ++i) {
        plate.pixels[i] = Rgba(u(rng), u(rng), u(rng), 1.0f);
        image.pixels[i] = kind == 0   ? plate.pixels[i]
                          : kind == 1 ? Rgba(u(rng), u(rng), u(rng), 1.0f)
                                      : Rgba(1.0f, 1.0f, 1.0f, 1.0f);
      }
      MatteStats stats;
      const Matte m = matte_bayes(image, plate, BayesOptions{}, nullptr, &stats);
      expect_valid(m, w, h);
      EXPECT_EQ(stats.pixels, size_t(w * h));
      if (kind == 0) {
        for (float a : m.alpha) EXPECT_EQ(a, 0.0f) << w << "x" << h;
      }
      // A user trimap of all unknown: every pixel solved without any known neighbour.
      const Trimap all(w, h, Trimap::kUnknown);
      expect_valid(matte_bayes(image, plate, BayesOptions{}, &all), w, h);
    }
  }
  expect_valid(matte_bayes(Image(0, 0), Image(0, 0), BayesOptions{}), 0, 0);

  // Everything foreground: a clearly different image fills the frame.
  const int w = 40, h = 30;
  const Image plate = texture(w, h, 20, 0.0f, 0.3f);
  const Image image = texture(w, h, 21, 0.7f, 1.0f);
  // (The noise cannot be measured where nothing agrees: given here.)
  BayesOptions given;
  given.noise = 0.01;
  const Matte m = matte_bayes(image, plate, given);
  expect_valid(m, w, h);
  EXPECT_GT(*std::min_element(m.alpha.begin(), m.alpha.end()), 0.9f);
}

// Images made in memory may hold NaN or Inf (files cannot: read_image refuses them): such
// channels carry no information, and nothing non-finite reaches the matte.
TEST(MattingBayes, NonFiniteInputStaysFinite) {
  const int w = 60, h = 40;
  const std::vector<float> alpha = soft_disc(w, h, 30, 20, 12, 1.5);
  Problem c = compose(alpha, texture(w, h, 60, 0.5f, 0.9f), texture(w, h, 61), 0.01, 10);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  c.image.at(30, 20).r = nan;
  c.image.at(5, 5) = Rgba(nan, nan, nan, 1.0f);
  c.plate.at(18, 20).g = inf;
  c.plate.at(40, 30).b = -inf;
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, nullptr, &stats);
  expect_valid(m, w, h);
  EXPECT_TRUE(std::isfinite(stats.noise.sigma.x) && std::isfinite(stats.noise.gain.z));
  EXPECT_GT(m.alpha[m.index(30, 20)], 0.9f);  // the disc's centre, from its other channels
}

TEST(MattingBayes, BadInput) {
  EXPECT_THROW(matte_bayes(Image(4, 4), Image(4, 5), BayesOptions{}), Error);
  const Trimap small(3, 3);
  EXPECT_THROW(matte_bayes(Image(4, 4), Image(4, 4), BayesOptions{}, &small), Error);
  BayesOptions bad;
  bad.window = 1;
  EXPECT_THROW(matte_bayes(Image(4, 4), Image(4, 4), bad), Error);
  bad = BayesOptions{};
  bad.noise = -1.0;
  EXPECT_THROW(matte_bayes(Image(4, 4), Image(4, 4), bad), Error);
}

// A user trimap is obeyed: its known labels give exactly 0 and 1 (F = C) even where the image
// says otherwise; its unknown band is solved.
TEST(MattingBayes, UserTrimapHonoured) {
  const int w = 100, h = 80;
  const std::vector<float> alpha = soft_disc(w, h, 50, 40, 25, 1.5);
  const Problem c =
      compose(alpha, texture(w, h, 30, 0.5f, 0.95f), texture(w, h, 31, 0.0f, 0.4f), 0.01, 8);
  Trimap t(w, h, Trimap::kBackground);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r = std::hypot(x - 50.0, y - 40.0);
      uint8_t l = r < 20 ? Trimap::kForeground : r < 31 ? Trimap::kUnknown : Trimap::kBackground;
      if (x < 10) l = Trimap::kForeground;             // background the user calls foreground
      if (x >= 48 && x < 52) l = Trimap::kBackground;  // a stripe through the object
      t.label[size_t(y) * size_t(w) + size_t(x)] = l;
    }
  MatteStats stats;
  const Matte m = matte_bayes(c.image, c.plate, BayesOptions{}, &t, &stats);
  expect_valid(m, w, h);
  size_t unknown = 0;
  for (size_t i = 0; i < t.label.size(); ++i) {
    if (t.label[i] == Trimap::kForeground) {
      ASSERT_EQ(m.alpha[i], 1.0f);
      ASSERT_EQ(m.state[i], PixelState::Foreground);
      for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(m.foreground[i][ch], c.image.pixels[i][ch]);
    } else if (t.label[i] == Trimap::kBackground) {
      ASSERT_EQ(m.alpha[i], 0.0f);
      ASSERT_EQ(m.state[i], PixelState::Background);
    } else {
      ++unknown;
      ASSERT_TRUE(m.state[i] == PixelState::Solved || m.state[i] == PixelState::IllConditioned);
    }
  }
  EXPECT_EQ(stats.unknown, unknown);
  // The band is solved well away from the stripe.
  double err = 0.0;
  size_t n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < 40; ++x) {
      const size_t i = m.index(x, y);
      if (!t.unknown(i)) continue;
      err += std::abs(m.alpha[i] - alpha[i]);
      ++n;
    }
  ASSERT_GT(n, 100u);
  EXPECT_LT(err / double(n), 0.04);
}

// The onion layers are solved in parallel without changing the answer.
TEST(MattingBayes, IndependentOfThreadCount) {
  const int w = 120, h = 100;
  const std::vector<float> alpha = soft_disc(w, h, 60, 50, 30, 2.0);
  const Problem c = compose(alpha, texture(w, h, 40, 0.3f, 0.9f), texture(w, h, 41), 0.01, 9);
  const char* old = std::getenv("LFEDIT_THREADS");
  const std::string saved = old ? old : "";
  setenv("LFEDIT_THREADS", "1", 1);
  const Matte one = matte_bayes(c.image, c.plate, BayesOptions{});
  setenv("LFEDIT_THREADS", "3", 1);
  const Matte three = matte_bayes(c.image, c.plate, BayesOptions{});
  if (old) {
    setenv("LFEDIT_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("LFEDIT_THREADS");
  }
  EXPECT_EQ(one.alpha, three.alpha);
  EXPECT_TRUE(one.foreground == three.foreground);
}

}  // namespace
}  // namespace lf::matting
