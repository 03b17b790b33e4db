// Plane + parallax calibration: the homography fit (DLT with Hartley normalization), the rank-1
// factorization of the residual parallax, the degeneracy checks and the report
// (lf/plane_parallax.hpp).
#include "lf/plane_parallax.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "lf/error.hpp"

namespace lf {
namespace {

std::string camera_label(const std::vector<std::string>& names, int i) {
  if (i >= 0 && size_t(i) < names.size() && !names[size_t(i)].empty())
    return "camera " + std::to_string(i) + " (" + names[size_t(i)] + ")";
  return "camera " + std::to_string(i);
}

bool finite(const Vec2& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// Hartley's normalization: T with T x = s (x - centroid), mean distance sqrt(2) afterwards.
Eigen::Matrix3d normalizing_transform(const std::vector<Vec2>& pts, const char* which) {
  Vec2 c(0.0);
  for (const Vec2& p : pts) c += p;
  c /= double(pts.size());
  double mean_dist = 0.0;
  for (const Vec2& p : pts) mean_dist += glm::length(p - c);
  mean_dist /= double(pts.size());
  if (!(mean_dist > 1e-12 * std::max(1.0, glm::length(c))))
    throw Error(std::string("homography fit: the ") + which +
                " points all coincide (the fit is singular)");
  const double s = std::sqrt(2.0) / mean_dist;
  Eigen::Matrix3d t;
  t << s, 0.0, -s * c.x, 0.0, s, -s * c.y, 0.0, 0.0, 1.0;
  return t;
}

Mat3 to_glm(const Eigen::Matrix3d& m) {
  Mat3 g(0.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g[c][r] = m(r, c);
  return g;
}

}  // namespace

Vec2 apply_homography(const Mat3& h, const Vec2& x) {
  const glm::dvec3 v = h * glm::dvec3(x, 1.0);
  return Vec2(v.x / v.z, v.y / v.z);
}

double homography_rms_px(const Mat3& h, const std::vector<Vec2>& from,
                         const std::vector<Vec2>& to) {
  LF_CHECK(from.size() == to.size() && !from.empty(), "homography_rms_px: point lists");
  double sum = 0.0;
  for (size_t k = 0; k < from.size(); ++k) {
    const Vec2 d = apply_homography(h, from[k]) - to[k];
    sum += glm::dot(d, d);
  }
  return std::sqrt(sum / double(from.size()));
}

Mat3 fit_homography(const std::vector<Vec2>& from, const std::vector<Vec2>& to, bool normalize) {
  if (from.size() != to.size())
    throw Error("homography fit: " + std::to_string(from.size()) + " source points but " +
                std::to_string(to.size()) + " target points");
  if (from.size() < 4)
    throw Error("homography fit: " + std::to_string(from.size()) +
                " correspondences, at least 4 are needed");
  for (size_t k = 0; k < from.size(); ++k)
    if (!finite(from[k]) || !finite(to[k]))
      throw Error("homography fit: point " + std::to_string(k) + " is not finite");

  Eigen::Matrix3d t_from = Eigen::Matrix3d::Identity(), t_to = Eigen::Matrix3d::Identity();
  if (normalize) {
    t_from = normalizing_transform(from, "source");
    t_to = normalizing_transform(to, "target");
  }
  // Two rows per correspondence (x' = H x, h = H's rows): [0 -x y'x; x 0 -x'x]. At least 9 rows
  // (a zero row pads 4 points) so that the SVD has all 9 singular values.
  const size_t n = from.size();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(Eigen::Index(std::max<size_t>(2 * n, 9)), 9);
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d x = t_from * Eigen::Vector3d(from[k].x, from[k].y, 1.0);
    const Eigen::Vector3d y = t_to * Eigen::Vector3d(to[k].x, to[k].y, 1.0);
    const Eigen::Index r = Eigen::Index(2 * k);
    // x and y have w = 1 (affine normalization), so the DLT rows are the usual ones.
    a.block<1, 3>(r, 3) = -y.z() * x.transpose();
    a.block<1, 3>(r, 6) = y.y() * x.transpose();
    a.block<1, 3>(r + 1, 0) = y.z() * x.transpose();
    a.block<1, 3>(r + 1, 6) = -y.x() * x.transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  // In normalized coordinates the system is well scaled, so a second (near-)null direction means
  // the correspondences do not fix H (coincident or collinear points).
  if (normalize && !(sv(7) > 1e-9 * sv(0)))
    throw Error(
        "homography fit: the points are degenerate (collinear or coincident), the fit is "
        "singular");
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  if (normalize && !(std::abs(hn.determinant()) > 1e-12))
    throw Error("homography fit: the fitted homography is singular (degenerate points)");
  Eigen::Matrix3d hm = t_to.inverse() * hn * t_from;
  const double norm = hm.norm();
  if (!(norm > 0.0) || !std::isfinite(norm) || hm.determinant() == 0.0)
    throw Error("homography fit: the fitted homography is singular");
  hm /= norm;
  if (hm(2, 2) < 0.0) hm = -hm;
  return to_glm(hm);
}

void fit_plane_homographies(const PlaneParallaxInput& input, std::vector<Mat3>& homographies,
                            std::vector<double>& rms_px) {
  const int n = int(input.plane_points.size());
  if (n < 1) throw Error("plane + parallax: no cameras");
  if (input.reference < 0 || input.reference >= n)
    throw Error("plane + parallax: reference camera " + std::to_string(input.reference) +
                " is not one of the " + std::to_string(n) + " cameras");
  const auto& ref = input.plane_points[size_t(input.reference)];
  const std::string ref_label = camera_label(input.camera_names, input.reference);
  if (ref.size() < 4)
    throw Error("plane + parallax: " + std::to_string(ref.size()) + " plane points in the " +
                "reference " + ref_label + ", at least 4 are needed");
  homographies.assign(size_t(n), Mat3(1.0));
  rms_px.assign(size_t(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const auto& pts = input.plane_points[size_t(i)];
    const std::string label = camera_label(input.camera_names, i);
    if (pts.size() != ref.size())
      throw Error("plane + parallax: " + label + " has " + std::to_string(pts.size()) +
                  " plane points, the reference " + ref_label + " has " +
                  std::to_string(ref.size()) + " (a point is missing)");
    for (size_t k = 0; k < pts.size(); ++k)
      if (!finite(pts[k]))
        throw Error("plane + parallax: " + label + ": plane point " + std::to_string(k) +
                    " is missing (not finite)");
    if (i == input.reference) continue;
    try {
      homographies[size_t(i)] = fit_homography(pts, ref, true);
    } catch (const Error& e) {
      throw Error("plane + parallax: " + label + ": " + e.what());
    }
    rms_px[size_t(i)] = homography_rms_px(homographies[size_t(i)], pts, ref);
  }
}

ParallaxFactorization factor_parallax(const std::vector<std::vector<Vec2>>& parallax,
                                      int reference) {
  LF_CHECK(!parallax.empty() && !parallax[0].empty(), "factor_parallax: empty parallax matrix");
  const size_t n = parallax.size(), p = parallax[0].size();
  Eigen::MatrixXd m(Eigen::Index(2 * n), Eigen::Index(p));
  for (size_t i = 0; i < n; ++i) {
    LF_CHECK(parallax[i].size() == p, "factor_parallax: ragged parallax matrix");
    for (size_t j = 0; j < p; ++j) {
      m(Eigen::Index(2 * i), Eigen::Index(j)) = parallax[i][j].x;
      m(Eigen::Index(2 * i + 1), Eigen::Index(j)) = parallax[i][j].y;
    }
  }
  LF_CHECK(m.allFinite(), "factor_parallax: non-finite parallax");
  Eigen::BDCSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  ParallaxFactorization f;
  f.first_singular = sv(0);
  f.second_singular = sv.size() > 1 ? sv(1) : 0.0;
  f.singular_ratio = sv(0) > 0.0 ? f.second_singular / sv(0) : 0.0;

  const Eigen::VectorXd u = svd.matrixU().col(0), v = svd.matrixV().col(0);
  // positions_i = sqrt(n) u_i (RMS length 1), d_j = s1 v_j / sqrt(n): positions d^T = s1 u v^T.
  double sign = v.sum() < 0.0 ? -1.0 : 1.0;
  const double root_n = std::sqrt(double(n));
  f.positions.resize(n);
  for (size_t i = 0; i < n; ++i)
    f.positions[i] = sign * root_n * Vec2(u(Eigen::Index(2 * i)), u(Eigen::Index(2 * i + 1)));
  f.relative_depths.resize(p);
  for (size_t j = 0; j < p; ++j) f.relative_depths[j] = sign * sv(0) * v(Eigen::Index(j)) / root_n;

  const Eigen::MatrixXd rest = m - sv(0) * u * v.transpose();
  double sum_rest = 0.0, sum_all = 0.0;
  size_t count = 0;
  for (size_t i = 0; i < n; ++i) {
    if (int(i) == reference) continue;
    for (Eigen::Index r = Eigen::Index(2 * i); r < Eigen::Index(2 * i + 2); ++r) {
      sum_rest += rest.row(r).squaredNorm();
      sum_all += m.row(r).squaredNorm();
      count += p;
    }
  }
  if (count > 0) {
    f.rank1_residual_px = std::sqrt(sum_rest / double(count));
    f.parallax_rms_px = std::sqrt(sum_all / double(count));
  }
  return f;
}

PlaneParallaxResult solve_plane_parallax(const PlaneParallaxInput& input) {
  PlaneParallaxResult result;
  result.reference = input.reference;
  fit_plane_homographies(input, result.homographies, result.homography_rms_px);
  const size_t n = input.plane_points.size();
  const int r = input.reference;
  const std::string ref_label = camera_label(input.camera_names, r);

  if (input.offplane_points.size() != n)
    throw Error("plane + parallax: off-plane points are given for " +
                std::to_string(input.offplane_points.size()) + " cameras, plane points for " +
                std::to_string(n));
  const auto& ref_off = input.offplane_points[size_t(r)];
  if (ref_off.size() < 2)
    throw Error("plane + parallax: " + std::to_string(ref_off.size()) +
                " off-plane points in the reference " + ref_label +
                ", at least 2 are needed for the factorization");
  double coord_scale = 1.0;
  std::vector<std::vector<Vec2>> parallax(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& pts = input.offplane_points[i];
    const std::string label = camera_label(input.camera_names, int(i));
    if (pts.size() != ref_off.size())
      throw Error("plane + parallax: " + label + " has " + std::to_string(pts.size()) +
                  " off-plane points, the reference " + ref_label + " has " +
                  std::to_string(ref_off.size()) + " (a point is missing)");
    parallax[i].resize(pts.size());
    for (size_t j = 0; j < pts.size(); ++j) {
      if (!finite(pts[j]))
        throw Error("plane + parallax: " + label + ": off-plane point " + std::to_string(j) +
                    " is missing (not finite)");
      coord_scale = std::max({coord_scale, std::abs(pts[j].x), std::abs(pts[j].y)});
      const Vec2 w = int(i) == r ? pts[j] : apply_homography(result.homographies[i], pts[j]);
      if (!finite(w))
        throw Error("plane + parallax: " + label + ": off-plane point " + std::to_string(j) +
                    " maps to infinity under the plane homography");
      parallax[i][j] = w - ref_off[j];
    }
  }

  const ParallaxFactorization f = factor_parallax(parallax, r);
  // The noise level of one parallax component, from the plane fit: per-coordinate variance of
  // the plane residuals over their degrees of freedom (2 per point, 8 per homography).
  const size_t plane_n = input.plane_points[size_t(r)].size();
  double res_sum = 0.0, dof = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (int(i) == r) continue;
    res_sum += result.homography_rms_px[i] * result.homography_rms_px[i] * double(plane_n);
    dof += 2.0 * double(plane_n) - 8.0;
  }
  const double sigma = dof > 0.0 ? std::sqrt(res_sum / dof) : 0.0;
  const double rows = 2.0 * double(std::max<size_t>(n - 1, 1)), cols = double(ref_off.size());
  const double noise_singular = 3.0 * sigma * (std::sqrt(rows) + std::sqrt(cols));
  if (!(f.parallax_rms_px > 1e-9 * coord_scale) || !(f.first_singular > noise_singular)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "largest singular value %.3g px against %.3g px expected from the plane fit's "
                  "noise of %.3g px",
                  f.first_singular, noise_singular, sigma);
    throw Error(std::string("plane + parallax: the off-plane points show no parallax (they lie "
                            "on the reference plane; ") +
                buf + "), so the factorization is undetermined");
  }

  result.positions = f.positions;
  result.relative_depths = f.relative_depths;
  result.rank1_residual_px = f.rank1_residual_px;
  result.parallax_rms_px = f.parallax_rms_px;
  result.singular_ratio = f.singular_ratio;
  result.scale_factor = 1.0;

  const PlaneParallaxScale& s = input.scale;
  if (s.camera_a >= 0 || s.camera_b >= 0) {
    if (s.camera_a < 0 || s.camera_b < 0 || size_t(s.camera_a) >= n || size_t(s.camera_b) >= n)
      throw Error("plane + parallax: scale cameras " + std::to_string(s.camera_a) + " and " +
                  std::to_string(s.camera_b) + " are not both among the " + std::to_string(n) +
                  " cameras");
    if (!(s.distance > 0.0) || !std::isfinite(s.distance))
      throw Error("plane + parallax: the scale distance must be positive and finite");
    const double d =
        glm::length(result.positions[size_t(s.camera_a)] - result.positions[size_t(s.camera_b)]);
    if (!(d > 1e-12))
      throw Error("plane + parallax: the scale " + camera_label(input.camera_names, s.camera_a) +
                  " and " + camera_label(input.camera_names, s.camera_b) +
                  " have the same recovered position; pick two cameras apart");
    const double k = s.distance / d;
    for (Vec2& pos : result.positions) pos *= k;
    for (double& dj : result.relative_depths) dj /= k;
    result.scale_factor = k;
  }
  return result;
}

std::string plane_parallax_report(const PlaneParallaxResult& result,
                                  const std::vector<std::string>& camera_names) {
  std::ostringstream o;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "plane + parallax: %zu cameras, reference %s, %zu off-plane points\n",
                result.homographies.size(), camera_label(camera_names, result.reference).c_str(),
                result.relative_depths.size());
  o << buf;
  for (size_t i = 0; i < result.homographies.size(); ++i) {
    const Mat3& h = result.homographies[i];
    // Scaled so that H[2][2] = 1 where possible, for reading.
    const double w = std::abs(h[2][2]) > 1e-300 ? h[2][2] : 1.0;
    std::snprintf(buf, sizeof buf,
                  "  %-28s H = [%.6g %.6g %.6g; %.6g %.6g %.6g; %.6g %.6g %.6g]  rms %.4f px",
                  camera_label(camera_names, int(i)).c_str(), h[0][0] / w, h[1][0] / w, h[2][0] / w,
                  h[0][1] / w, h[1][1] / w, h[2][1] / w, h[0][2] / w, h[1][2] / w, h[2][2] / w,
                  i < result.homography_rms_px.size() ? result.homography_rms_px[i] : 0.0);
    o << buf;
    if (i < result.positions.size()) {
      std::snprintf(buf, sizeof buf, "  position (%.6g, %.6g)", result.positions[i].x,
                    result.positions[i].y);
      o << buf;
    }
    o << "\n";
  }
  std::snprintf(buf, sizeof buf,
                "  parallax rms %.4f px, rank-1 residual %.4f px, singular ratio s2/s1 %.4g "
                "(near 0 is good), scale factor %.6g\n",
                result.parallax_rms_px, result.rank1_residual_px, result.singular_ratio,
                result.scale_factor);
  o << buf;
  return o.str();
}

}  // namespace lf
