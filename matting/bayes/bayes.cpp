// Known-background Bayesian matting (after Chuang et al., CVPR 2001), B fixed to the plate.
// C = αF + (1 − α)B + n, n the image noise plus (1 − α)² the plate's (NoiseModel per channel).
//  - F prior: known-foreground pixels (F = C) in the window, weighted Gaussian × their depth in
//    the label (its rim may be partial), split by Orchard–Bouman into clusters; noise variance
//    added to every covariance. Solved pixels are NOT samples (measured: their F, estimated from
//    mixtures, drifts towards B in wide soft regions and feeds on itself); the window grows, at a
//    stride, until it holds min_samples of foreground; none at all: the colour cube.
//  - α prior: Gaussian around the window's mean α of known and solved pixels (0 outside the
//    automatic trimap's object: nothing there says foreground), alpha_prior_sigma wide; in the
//    final pass as narrow as the neighbours' α spread (down to coherent_prior_sigma).
//  - Per cluster, alternating solves from two starts (F̄ then the α step; the prior's α then the
//    F step): F step the 3×3 SPD system (Σ⁻¹ + α²P)F = Σ⁻¹F̄ + αP(C − (1 − α)B) by Cholesky in
//    double, α step the projection of C − B on F − B with the prior; α within 2 posterior σ of
//    0 or 1 snaps there (most pixels are exactly 0 or 1). Least negative log posterior wins.
//  - ‖F − B‖ within ill_conditioned_sigmas of the noise: α from the prior, IllConditioned.
//  - Clipped channels (≥ 0.999) leave the likelihood; clipped in C only, they bound α below.
//  - Onion layers by distance from the known pixels, each layer in parallel reading only earlier
//    ones (thread-count independent). With the automatic trimap: foreground within 3 px of a
//    solved α < 0.75 is solved too, repeatedly (hair reaches deeper than foreground_margin);
//    then all solved pixels again, inward, with the final label's samples and the narrow prior.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "bayes_morph.hpp"
#include "bayes_propagate.hpp"
#include "bayes_trimap.hpp"
#include "lf/error.hpp"
#include "lf/matting.hpp"
#include "matte_checks.hpp"
#include "parallel.hpp"

