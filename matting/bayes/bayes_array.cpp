// The other cameras of an array as evidence where one image cannot tell object from plate.
//
// A rectified array's views share the ST rectangle, so a surface point at depth z appears in
// view j displaced from where it appears in view i by (c_j − c_i)·(1 − D/z) (camera positions
// c, ST depth D), y flipped into pixel rows: a plane sweep in m = 1 − D/z. A pixel of view i
// that matches its plate inside the object is
//  - object of the plate's colour when at one m in the object's range the other views show the
//    same colour (its window against theirs, the best half of them: a point may be occluded in
//    some) and, there, a quarter of them see a pixel that differs from its plate (the plate
//    behind the point is another part of the wall in every camera);
//  - a hole when no m in the range comes near agreement, or when the m's behind the range (the
//    wall's) explain it clearly better and the views agreeing there all see their plate: it
//    shows the wall, whose points move with the wall's depth;
//  - undecided otherwise (a wall of one colour: nothing moves against it).
// A connected region of such pixels that is decided in good part takes its majority's label.
// Costs are in units of both images' noise plus half a pixel of the local gradient (bilinear
// resampling of texture is not exact), averaged over the window and the colour channels: about
// 1 where the views agree.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "bayes_morph.hpp"
#include "bayes_trimap.hpp"
#include "lf/error.hpp"
#include "lf/matting.hpp"
#include "matte_checks.hpp"
#include "parallel.hpp"

namespace lf::matting {

namespace {

constexpr double kConsistent = 3.0;      // best cost at or below: one depth explains the pixel
constexpr double kInconsistent = 8.0;    // best cost at or above: none does
constexpr double kAgree = 6.0;           // one view's cost at or below: it sees the same colour
constexpr double kSupportShare = 0.25;   // of the compared views that must differ from the plate
constexpr double kBackgroundGain = 1.0;  // how much better the wall's depths must explain a hole
constexpr double kDecidedShare = 0.2;    // of a region decided pixel by pixel, for a vote
constexpr double kVoteShare = 0.9;       // of those, that decides the region whole
constexpr double kCoarseStepPx = 1.0;    // the range estimate's step at the widest baseline
constexpr double kFineStepPx = 0.5;      // the candidates' step
constexpr size_t kRangeSamples = 1500;   // per view, for the range estimate
constexpr size_t kMinRangeSamples = 30;
constexpr double kMaxM = 1.0 - 1e-3;  // m < 1: a finite depth

struct View {
  const Image* image = nullptr;
  NoiseModel noise;
  std::vector<float> z2;
  std::vector<glm::vec3> slack;  // (half a pixel of gradient)² per channel
  std::vector<uint8_t> inside;   // the automatic trimap's object, deeper than foreground_margin
  std::vector<uint8_t> clear;    // its foreground label where the plate differs strongly
  glm::dvec2 pos{0.0};           // the camera in ST pixels: x right, y down
  std::vector<size_t> others;    // the views compared with this one
};

glm::vec3 bilinear(const Image& im, double x, double y) {
  const int x0 = std::min(int(x), im.width - 1), y0 = std::min(int(y), im.height - 1);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const float fx = float(x - x0), fy = float(y - y0);
  const glm::vec3 a(im.at(x0, y0)), b(im.at(x1, y0)), c(im.at(x0, y1)), d(im.at(x1, y1));
  return (a * (1.0f - fx) + b * fx) * (1.0f - fy) + (c * (1.0f - fx) + d * fx) * fy;
}

class Sweep {
 public:
  Sweep(const std::vector<View>& views, int w, int h, int radius)
      : views_(views), w_(w), h_(h), r_(radius) {}

