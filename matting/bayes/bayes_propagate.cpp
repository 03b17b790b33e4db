// The matting Laplacian solve of bayes_propagate.hpp, matrix-free.
//
// For a 3×3 window k with colour mean μ_k and covariance Σ_k (9 pixels), Levin et al.'s
// Laplacian applied to a vector v at pixel i of the window adds
//     v_i − v̄_k − (1/9)·(I_i − μ_k)ᵀ (Σ_k + ε/9·I₃)⁻¹ Σ_{j∈k} (I_j − μ_k) v_j,
// v̄_k the window's mean of v. A product L·v is then one pass over the windows (v̄_k and the
// 3-vector t_k = M_k s_k) and one over the pixels (the sum over the ≤ 9 windows that hold each),
// so nothing of size (pixels × neighbours) is ever stored. The system (L_UU + W)α_U =
// Wα̂_U − L_UK α_K is symmetric positive definite where every connected unknown region meets a
// known pixel or a data weight; Jacobi-preconditioned conjugate gradients from the per-pixel α.
#include "bayes_propagate.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "parallel.hpp"

namespace lf::matting::bayes {

namespace {

struct Window {
  size_t centre;
  std::array<double, 3> mean;
  std::array<double, 6> inverse;  // (Σ + ε/9 I)⁻¹: xx, xy, xz, yy, yz, zz
};

// The inverse of a symmetric positive definite 3×3 (a, b, c / b, d, e / c, e, f) by cofactors.
std::array<double, 6> inverse3(double a, double b, double c, double d, double e, double f) {
  const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
  const double D = a * f - c * c, E = b * c - a * e, F = a * d - b * b;
  const double det = a * A + b * B + c * C;
  if (!(std::abs(det) > 1e-300) || !std::isfinite(det)) return {0, 0, 0, 0, 0, 0};
  return {A / det, B / det, C / det, D / det, E / det, F / det};
}

std::array<double, 3> times(const std::array<double, 6>& m, const std::array<double, 3>& v) {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[1] * v[0] + m[3] * v[1] + m[4] * v[2],
          m[2] * v[0] + m[4] * v[1] + m[5] * v[2]};
}

}  // namespace