namespace lf::matting {

namespace {

using bayes::kClip;
constexpr double kSnap = 2.0;        // α within this many posterior σ of 0 or 1 snaps there,
constexpr double kMaxSnap = 0.15;    // but never by more than this
constexpr double kGrowAlpha = 0.75;  // a solved α below this next to the foreground label...
constexpr double kGrowRadius = 3.0;  // ...has the label within this many pixels solved too,
constexpr int kGrowRounds = 6;       // in at most this many rounds
constexpr double kTrustDepth = 3.0;  // foreground samples count fully from this deep in the label
constexpr double kFullInformation = 100.0;  // the α step's information for a full data weight

using Mat3 = std::array<std::array<double, 3>, 3>;

// Cholesky factor of a symmetric 3×3 matrix (lower triangle of L); false unless positive
// definite with a margin.
bool cholesky(const Mat3& a, Mat3& l) {
  for (int j = 0; j < 3; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
    if (!(d > 1e-300) || !std::isfinite(d)) return false;
    l[j][j] = std::sqrt(d);
    for (int i = j + 1; i < 3; ++i) {
      double s = a[i][j];
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      l[i][j] = s / l[j][j];
    }
  }
  return true;
}

glm::dvec3 cholesky_solve(const Mat3& l, const glm::dvec3& b) {
  glm::dvec3 y;
  for (int i = 0; i < 3; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s / l[i][i];
  }
  glm::dvec3 x;
  for (int i = 2; i >= 0; --i) {
    double s = y[i];
    for (int k = i + 1; k < 3; ++k) s -= l[k][i] * x[k];
    x[i] = s / l[i][i];
  }
  return x;
}

// Factors a + εI with the least ε ≥ 0 of a short ladder that makes it positive definite.
void factor_regularised(Mat3 a, Mat3& l) {
  double eps = 0.0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    Mat3 b = a;
    for (int k = 0; k < 3; ++k) b[k][k] += eps;
    if (cholesky(b, l)) return;
    eps = eps == 0.0 ? 1e-9 : eps * 10.0;
  }
  l = Mat3{};  // a matrix of NaN or Inf: the identity keeps every solve finite
  for (int k = 0; k < 3; ++k) l[k][k] = 1.0;
}

struct Sample {
  glm::dvec3 f;
  double w;
};

struct Cluster {
  glm::dvec3 mean;
  Mat3 inverse;             // (Σ_F + noise)⁻¹
  glm::dvec3 inverse_mean;  // (Σ_F + noise)⁻¹ F̄
  double log_det = 0.0;     // log det (Σ_F + noise)
  double log_share = 0.0;   // log of the cluster's share of the sample weight
};

// Weighted mean and covariance of samples [b, e).
void moments(const Sample* b, const Sample* e, double& weight, glm::dvec3& mean, Mat3& cov) {
  weight = 0.0;
  mean = glm::dvec3(0.0);
  for (const Sample* s = b; s != e; ++s) {
    weight += s->w;
    mean += s->w * s->f;
  }
  cov = Mat3{};
  if (!(weight > 0.0)) return;
  mean /= weight;
  for (const Sample* s = b; s != e; ++s) {
    const glm::dvec3 d = s->f - mean;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j <= i; ++j) cov[i][j] += s->w * d[i] * d[j];
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) {
      cov[i][j] /= weight;
      cov[j][i] = cov[i][j];
    }
}

// The largest eigenvalue and its unit eigenvector of a symmetric positive semi-definite 3×3
// matrix, by power iteration from the axis of largest variance.
double principal_axis(const Mat3& a, glm::dvec3& axis) {
  int start = 0;
  for (int k = 1; k < 3; ++k)
    if (a[k][k] > a[start][start]) start = k;
  glm::dvec3 v(0.0);
  v[start] = 1.0;
  double lambda = 0.0;
  for (int it = 0; it < 24; ++it) {
    glm::dvec3 u(0.0);
    for (int i = 0; i < 3; ++i) u[i] = a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2];
    const double norm = glm::length(u);
    if (!(norm > 1e-300)) break;
    v = u / norm;
    lambda = norm;
  }
  axis = v;
  return lambda;
}

struct Range {
  size_t begin, end;
  double weight;
  glm::dvec3 mean;
  Mat3 cov;
  double lambda;
  glm::dvec3 axis;
};

// The Gaussian of a range of samples (share r.weight / total), noise_var added to its
// covariance.
Cluster gaussian(const Range& r, double total, double noise_var) {
  Cluster c;
  c.mean = r.mean;
  Mat3 cov = r.cov;
  for (int k = 0; k < 3; ++k) cov[k][k] += noise_var + 1e-6;
  Mat3 l;
  factor_regularised(cov, l);
  c.log_det = 0.0;
  for (int k = 0; k < 3; ++k) c.log_det += 2.0 * std::log(l[k][k]);
  for (int k = 0; k < 3; ++k) {
    glm::dvec3 e(0.0);
    e[k] = 1.0;
    const glm::dvec3 col = cholesky_solve(l, e);
    for (int i = 0; i < 3; ++i) c.inverse[i][k] = col[i];
  }
  for (int i = 0; i < 3; ++i)
    c.inverse_mean[i] =
        c.inverse[i][0] * c.mean[0] + c.inverse[i][1] * c.mean[1] + c.inverse[i][2] * c.mean[2];
  c.log_share = total > 0.0 && r.weight > 0.0 ? std::log(r.weight / total) : 0.0;
  return c;
}