  // Mean cost of view i's window at (x, y) against view j shifted by m; NaN when the shifted
  // centre leaves view j.
  double cost(size_t i, size_t j, int x, int y, double m) const {
    const View& a = views_[i];
    const View& b = views_[j];
    const glm::dvec2 shift = (b.pos - a.pos) * m;
    const double cx = x + shift.x, cy = y + shift.y;
    if (cx < 0.0 || cy < 0.0 || cx > w_ - 1 || cy > h_ - 1) return std::nan("");
    double sum = 0.0;
    int count = 0;
    for (int v = -r_; v <= r_; ++v) {
      const int ya = y + v;
      const double yb = ya + shift.y;
      if (ya < 0 || ya >= h_ || yb < 0.0 || yb > h_ - 1) continue;
      for (int u = -r_; u <= r_; ++u) {
        const int xa = x + u;
        const double xb = xa + shift.x;
        if (xa < 0 || xa >= w_ || xb < 0.0 || xb > w_ - 1) continue;
        const size_t ka = size_t(ya) * size_t(w_) + size_t(xa);
        const size_t kb = size_t(std::lround(yb)) * size_t(w_) + size_t(std::lround(xb));
        const glm::vec3 ca(a.image->pixels[ka]);
        const glm::vec3 cb = bilinear(*b.image, xb, yb);
        for (int c = 0; c < 3; ++c) {
          const double d = double(cb[c]) - double(ca[c]);
          const double var =
              std::max(a.noise.variance(c, ca[c]) + b.noise.variance(c, b.image->pixels[kb][c]) +
                           double(a.slack[ka][c]),
                       1e-12);
          sum += d * d / var;
        }
        count += 3;
      }
    }
    return count > 0 ? sum / count : std::nan("");
  }

  // The robust cost at m: the mean of the best half of the compared views (NaN when none).
  double robust(size_t i, int x, int y, double m, std::vector<double>& scratch) const {
    scratch.clear();
    for (size_t j : views_[i].others) {
      const double c = cost(i, j, x, y, m);
      if (std::isfinite(c)) scratch.push_back(c);
    }
    if (scratch.empty()) return std::nan("");
    const size_t keep = (scratch.size() + 1) / 2;
    std::nth_element(scratch.begin(), scratch.begin() + long(keep - 1), scratch.end());
    double s = 0.0;
    for (size_t k = 0; k < keep; ++k) s += scratch[k];
    return s / double(keep);
  }

  // Of the views compared with i at m: those in bounds, those whose own window agrees with
  // i's (cost at most kAgree), and of those the ones whose pixel there differs from their plate
  // by more than `t2` (z²: the pixel's own, not its window's, which at a hole's rim holds
  // object).
  struct Support {
    int in = 0, agree = 0, differ = 0;
  };
  Support support(size_t i, int x, int y, double m, double t2) const {
    Support s;
    for (size_t j : views_[i].others) {
      const double c = cost(i, j, x, y, m);
      if (!std::isfinite(c)) continue;
      ++s.in;
      if (!(c <= kAgree)) continue;
      ++s.agree;
      const glm::dvec2 shift = (views_[j].pos - views_[i].pos) * m;
      const long xb = std::lround(x + shift.x), yb = std::lround(y + shift.y);
      if (views_[j].z2[size_t(yb) * size_t(w_) + size_t(xb)] > t2) ++s.differ;
    }
    return s;
  }