PropagateStats propagate_alpha(const Image& image, const std::vector<uint8_t>& unknown,
                               const std::vector<double>& weight, std::vector<float>& alpha,
                               const PropagateOptions& options) {
  const int w = image.width, h = image.height;
  const size_t n = size_t(w) * size_t(h);
  PropagateStats stats;
  if (n == 0 || unknown.size() != n || weight.size() != n || alpha.size() != n) return stats;

  // The unknown pixels and their place in the solve's vectors.
  std::vector<size_t> pixels;
  std::vector<int> slot(n, -1);
  for (size_t i = 0; i < n; ++i) {
    if (!unknown[i]) continue;
    slot[i] = int(pixels.size());
    pixels.push_back(i);
  }
  stats.unknown = pixels.size();
  if (pixels.empty() || w < 3 || h < 3) return stats;

  // Colours, sRGB-encoded (the colour-line model is applied where edges look like edges).
  std::vector<std::array<double, 3>> colour(n);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = image.pixels[i][c];
      colour[i][size_t(c)] = std::isfinite(v) ? linear_to_srgb(std::clamp(v, 0.0f, 1.0f)) : 0.0;
    }

  // Calls fn(centre) for the centre of every 3×3 window that holds pixel i (centres inside the
  // image, so at most 9).
  const auto for_windows_of = [w, h](size_t i, const auto& fn) {
    const int x = int(i % size_t(w)), y = int(i / size_t(w));
    for (int cy = std::max(1, y - 1); cy <= std::min(h - 2, y + 1); ++cy)
      for (int cx = std::max(1, x - 1); cx <= std::min(w - 2, x + 1); ++cx)
        fn(size_t(cy) * size_t(w) + size_t(cx));
  };

  // The windows that hold an unknown pixel: every window around one.
  std::vector<int> window_at(n, -1);
  std::vector<Window> windows;
  for (size_t i : pixels) {
    for_windows_of(i, [&](size_t c) {
      if (window_at[c] >= 0) return;
      window_at[c] = int(windows.size());
      windows.push_back({c, {}, {}});
    });
  }
  const double eps = options.epsilon / 9.0;
  parallel_for(
      0, windows.size(),
      [&](size_t k) {
        Window& win = windows[k];
        std::array<double, 3> mean{0, 0, 0};
        double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto& p = colour[size_t(int64_t(win.centre) + dy * w + dx)];
            for (int c = 0; c < 3; ++c) mean[size_t(c)] += p[size_t(c)] / 9.0;
          }
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto& p = colour[size_t(int64_t(win.centre) + dy * w + dx)];
            const double a = p[0] - mean[0], b = p[1] - mean[1], c = p[2] - mean[2];
            sxx += a * a;
            sxy += a * b;
            sxz += a * c;
            syy += b * b;
            syz += b * c;
            szz += c * c;
          }
        win.mean = mean;
        win.inverse =
            inverse3(sxx / 9 + eps, sxy / 9, sxz / 9, syy / 9 + eps, syz / 9, szz / 9 + eps);
      },
      256);

  // L·v at the unknown pixels, v given at every pixel (full).
  std::vector<std::array<double, 4>> per_window(windows.size());
  auto apply_laplacian = [&](const std::vector<double>& v, std::vector<double>& out) {
    parallel_for(
        0, windows.size(),
        [&](size_t k) {
          const Window& win = windows[k];
          double mean_v = 0.0;
          std::array<double, 3> s{0, 0, 0};
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const size_t j = size_t(int64_t(win.centre) + dy * w + dx);
              mean_v += v[j];
              for (int c = 0; c < 3; ++c)
                s[size_t(c)] += (colour[j][size_t(c)] - win.mean[size_t(c)]) * v[j];
            }
          const std::array<double, 3> t = times(win.inverse, s);
          per_window[k] = {mean_v / 9.0, t[0], t[1], t[2]};
        },
        256);
    parallel_for(
        0, pixels.size(),
        [&](size_t u) {
          const size_t i = pixels[u];
          double sum = 0.0;
          for_windows_of(i, [&](size_t centre) {
            const size_t k = size_t(window_at[centre]);
            const Window& win = windows[k];
            const auto& pw = per_window[k];
            double dot = 0.0;
            for (int c = 0; c < 3; ++c)
              dot += (colour[i][size_t(c)] - win.mean[size_t(c)]) * pw[size_t(c) + 1];
            sum += v[i] - pw[0] - dot / 9.0;
          });
          out[u] = sum;
        },
        256);
  };

  // The diagonal of L_UU + W (Jacobi).
  std::vector<double> diagonal(pixels.size(), 0.0);
  parallel_for(
      0, pixels.size(),
      [&](size_t u) {
        const size_t i = pixels[u];
        double d = 0.0;
        for_windows_of(i, [&](size_t centre) {
          const Window& win = windows[size_t(window_at[centre])];
          std::array<double, 3> e;
          for (int c = 0; c < 3; ++c) e[size_t(c)] = colour[i][size_t(c)] - win.mean[size_t(c)];
          const std::array<double, 3> me = times(win.inverse, e);
          d += 1.0 - 1.0 / 9.0 - (e[0] * me[0] + e[1] * me[1] + e[2] * me[2]) / 9.0;
        });
        const double wt = std::isfinite(weight[i]) ? std::max(weight[i], 0.0) : 0.0;
        diagonal[u] = std::max(d + wt, 1e-9);
      },
      256);

  // Right-hand side: W α̂ − L_UK α_K (L applied to the known values, unknowns at 0).
  std::vector<double> full(n, 0.0);
  for (size_t i = 0; i < n; ++i)
    if (!unknown[i]) full[i] = std::isfinite(alpha[i]) ? double(alpha[i]) : 0.0;
  const size_t m = pixels.size();
  std::vector<double> rhs(m), lk(m);
  apply_laplacian(full, lk);
  std::vector<double> x(m), wts(m);
  for (size_t u = 0; u < m; ++u) {
    const size_t i = pixels[u];
    wts[u] = std::isfinite(weight[i]) ? std::max(weight[i], 0.0) : 0.0;
    const double a0 = std::isfinite(alpha[i]) ? std::clamp(double(alpha[i]), 0.0, 1.0) : 0.5;
    x[u] = a0;
    rhs[u] = wts[u] * a0 - lk[u];
  }
  std::fill(full.begin(), full.end(), 0.0);
  auto apply = [&](const std::vector<double>& v, std::vector<double>& out) {
    for (size_t u = 0; u < m; ++u) full[pixels[u]] = v[u];
    apply_laplacian(full, out);
    for (size_t u = 0; u < m; ++u) out[u] += wts[u] * v[u];
  };
  auto dot = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0.0;
    for (size_t u = 0; u < m; ++u) s += a[u] * b[u];
    return s;
  };

  std::vector<double> r(m), z(m), p(m), q(m);
  apply(x, q);
  for (size_t u = 0; u < m; ++u) r[u] = rhs[u] - q[u];
  const double norm_b = std::sqrt(std::max(dot(rhs, rhs), 1e-300));
  for (size_t u = 0; u < m; ++u) z[u] = r[u] / diagonal[u];
  p = z;
  double rz = dot(r, z);
  int it = 0;
  double rel = std::sqrt(dot(r, r)) / norm_b;
  for (; it < options.max_iterations && rel > options.tolerance; ++it) {
    apply(p, q);
    const double pq = dot(p, q);
    if (!(pq > 0.0) || !std::isfinite(pq)) break;
    const double step = rz / pq;
    for (size_t u = 0; u < m; ++u) {
      x[u] += step * p[u];
      r[u] -= step * q[u];
    }
    for (size_t u = 0; u < m; ++u) z[u] = r[u] / diagonal[u];
    const double rz_next = dot(r, z);
    const double beta = rz_next / rz;
    rz = rz_next;
    for (size_t u = 0; u < m; ++u) p[u] = z[u] + beta * p[u];
    rel = std::sqrt(dot(r, r)) / norm_b;
  }
  stats.iterations = it;
  stats.residual = rel;
  for (size_t u = 0; u < m; ++u) {
    if (std::isfinite(x[u])) alpha[pixels[u]] = float(std::clamp(x[u], 0.0, 1.0));
  }
  return stats;
}

}  // namespace lf::matting::bayes