// Orchard–Bouman clustering of the samples (reordered in place) into at most `max_clusters`
// clusters; noise_var is added to every covariance.
void make_clusters(std::vector<Sample>& samples, int max_clusters, double noise_var,
                   std::vector<Range>& ranges, std::vector<Cluster>& clusters) {
  ranges.clear();
  clusters.clear();
  auto describe = [&](size_t b, size_t e) {
    Range r{b, e, 0.0, glm::dvec3(0.0), Mat3{}, 0.0, glm::dvec3(1.0, 0.0, 0.0)};
    moments(samples.data() + b, samples.data() + e, r.weight, r.mean, r.cov);
    r.lambda = e - b >= 2 ? principal_axis(r.cov, r.axis) : 0.0;
    return r;
  };
  ranges.push_back(describe(0, samples.size()));
  // A cluster whose spread is within the noise is not worth splitting.
  const double min_lambda = std::max(4.0 * noise_var, 1e-5);
  while (int(ranges.size()) < max_clusters) {
    size_t pick = 0;
    for (size_t k = 1; k < ranges.size(); ++k)
      if (ranges[k].lambda > ranges[pick].lambda) pick = k;
    const Range r = ranges[pick];
    if (r.lambda < min_lambda) break;
    const double cut = glm::dot(r.mean, r.axis);
    Sample* mid = std::partition(samples.data() + r.begin, samples.data() + r.end,
                                 [&](const Sample& s) { return glm::dot(s.f, r.axis) <= cut; });
    const size_t m = size_t(mid - samples.data());
    if (m == r.begin || m == r.end) {
      ranges[pick].lambda = 0.0;  // every sample on one side: unsplittable
      continue;
    }
    ranges[pick] = describe(r.begin, m);
    ranges.push_back(describe(m, r.end));
  }
  double total = 0.0;
  for (const Range& r : ranges) total += r.weight;
  for (const Range& r : ranges) {
    if (r.weight > 0.0) clusters.push_back(gaussian(r, total, noise_var));
  }
}

glm::dvec3 times(const Mat3& a, const glm::dvec3& v) {
  return {a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
          a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
          a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2]};
}

// What the solve needs to know about one pixel.
struct Observation {
  glm::dvec3 c, b;
  glm::dvec3 use;    // 1 for a channel in the likelihood, 0 for a clipped one
  glm::dvec3 var_c;  // image noise variance at C
  glm::dvec3 var_b;  // plate noise variance at B
  double alpha_min = 0.0;
  double noise_var() const {
    return (var_c.x + var_c.y + var_c.z + var_b.x + var_b.y + var_b.z) / 3.0;
  }
};

struct Solution {
  double alpha = 0.0;
  glm::dvec3 f{0.0};
  bool ill = false;
};

// The F step: the most probable F of cluster k at fixed α.
glm::dvec3 f_step(const Cluster& k, const Observation& o, double alpha, const glm::dvec3& prec) {
  Mat3 a = k.inverse;
  glm::dvec3 rhs = k.inverse_mean;
  for (int ch = 0; ch < 3; ++ch) {
    a[ch][ch] += alpha * alpha * prec[ch];
    rhs[ch] += alpha * prec[ch] * (o.c[ch] - (1.0 - alpha) * o.b[ch]);
  }
  Mat3 l;
  factor_regularised(a, l);
  return glm::clamp(cholesky_solve(l, rhs), glm::dvec3(0.0), glm::dvec3(1.0));
}

glm::dvec3 precision(const Observation& o, double alpha) {
  glm::dvec3 p;
  for (int ch = 0; ch < 3; ++ch) {
    const double v = o.var_c[ch] + (1.0 - alpha) * (1.0 - alpha) * o.var_b[ch];
    p[ch] = o.use[ch] / std::max(v, 1e-12);
  }
  return p;
}