 private:
  const std::vector<View>& views_;
  int w_, h_, r_;
};

std::vector<double> steps(double lo, double hi, double step) {
  std::vector<double> out;
  const int n = std::max(1, int(std::ceil((hi - lo) / step)));
  for (int k = 0; k <= n; ++k) out.push_back(lo + (hi - lo) * k / n);
  return out;
}

double quantile(std::vector<double> v, double q) {
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

}  // namespace

ArrayEvidence array_evidence(const std::vector<const Image*>& images,
                             const std::vector<const Image*>& plates, const LightFieldInfo& layout,
                             const BayesOptions& bayes, const ArrayOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t nv = images.size();
  if (nv != plates.size() || nv != size_t(layout.rows) * size_t(layout.cols)) {
    throw Error("array: " + std::to_string(nv) + " images and " + std::to_string(plates.size()) +
                " plates for a " + std::to_string(layout.rows) + "x" + std::to_string(layout.cols) +
                " array");
  }
  if (nv < 2) throw Error("array: one camera is not an array");
  if (options.window < 1 || options.window % 2 == 0 || options.max_views < 1)
    throw Error("array: the window must be an odd number of pixels and max_views positive");
  const int w = images[0]->width, h = images[0]->height;
  const size_t n = size_t(w) * size_t(h);
  for (size_t v = 0; v < nv; ++v) {
    if (images[v]->width != w || images[v]->height != h || plates[v]->width != w ||
        plates[v]->height != h) {
      throw Error("array: view " + std::to_string(v) + " is not " + std::to_string(w) + "x" +
                  std::to_string(h) + " like view 0 (image and plate)");
    }
  }
  const double st_depth = -layout.st.origin.z;
  const double st_w = glm::length(layout.st.right), st_h = glm::length(layout.st.up);
  if (!(st_depth > 0.0) || !(st_w > 0.0) || !(st_h > 0.0))
    throw Error("array: the layout's ST plane must lie in front of the cameras");
  const double tb2 = bayes.background_sigmas * bayes.background_sigmas;
  const double tf2 = bayes.foreground_sigmas * bayes.foreground_sigmas;

  // Per view: noise, z², the object, variances.
  std::vector<View> views(nv);
  parallel_for(0, nv, [&](size_t v) {
    View& vw = views[v];
    vw.image = images[v];
    vw.noise = detail::noise_model(*images[v], *plates[v], bayes.noise);
    {
      const std::vector<double> z2 = bayes::plate_z2(*images[v], *plates[v], vw.noise);
      vw.z2.assign(z2.begin(), z2.end());
    }
    const bayes::AutoTrimap t =
        bayes::automatic_trimap(*images[v], *plates[v], vw.noise, bayes, nullptr);
    vw.inside = bayes::erode(t.object, w, h, bayes.foreground_margin);
    vw.clear.assign(n, 0);
    vw.slack.resize(n);
    const Image& im = *images[v];
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        const glm::vec3 gx = (glm::vec3(im.at(std::min(x + 1, w - 1), y)) -
                              glm::vec3(im.at(std::max(x - 1, 0), y))) *
                             0.5f;
        const glm::vec3 gy = (glm::vec3(im.at(x, std::min(y + 1, h - 1))) -
                              glm::vec3(im.at(x, std::max(y - 1, 0)))) *
                             0.5f;
        for (int ch = 0; ch < 3; ++ch)
          vw.slack[i][ch] = 0.25f * (gx[ch] * gx[ch] + gy[ch] * gy[ch]);
        vw.clear[i] = t.trimap.label[i] == Trimap::kForeground && vw.z2[i] > tf2 ? 1 : 0;
      }
    }
    const Vec3 c = layout.camera_position(int(v));
    vw.pos = glm::dvec2(c.x * w / st_w, -c.y * h / st_h);
  });
  // The views each is compared with: the others by distance, all or max_views spread evenly.
  double widest = 0.0, nearest = HUGE_VAL;
  for (size_t v = 0; v < nv; ++v) {
    std::vector<std::pair<double, size_t>> by_distance;
    for (size_t j = 0; j < nv; ++j)
      if (j != v) by_distance.push_back({glm::length(views[j].pos - views[v].pos), j});
    std::sort(by_distance.begin(), by_distance.end());
    const size_t keep = std::min(by_distance.size(), size_t(options.max_views));
    for (size_t k = 0; k < keep; ++k) {
      const size_t at = keep == by_distance.size()
                            ? k
                            : size_t(std::lround(double(k) * double(by_distance.size() - 1) /
                                                 double(std::max<size_t>(keep - 1, 1))));
      views[v].others.push_back(by_distance[at].second);
      widest = std::max(widest, by_distance[at].first);
      if (by_distance[at].first > 0.0) nearest = std::min(nearest, by_distance[at].first);
    }
  }
  if (!(widest > 0.0)) throw Error("array: every camera is at the same place");
  const Sweep sweep(views, w, h, options.window / 2);

  ArrayEvidence out;
  double m_lo = 0.0, m_hi = 0.0;
  if (options.near || options.far) {
    if (!options.near || !options.far || !(*options.near > 0.0) || !(*options.far > *options.near))
      throw Error("array: the depth range needs 0 < near < far (metres)");
    m_lo = 1.0 - st_depth / *options.near;
    m_hi = std::min(kMaxM, 1.0 - st_depth / *options.far);
  } else {
    // The range: best depths of textured, clearly foreground pixels of the central views.
    std::vector<std::pair<double, size_t>> central;
    glm::dvec2 mean(0.0);
    for (const View& vw : views) mean += vw.pos / double(nv);
    for (size_t v = 0; v < nv; ++v) central.push_back({glm::length(views[v].pos - mean), v});
    std::sort(central.begin(), central.end());
    central.resize(std::min<size_t>(3, nv));
    const double reach = std::max(8.0, std::min(w, h) / 6.0) / widest;
    const std::vector<double> ms = steps(-reach, std::min(reach, kMaxM), kCoarseStepPx / widest);
    struct Sample {
      size_t view;
      int x, y;
    };
    std::vector<Sample> samples;
    for (const auto& [dist, v] : central) {
      std::vector<size_t> textured;
      const View& vw = views[v];
      for (size_t i = 0; i < n; ++i) {
        if (!vw.clear[i]) continue;
        double g = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double var = vw.noise.variance(c, vw.image->pixels[i][c]);
          g += vw.slack[i][c] / std::max(var, 1e-12);
        }
        if (g >= 3.0 * 0.25) textured.push_back(i);  // a gradient of a noise σ a pixel or more
      }
      const size_t stride = std::max<size_t>(1, textured.size() / kRangeSamples);
      for (size_t k = 0; k < textured.size(); k += stride)
        samples.push_back({v, int(textured[k] % size_t(w)), int(textured[k] / size_t(w))});
    }
    std::vector<double> best(samples.size(), std::nan(""));
    const long off = long(std::ceil(3.0 * widest / nearest / kCoarseStepPx));
    parallel_for(
        0, samples.size(),
        [&](size_t s) {
          thread_local std::vector<double> scratch;
          std::vector<double> curve(ms.size());
          size_t arg = 0;
          for (size_t k = 0; k < ms.size(); ++k) {
            curve[k] = sweep.robust(samples[s].view, samples[s].x, samples[s].y, ms[k], scratch);
            if (!std::isfinite(curve[k])) curve[k] = HUGE_VAL;
            if (curve[k] < curve[arg]) arg = k;
          }
          // A clear minimum: consistent there, clearly worse where the nearest views would be
          // 3 px off (the best half of the views are often the nearest).
          if (!(curve[arg] <= kConsistent)) return;
          for (const long side : {-off, off}) {
            const long k = long(arg) + side;
            if (k >= 0 && k < long(ms.size()) && !(curve[size_t(k)] >= curve[arg] + 2.0)) return;
          }
          best[s] = ms[arg];
        },
        16);
    std::vector<double> found;
    for (double b : best)
      if (std::isfinite(b)) found.push_back(b);
    if (found.size() < kMinRangeSamples) {
      throw Error("array: the object's depth cannot be estimated (" + std::to_string(found.size()) +
                  " textured foreground pixels agree across the views; " +
                  std::to_string(kMinRangeSamples) +
                  " needed): give its range with --depth NEAR:FAR");
    }
    const double margin = 2.0 * kCoarseStepPx / widest;
    m_lo = quantile(found, 0.05) - margin;
    m_hi = std::min(kMaxM, quantile(found, 0.95) + margin);
    out.estimated = true;
  }
  out.near = st_depth / (1.0 - m_lo);
  out.far = st_depth / (1.0 - m_hi);
  const std::vector<double> ms = steps(m_lo, m_hi, kFineStepPx / widest);
  // Depths behind the object's range, to the wall and beyond (a hole's pixel agrees across the
  // views at the wall's depth, and there they see their plates).
  const double m_back = m_hi + 2.0 * kCoarseStepPx / widest;
  const std::vector<double> back =
      m_back < kMaxM ? steps(m_back, kMaxM, kCoarseStepPx / widest) : std::vector<double>{};

  // The candidates and their labels.
  out.labels.assign(nv, std::vector<uint8_t>(n, uint8_t(ArrayLabel::None)));
  out.counts.assign(nv, {});
  std::vector<std::pair<size_t, size_t>> candidates;  // (view, pixel)
  for (size_t v = 0; v < nv; ++v) {
    for (size_t i = 0; i < n; ++i) {
      if (views[v].inside[i] && views[v].z2[i] <= tb2) candidates.push_back({v, i});
    }
  }
  std::vector<uint8_t> decided(candidates.size(), uint8_t(ArrayLabel::None));
  Progress progress("array: pixels swept", candidates.size(), options.quiet);
  parallel_for(
      0, candidates.size(),
      [&](size_t c) {
        thread_local std::vector<double> scratch;
        // Plain names, not a structured binding: the lambda below uses them (clang before 16
        // cannot capture a binding).
        const size_t v = candidates[c].first, i = candidates[c].second;
        const int x = int(i % size_t(w)), y = int(i / size_t(w));
        struct Tick {
          Progress& p;
          ~Tick() { p.advance(); }
        } tick{progress};
        const auto best_of = [&](const std::vector<double>& range, double* at) {
          double best = HUGE_VAL;
          for (double m : range) {
            const double r = sweep.robust(v, x, y, m, scratch);
            if (std::isfinite(r) && r < best) {
              best = r;
              *at = m;
            }
          }
          return best;
        };
        double m_object = 0.0, m_wall = 0.0;
        const double object = best_of(ms, &m_object);
        if (object >= kInconsistent) {
          decided[c] = uint8_t(ArrayLabel::Hole);
          return;
        }
        if (object <= kConsistent) {
          const Sweep::Support s = sweep.support(v, x, y, m_object, tb2);
          if (s.differ >= std::max(1, int(std::ceil(kSupportShare * s.in)))) {
            decided[c] = uint8_t(ArrayLabel::Object);
            return;
          }
        }
        const double wall = back.empty() ? HUGE_VAL : best_of(back, &m_wall);
        if (wall <= kConsistent && wall + kBackgroundGain < object) {
          const Sweep::Support s = sweep.support(v, x, y, m_wall, tb2);
          if (s.agree > 0 && s.differ == 0) decided[c] = uint8_t(ArrayLabel::Hole);
        }
      },
      64);
  progress.finish();
  for (size_t c = 0; c < candidates.size(); ++c)
    out.labels[candidates[c].first][candidates[c].second] = decided[c];

  // Regions decide together where most of them agree.
  for (size_t v = 0; v < nv; ++v) {
    std::vector<uint8_t> is(n, 0), seen(n, 0);
    for (size_t i = 0; i < n; ++i) is[i] = views[v].inside[i] && views[v].z2[i] <= tb2 ? 1 : 0;
    std::vector<uint8_t>& label = out.labels[v];
    std::vector<size_t> stack, members;
    for (size_t start = 0; start < n; ++start) {
      if (!is[start] || seen[start]) continue;
      members.clear();
      stack.assign(1, start);
      seen[start] = 1;
      size_t object = 0, hole = 0;
      while (!stack.empty()) {
        const size_t i = stack.back();
        stack.pop_back();
        members.push_back(i);
        object += label[i] == uint8_t(ArrayLabel::Object);
        hole += label[i] == uint8_t(ArrayLabel::Hole);
        const int x = int(i % size_t(w)), y = int(i / size_t(w));
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
          const size_t j = size_t(ny[k]) * size_t(w) + size_t(nx[k]);
          if (is[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
      }
      const double size = double(members.size()), votes = double(object + hole);
      const ArrayLabel all = votes < kDecidedShare * size           ? ArrayLabel::None
                             : double(object) >= kVoteShare * votes ? ArrayLabel::Object
                             : double(hole) >= kVoteShare * votes   ? ArrayLabel::Hole
                                                                    : ArrayLabel::None;
      if (all != ArrayLabel::None)
        for (size_t i : members) label[i] = uint8_t(all);
      ArrayViewCounts& counts = out.counts[v];
      counts.candidates += members.size();
      for (size_t i : members) {
        counts.object += label[i] == uint8_t(ArrayLabel::Object);
        counts.hole += label[i] == uint8_t(ArrayLabel::Hole);
      }
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace lf::matting