Solution solve(const Observation& o, const std::vector<Cluster>& clusters, double alpha0,
               double alpha_spread, const BayesOptions& options) {
  // The α prior: as wide as the neighbourhood's α spread (within [coherent_prior_sigma,
  // alpha_prior_sigma]): where the neighbours agree (inside opaque foreground, in a clean hole,
  // along a hard edge) they say much about this pixel, in hair little.
  const double narrowest = std::min(options.coherent_prior_sigma, options.alpha_prior_sigma);
  const double prior_sigma = std::clamp(alpha_spread, narrowest, options.alpha_prior_sigma);
  const double prior_prec = 1.0 / (prior_sigma * prior_sigma);
  const double start = std::clamp(alpha0, o.alpha_min, 1.0);
  const double limit = options.ill_conditioned_sigmas * options.ill_conditioned_sigmas;
  double best_score = std::numeric_limits<double>::infinity();
  Solution best;
  size_t best_k = 0;
  double best_cond = 0.0;
  for (size_t kk = 0; kk < clusters.size(); ++kk) {
    const Cluster& k = clusters[kk];
    // Two starts: from the cluster's mean F (α step first), which finds α = 0 where C = B, and
    // from the prior's α (F step first). An F step first alone would let F explain C at the
    // starting α (F → B where C = B) and stall at that degenerate point.
    for (int from_prior = 0; from_prior < 2; ++from_prior) {
      double alpha = start;
      glm::dvec3 f = k.mean;
      for (int it = 0; it < options.iterations; ++it) {
        if (from_prior || it > 0) f = f_step(k, o, alpha, precision(o, alpha));
        const glm::dvec3 p = precision(o, alpha);
        const glm::dvec3 d = f - o.b;
        const double num = glm::dot(p * (o.c - o.b), d) + alpha0 * prior_prec;
        const double den = glm::dot(p * d, d) + prior_prec;
        double next = std::clamp(num / den, o.alpha_min, 1.0);
        // Most pixels are exactly 0 or 1 (a spike at each end of the prior): an α within
        // kSnap posterior standard deviations of either end is taken as that end.
        // Only where the likelihood decides α (not the prior), and never by more than kMaxSnap.
        const double information = den - prior_prec;
        if (information >= limit) {
          const double spread = std::min(kSnap / std::sqrt(den), kMaxSnap);
          if (next < spread && o.alpha_min == 0.0) next = 0.0;
          if (next > 1.0 - spread) next = 1.0;
        }
        const bool done = it > 0 && std::abs(next - alpha) < options.tolerance;
        alpha = next;
        if (done) break;
      }
      const glm::dvec3 p = precision(o, alpha);
      const glm::dvec3 r = o.c - alpha * f - (1.0 - alpha) * o.b;
      const glm::dvec3 df = f - k.mean;
      const double score = glm::dot(p * r, r) + glm::dot(df, times(k.inverse, df)) + k.log_det +
                           (alpha - alpha0) * (alpha - alpha0) * prior_prec - 2.0 * k.log_share;
      if (score < best_score) {
        best_score = score;
        best.alpha = alpha;
        best.f = f;
        best_k = kk;
        const glm::dvec3 d = f - o.b;
        best_cond = glm::dot(p * d, d);
      }
    }
  }
  if (!(best_cond >= limit) || !std::isfinite(best.alpha)) {
    best.ill = true;
    best.alpha = std::clamp(std::isfinite(alpha0) ? alpha0 : 0.5, o.alpha_min, 1.0);
    best.f = f_step(clusters[best_k], o, best.alpha, precision(o, best.alpha));
  }
  if (!std::isfinite(best.f.x) || !std::isfinite(best.f.y) || !std::isfinite(best.f.z)) {
    best.f = glm::clamp(clusters[best_k].mean, glm::dvec3(0.0), glm::dvec3(1.0));
  }
  return best;
}

void check_options(const BayesOptions& o) {
  auto bad = [](const std::string& what) { throw Error("Bayes matting option " + what); };
  if (o.noise && !(std::isfinite(*o.noise) && *o.noise > 0.0))
    bad("noise must be a positive number, got " + std::to_string(*o.noise));
  if (!(o.background_sigmas > 0.0) || !(o.foreground_sigmas >= o.background_sigmas))
    bad("thresholds need 0 < background_sigmas <= foreground_sigmas");
  if (!(o.close_radius >= 0.0) || !(o.background_margin >= 0.0) || !(o.foreground_margin >= 0.0) ||
      !(o.hole_margin >= 0.0))
    bad("close_radius, background_margin, foreground_margin and hole_margin must be >= 0");
  if (o.window < 3) bad("window must be at least 3, got " + std::to_string(o.window));
  if (!(o.gaussian_sigma > 0.0)) bad("gaussian_sigma must be positive");
  if (o.min_samples < 1) bad("min_samples must be at least 1");
  if (o.max_clusters < 1) bad("max_clusters must be at least 1");
  if (o.iterations < 1) bad("iterations must be at least 1");
  if (!(o.tolerance >= 0.0)) bad("tolerance must be >= 0");
  if (!(o.ill_conditioned_sigmas >= 0.0)) bad("ill_conditioned_sigmas must be >= 0");
  if (!(o.alpha_prior_sigma > 0.0)) bad("alpha_prior_sigma must be positive");
  if (!(o.coherent_prior_sigma > 0.0)) bad("coherent_prior_sigma must be positive");
  if (!(o.propagation_weight >= 0.0) || !std::isfinite(o.propagation_weight))
    bad("propagation_weight must be a finite number >= 0");
}

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

}  // namespace

Matte matte_bayes(const Image& image, const Image& plate, const BayesOptions& options,
                  const Trimap* user_trimap, MatteStats* stats,
                  const std::vector<uint8_t>* array_labels) {
  const auto t0 = std::chrono::steady_clock::now();
  detail::check_same_size(image, "image", plate, "its plate");
  check_options(options);
  const int w = image.width, h = image.height;
  const size_t n = size_t(w) * size_t(h);

  const NoiseModel noise = detail::noise_model(image, plate, options.noise);

  if (array_labels && array_labels->size() != n) {
    throw Error("the array's labels are for " + std::to_string(array_labels->size()) +
                " pixels but the image has " + std::to_string(n));
  }
  bayes::AutoTrimap automatic =
      bayes::automatic_trimap(image, plate, noise, options, user_trimap ? nullptr : array_labels);
  if (user_trimap) {
    if (user_trimap->width != w || user_trimap->height != h || user_trimap->label.size() != n) {
      throw Error("the trimap is " + std::to_string(user_trimap->width) + "x" +
                  std::to_string(user_trimap->height) + " but the image is " + std::to_string(w) +
                  "x" + std::to_string(h));
    }
    automatic.trimap = *user_trimap;
    // The user's trimap says where the object is: the neighbourhood's α is the prior anywhere.
    automatic.object.assign(n, 1);
  }
  const Trimap& trimap = automatic.trimap;
  const std::vector<uint8_t>& object = automatic.object;
  if (user_trimap) automatic.ambiguous.assign(n, 0);
  const std::vector<uint8_t>& ambiguous = automatic.ambiguous;

  Matte matte(w, h);
  std::vector<uint8_t> known(n, 0);
  size_t unknown = 0, saturated = 0;
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3 c(image.pixels[i]), b(plate.pixels[i]);
    for (int ch = 0; ch < 3; ++ch) {
      if (!(c[ch] < float(kClip)) || !(b[ch] < float(kClip))) {
        ++saturated;
        break;
      }
    }
    if (trimap.unknown(i)) {
      ++unknown;
      continue;
    }
    known[i] = 1;
    if (trimap.label[i] == Trimap::kForeground) {
      matte.alpha[i] = 1.0f;
      glm::vec3 f;
      for (int ch = 0; ch < 3; ++ch) f[ch] = std::clamp(float(finite_or(c[ch], 0.0)), 0.0f, 1.0f);
      matte.foreground[i] = f;
      matte.state[i] = PixelState::Foreground;
    } else {
      matte.state[i] = PixelState::Background;
    }
  }

  // The base window's Gaussian weights.
  const int half0 = std::max(1, options.window / 2);
  const int side0 = 2 * half0 + 1;
  std::vector<double> gauss0(size_t(side0) * size_t(side0));
  for (int dy = -half0; dy <= half0; ++dy)
    for (int dx = -half0; dx <= half0; ++dx)
      gauss0[size_t(dy + half0) * size_t(side0) + size_t(dx + half0)] = std::exp(
          -double(dx * dx + dy * dy) / (2.0 * options.gaussian_sigma * options.gaussian_sigma));
  const int max_half = std::max({half0, w, h});

  auto observe = [&](size_t i) {
    Observation o;
    for (int ch = 0; ch < 3; ++ch) {
      const double c = finite_or(image.pixels[i][ch], 0.0);
      const double b = finite_or(plate.pixels[i][ch], 0.0);
      o.c[ch] = c;
      o.b[ch] = b;
      const bool clip_c = c >= kClip || !std::isfinite(image.pixels[i][ch]);
      const bool clip_b = b >= kClip || !std::isfinite(plate.pixels[i][ch]);
      o.use[ch] = clip_c || clip_b ? 0.0 : 1.0;
      o.var_c[ch] = noise.variance(ch, c);
      o.var_b[ch] = noise.variance(ch, b);
      if (clip_c && !clip_b && std::isfinite(image.pixels[i][ch])) {
        // αF + (1 − α)B ≥ kClip − noise with F ≤ 1.
        const double margin = 3.0 * std::sqrt(o.var_c[ch] + o.var_b[ch]);
        o.alpha_min = std::max(o.alpha_min, std::clamp((kClip - margin - b) / (1.0 - b), 0.0, 1.0));
      }
    }
    return o;
  };

  // Solves the pixels of `todo` (every other pixel known or solved) in onion layers: layer k
  // holds those at distance (k − 1, k] from the rest.
  std::vector<int> layer(n, 0);
  std::vector<float> depth;  // distance of a foreground pixel from the nearest other pixel
  // coherent: the α prior's width follows the spread of the neighbourhood's α (see solve()).
  auto solve_all = [&](const std::vector<uint8_t>& todo, bool coherent) {
    std::vector<uint8_t> not_foreground(n);
    for (size_t i = 0; i < n; ++i) {
      not_foreground[i] = matte.state[i] == PixelState::Foreground && !todo[i] ? 0 : 1;
    }
    depth = bayes::distance_to(not_foreground, w, h);
    std::vector<uint8_t> rest(n);
    for (size_t i = 0; i < n; ++i) rest[i] = todo[i] ? 0 : 1;
    const std::vector<float> dist = bayes::distance_to(rest, w, h);
    std::vector<std::vector<size_t>> layers;
    for (size_t i = 0; i < n; ++i) {
      layer[i] = 0;
      if (!todo[i]) continue;
      const double d = dist[i];
      const int k = d > 1e5 ? 1 : std::max(1, int(std::ceil(d - 1e-6)));
      layer[i] = k;
      if (size_t(k) >= layers.size()) layers.resize(size_t(k) + 1);
      layers[size_t(k)].push_back(i);
    }
    for (size_t k = 1; k < layers.size(); ++k) {
      const std::vector<size_t>& pixels = layers[k];
      const int current = int(k);
      parallel_for(
          0, pixels.size(),
          [&](size_t j) {
            thread_local std::vector<Sample> samples;
            thread_local std::vector<Range> ranges;
            thread_local std::vector<Cluster> clusters;
            const size_t i = pixels[j];
            const int x = int(i % size_t(w)), y = int(i / size_t(w));
            const Observation o = observe(i);
            double alpha_sum = 0.0, alpha_weight = 0.0, alpha_sq = 0.0;
            for (int half = half0;; half *= 2) {
              samples.clear();
              alpha_sum = alpha_weight = alpha_sq = 0.0;
              double effective = 0.0;
              const int stride = half / half0;
              const double gs = options.gaussian_sigma * stride;
              for (int dy = -half; dy <= half; dy += stride) {
                const int yy = y + dy;
                if (yy < 0 || yy >= h) continue;
                for (int dx = -half; dx <= half; dx += stride) {
                  const int xx = x + dx;
                  if (xx < 0 || xx >= w) continue;
                  const size_t q = size_t(yy) * size_t(w) + size_t(xx);
                  if (layer[q] >= current) continue;  // not solved yet
                  const double g =
                      stride == 1 ? gauss0[size_t(dy + half0) * size_t(side0) + size_t(dx + half0)]
                                  : std::exp(-double(dx * dx + dy * dy) / (2.0 * gs * gs));
                  const double a = matte.alpha[q];
                  alpha_sum += g * a;
                  alpha_sq += g * a * a;
                  alpha_weight += g;
                  // F samples: the foreground label only (F = C), by depth in the label: its
                  // rim may still be partial (a soft edge wider than the trimap's margin), and
                  // F = C there would teach every pixel beyond it α = 1. Solved pixels are not
                  // samples: their F, estimated from mixtures, drifts (towards B, where the
                  // likelihood is weak) and feeds on itself across wide soft regions.
                  if (matte.state[q] != PixelState::Foreground) continue;
                  const double trust = std::min(1.0, double(depth[q]) / kTrustDepth);
                  samples.push_back({glm::dvec3(matte.foreground[q]), g * trust});
                  effective += trust;
                }
              }
              if (effective >= options.min_samples || half >= max_half) break;
            }
            // Outside the object (the background margin) nothing says foreground: prior 0.
            const double alpha0 = !object[i]           ? 0.0
                                  : alpha_weight > 0.0 ? alpha_sum / alpha_weight
                                                       : 0.5;
            if (samples.empty()) samples.push_back({glm::dvec3(0.5), 1.0});
            make_clusters(samples, options.max_clusters, o.noise_var(), ranges, clusters);
            if (clusters.empty() || samples.size() == 1) {
              // No foreground near: the prior is the colour cube (uniform: variance 1/12).
              Cluster c;
              c.mean = samples.size() == 1 && samples[0].w > 0.0 ? samples[0].f : glm::dvec3(0.5);
              const double var = 1.0 / 12.0 + o.noise_var();
              c.inverse = Mat3{};
              for (int ch = 0; ch < 3; ++ch) c.inverse[ch][ch] = 1.0 / var;
              c.inverse_mean = c.mean / var;
              c.log_det = 3.0 * std::log(var);
              c.log_share = 0.0;
              clusters.assign(1, c);
            }
            const double spread =
                alpha_weight > 0.0
                    ? std::sqrt(std::max(0.0, alpha_sq / alpha_weight - alpha0 * alpha0))
                    : 1.0;
            const Solution s =
                solve(o, clusters, alpha0, coherent && object[i] ? spread : 1.0, options);
            const float a = std::clamp(float(finite_or(s.alpha, alpha0)), 0.0f, 1.0f);
            matte.alpha[i] = a;
            matte.foreground[i] = a > 0.0f
                                      ? glm::clamp(glm::vec3(s.f), glm::vec3(0.0f), glm::vec3(1.0f))
                                      : glm::vec3(0.0f);
            matte.state[i] = s.ill ? PixelState::IllConditioned : PixelState::Solved;
          },
          16);
    }
  };

  std::vector<uint8_t> todo(n);
  for (size_t i = 0; i < n; ++i) todo[i] = known[i] ? 0 : 1;
  // With the automatic trimap: a first solve with the plain prior, whose partial pixels next to
  // the foreground label grow the solved region (soft regions, hair, deeper than
  // foreground_margin): the label within kGrowRadius of them is solved too, round after round.
  // Then every solved pixel once more, in the same inward order, with the coherent prior.
  std::vector<uint8_t> solved = todo;
  if (unknown > 0) solve_all(todo, user_trimap != nullptr);
  for (int round = 0; !user_trimap && unknown > 0 && round < kGrowRounds; ++round) {
    std::vector<uint8_t> partial(n, 0);
    for (size_t i = 0; i < n; ++i) {
      partial[i] = todo[i] && matte.state[i] == PixelState::Solved && matte.alpha[i] < kGrowAlpha;
    }
    const std::vector<float> near_partial = bayes::distance_to(partial, w, h);
    size_t added = 0;
    for (size_t i = 0; i < n; ++i) {
      todo[i] = 0;
      if (matte.state[i] == PixelState::Foreground && double(near_partial[i]) <= kGrowRadius) {
        todo[i] = 1;
        solved[i] = 1;
        ++added;
      }
    }
    if (added == 0) break;
    unknown += added;
    solve_all(todo, false);
  }
  if (!user_trimap && unknown > 0) solve_all(solved, true);

  // Propagation (bayes_propagate.hpp): the solved pixels once more, together, with the matting
  // Laplacian tying each to its neighbours and the per-pixel α as a data term, weighted by how
  // well the plate decides it (the α step's information ‖F − B‖² in noise units, full weight
  // from kFullInformation up; none where it was ill-conditioned).
  if (unknown > 0 && options.propagation_weight > 0.0) {
    std::vector<double> weight(n, 0.0);
    const std::vector<uint8_t>& region = user_trimap ? todo : solved;
    for (size_t i = 0; i < n; ++i) {
      if (!region[i]) continue;
      // Ambiguous: no data term; α follows the surroundings.
      if (ambiguous[i] || matte.state[i] == PixelState::IllConditioned) continue;
      const Observation o = observe(i);
      const double a = matte.alpha[i];
      const glm::dvec3 f = a > 0.0f ? glm::dvec3(matte.foreground[i]) : glm::dvec3(0.0);
      // α = 0 keeps no F; the solve found it well-conditioned (not IllConditioned): half weight.
      const double information =
          a > 0.0f ? glm::dot(precision(o, a) * (f - o.b), f - o.b) : 0.5 * kFullInformation;
      weight[i] = options.propagation_weight * std::min(1.0, information / kFullInformation);
    }
    std::vector<float> before = matte.alpha;
    bayes::propagate_alpha(image, region, weight, matte.alpha);
    for (size_t i = 0; i < n; ++i) {
      if (!region[i] || std::abs(matte.alpha[i] - before[i]) <= 0.01f) continue;
      const float a = matte.alpha[i];
      const glm::vec3 c(image.pixels[i]), b(plate.pixels[i]);
      if (a >= 0.1f) {
        matte.foreground[i] = glm::clamp((c - (1.0f - a) * b) / a, 0.0f, 1.0f);
      } else if (a > 0.0f) {
        if (!(before[i] > 0.0f)) matte.foreground[i] = glm::clamp(c, 0.0f, 1.0f);
      } else {
        matte.foreground[i] = glm::vec3(0.0f);
      }
      for (int ch = 0; ch < 3; ++ch)
        if (!std::isfinite(matte.foreground[i][ch])) matte.foreground[i][ch] = 0.0f;
    }
  }

  if (stats) {
    stats->pixels = n;
    stats->unknown = unknown;
    stats->ill_conditioned =
        size_t(std::count(matte.state.begin(), matte.state.end(), PixelState::IllConditioned));
    stats->saturated = saturated;
    stats->noise = noise;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return matte;
}

}  // namespace lf::matting
