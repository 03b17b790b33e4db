// Plane + parallax calibration (calib/parallax/, lf/plane_parallax.hpp): the Hartley-normalized
// homography fit, the rank-1 factorization on a synthetic 16 x 16 array with known answers, the
// degenerate inputs, and the real Lytro 7 x 7 checkerboard views.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "lf/plane_parallax.hpp"
#include "test_support.hpp"

namespace lf {
namespace {

Mat3 rotation_from(const Vec3& axis_angle) {
  const double a = glm::length(axis_angle);
  if (a == 0.0) return Mat3(1.0);
  const Vec3 k = axis_angle / a;
  Mat3 kx(0.0);  // cross-product matrix, column-major
  kx[1][0] = -k.z;
  kx[0][1] = k.z;
  kx[2][0] = k.y;
  kx[0][2] = -k.y;
  kx[2][1] = -k.x;
  kx[1][2] = k.x;
  return Mat3(1.0) + std::sin(a) * kx + (1.0 - std::cos(a)) * kx * kx;
}

Mat3 k_matrix(const Intrinsics& k) {
  Mat3 m(1.0);
  m[0][0] = k.fx;
  m[1][1] = k.fy;
  m[2][0] = k.cx;
  m[2][1] = k.cy;
  return m;
}

Mat3 unit_homography(Mat3 h) {
  double n = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) n += h[c][r] * h[c][r];
  h *= 1.0 / std::sqrt(n);
  if (h[2][2] < 0.0) h *= -1.0;
  return h;
}

double max_abs_diff(const Mat3& a, const Mat3& b) {
  double m = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}

// A camera array on the plane z = 0 of the reference camera's frame (x right, y down, z
// forward), looking along +z with small rotations and focal differences, a reference plane at
// z = z0 and points off it.
struct Array {
  std::vector<CameraModel> cameras;
  std::vector<Vec3> plane, offplane;
  int reference = 0;
  double pitch = 0.05, z0 = 2.0;
  int side = 16;
};

Array make_array(int side, double rotation_deg, double focal_spread, uint32_t seed) {
  Array a;
  a.side = side;
  a.reference = (side / 2) * side + side / 2;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int r = 0; r < side; ++r)
    for (int c = 0; c < side; ++c) {
      CameraModel cam;
      const bool ref = r * side + c == a.reference;
      const double f = 800.0 * (1.0 + (ref ? 0.0 : focal_spread * u(rng)));
      cam.intrinsics = Intrinsics{f, f, 640.0, 480.0};
      cam.center = Vec3((c - side / 2) * a.pitch, (r - side / 2) * a.pitch, 0.0);
      const double rad = rotation_deg * 3.14159265358979 / 180.0;
      if (!ref) cam.rotation = rotation_from(Vec3(u(rng), u(rng), u(rng)) * rad);
      a.cameras.push_back(cam);
    }
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 9; ++i) a.plane.emplace_back(-0.4 + 0.1 * i, -0.3 + 0.1 * j, a.z0);
  const double depths[] = {1.2, 1.5, 3.0, 4.0, 6.0};
  for (double z : depths)
    for (int k = 0; k < 12; ++k) a.offplane.emplace_back(0.3 * u(rng), 0.3 * u(rng), z);
  return a;
}

PlaneParallaxInput observe(const Array& a, double noise_px, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, noise_px);
  PlaneParallaxInput in;
  in.reference = a.reference;
  for (const CameraModel& cam : a.cameras) {
    std::vector<Vec2> p, q;
    for (const Vec3& x : a.plane) p.push_back(*project(cam, x) + Vec2(g(rng), g(rng)));
    for (const Vec3& x : a.offplane) q.push_back(*project(cam, x) + Vec2(g(rng), g(rng)));
    in.plane_points.push_back(p);
    in.offplane_points.push_back(q);
  }
  return in;
}

// The plane-induced homography camera i -> reference: K_r (I + C_i n^T / z0) R_i^T K_i^-1.
Mat3 true_homography(const Array& a, int i) {
  const CameraModel& cam = a.cameras[size_t(i)];
  const CameraModel& ref = a.cameras[size_t(a.reference)];
  const Mat3 plane = Mat3(1.0) + glm::outerProduct(cam.center - ref.center, Vec3(0, 0, 1)) / a.z0;
  return k_matrix(ref.intrinsics) * plane * glm::transpose(cam.rotation) *
         glm::inverse(k_matrix(cam.intrinsics));
}

// The least-squares similarity (scale, proper rotation, translation) taking `from` onto `to`
// (Umeyama in 2D); returns the largest residual distance, and the scale and angle.
double align_similarity(const std::vector<Vec2>& from, const std::vector<Vec2>& to, double* scale,
                        double* angle) {
  Vec2 cf(0.0), ct(0.0);
  for (size_t k = 0; k < from.size(); ++k) {
    cf += from[k];
    ct += to[k];
  }
  cf /= double(from.size());
  ct /= double(to.size());
  double sxx = 0.0, sxy = 0.0, var = 0.0;
  for (size_t k = 0; k < from.size(); ++k) {
    const Vec2 p = from[k] - cf, q = to[k] - ct;
    sxx += p.x * q.x + p.y * q.y;  // cos part
    sxy += p.x * q.y - p.y * q.x;  // sin part
    var += glm::dot(p, p);
  }
  const double th = std::atan2(sxy, sxx);
  const double s = std::sqrt(sxx * sxx + sxy * sxy) / var;
  double worst = 0.0;
  for (size_t k = 0; k < from.size(); ++k) {
    const Vec2 p = from[k] - cf;
    const Vec2 m = ct + s * Vec2(std::cos(th) * p.x - std::sin(th) * p.y,
                                 std::sin(th) * p.x + std::cos(th) * p.y);
    worst = std::max(worst, glm::length(m - to[k]));
  }
  *scale = s;
  *angle = th;
  return worst;
}

std::vector<Vec2> true_positions(const Array& a) {
  std::vector<Vec2> t;
  for (const CameraModel& c : a.cameras)
    t.emplace_back(c.center.x - a.cameras[size_t(a.reference)].center.x,
                   c.center.y - a.cameras[size_t(a.reference)].center.y);
  return t;
}

TEST(PlaneParallax, NoisySixteenBySixteenArrayRecoversPositionsWithinTwoPercentOfPitch) {
  const Array a = make_array(16, 0.5, 0.01, 7);
  PlaneParallaxInput in = observe(a, 0.1, 11);
  in.scale = PlaneParallaxScale{a.reference, a.reference + 1, a.pitch};
  const PlaneParallaxResult r = solve_plane_parallax(in);
  ASSERT_EQ(r.positions.size(), a.cameras.size());
  ASSERT_EQ(r.relative_depths.size(), a.offplane.size());

  double scale = 0.0, angle = 0.0;
  const double worst = align_similarity(r.positions, true_positions(a), &scale, &angle);
  std::printf(
      "16x16, 0.1 px noise: worst position error %.4f pitch, similarity scale %.4f, "
      "angle %.4f rad, rank-1 residual %.4f px, singular ratio %.5f, parallax rms %.3f "
      "px\n",
      worst / a.pitch, scale, angle, r.rank1_residual_px, r.singular_ratio, r.parallax_rms_px);
  EXPECT_LT(worst, 0.02 * a.pitch);
  // The scale fix by one known neighbour distance is already close to the truth; the image axes
  // are the reference camera's, which are the rig's x and y here (no rotation, no reflection).
  EXPECT_NEAR(scale, 1.0, 0.02);
  EXPECT_NEAR(angle, 0.0, 0.01);
  // Parallax components carry the noise of two points (camera and reference), sqrt(2) 0.1 px,
  // less what the rank-1 part and the homographies absorb.
  EXPECT_GT(r.rank1_residual_px, 0.06);
  EXPECT_LT(r.rank1_residual_px, 0.18);
  EXPECT_LT(r.singular_ratio, 0.02);
  for (double rms : r.homography_rms_px) EXPECT_LT(rms, 0.25);
  // Relative depths follow f (1/z0 - 1/z) in pixels per metre once the scale is metres.
  for (size_t j = 0; j < a.offplane.size(); ++j) {
    const double expect = 800.0 * (1.0 / a.z0 - 1.0 / a.offplane[j].z);
    EXPECT_NEAR(r.relative_depths[j], expect, 0.02 * std::abs(expect) + 0.5) << "point " << j;
  }
  EXPECT_NE(plane_parallax_report(r, {}).find("singular ratio"), std::string::npos);
}

TEST(PlaneParallax, ExactDataGivesExactHomographiesAndZeroResidual) {
  const Array a = make_array(6, 1.0, 0.02, 3);
  const PlaneParallaxInput in = observe(a, 0.0, 1);
  const PlaneParallaxResult r = solve_plane_parallax(in);
  double worst_h = 0.0, worst_rms = 0.0;
  for (int i = 0; i < int(a.cameras.size()); ++i) {
    const Mat3 t = unit_homography(true_homography(a, i));
    worst_h = std::max(worst_h, max_abs_diff(unit_homography(r.homographies[size_t(i)]), t));
    worst_rms = std::max(worst_rms, r.homography_rms_px[size_t(i)]);
  }
  double scale = 0.0, angle = 0.0;
  const double worst = align_similarity(r.positions, true_positions(a), &scale, &angle);
  std::printf(
      "exact: homography max element error %.3g (unit norm), fit rms %.3g px, rank-1 "
      "residual %.3g px, ratio %.3g, position error %.3g pitch\n",
      worst_h, worst_rms, r.rank1_residual_px, r.singular_ratio, worst / a.pitch);
  EXPECT_LT(worst_h, 1e-9);
  EXPECT_LT(worst_rms, 1e-8);
  EXPECT_LT(r.rank1_residual_px, 1e-8);
  EXPECT_LT(r.singular_ratio, 1e-9);
  EXPECT_LT(worst, 1e-9 * a.pitch);
  EXPECT_NEAR(angle, 0.0, 1e-9);
  // Unscaled: positions have RMS length 1 and reproduce the parallax: pos_i d_j = p_ij.
  double sum = 0.0;
  for (const Vec2& p : r.positions) sum += glm::dot(p, p);
  EXPECT_NEAR(std::sqrt(sum / double(r.positions.size())), 1.0, 1e-12);
  const int i = 0, j = 5;
  const Vec2 par = apply_homography(r.homographies[i], in.offplane_points[i][j]) -
                   in.offplane_points[size_t(a.reference)][j];
  EXPECT_LT(glm::length(par - r.positions[i] * r.relative_depths[j]), 1e-8);
}

// The reprojection error against the noise-free targets of the normalized and the raw fit of a
// small target (5 x 5 points `span` px apart) imaged near pixel (1e4, 1.2e4).
void ill_conditioned_fits(double span, double noise_px, double* normalized, double* raw) {
  Mat3 h(1.0);
  h[0][0] = 1.02;
  h[1][0] = 0.03;
  h[2][0] = 150.0;
  h[0][1] = -0.02;
  h[1][1] = 0.98;
  h[2][1] = -80.0;
  h[0][2] = 2e-6;
  h[1][2] = -1e-6;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, noise_px);
  std::vector<Vec2> from, to, to_exact;
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) {
      const Vec2 p(1e4 + span * x, 1.2e4 + span * y);
      from.push_back(p);
      to_exact.push_back(apply_homography(h, p));
      to.push_back(to_exact.back() + Vec2(g(rng), g(rng)));
    }
  *normalized = homography_rms_px(fit_homography(from, to, true), from, to_exact);
  *raw = homography_rms_px(fit_homography(from, to, false), from, to_exact);
}

TEST(PlaneParallax, HartleyNormalizationMattersOnIllConditionedCoordinates) {
  // The raw DLT system mixes entries of 1 and 1e8: exact correspondences of a 6 px target lose
  // most of their digits, and with noise the algebraic error weights the rows badly.
  double en = 0.0, eu = 0.0;
  ill_conditioned_fits(1.5, 0.0, &en, &eu);
  std::printf("ill-conditioned, exact, 6 px target: normalized fit error %.3g px, raw %.3g px\n",
              en, eu);
  EXPECT_LT(en, 1e-9);
  EXPECT_GT(eu, 1e-7);
  EXPECT_GT(eu, 1e3 * en);
  ill_conditioned_fits(20.0, 1e-3, &en, &eu);
  std::printf("ill-conditioned, 1e-3 px noise, 80 px target: normalized %.3g px, raw %.3g px\n", en,
              eu);
  EXPECT_LT(en, 1e-3);  // below the noise: 25 points fix 8 parameters
  EXPECT_GT(eu, 10.0 * en);
}

TEST(PlaneParallax, HomographyFitDegenerateInputsAreErrors) {
  const std::vector<Vec2> three{{0, 0}, {1, 0}, {0, 1}};
  EXPECT_NE(test::error_of([&] { fit_homography(three, three); }).find("at least 4"),
            std::string::npos);
  const std::vector<Vec2> line{{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}};
  EXPECT_NE(test::error_of([&] { fit_homography(line, line); }).find("singular"),
            std::string::npos);
  const std::vector<Vec2> same(6, Vec2(3.0, 4.0));
  EXPECT_NE(test::error_of([&] { fit_homography(same, same); }).find("coincide"),
            std::string::npos);
  const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<Vec2> collapsed{{0, 0}, {1, 0}, {2, 0}, {3, 0}};  // maps onto a line
  EXPECT_NE(test::error_of([&] { fit_homography(square, collapsed); }).find("singular"),
            std::string::npos);
  // Four points in general position fit exactly.
  const std::vector<Vec2> quad{{0, 0}, {2, 0.1}, {2.2, 1.9}, {-0.1, 1.7}};
  EXPECT_LT(homography_rms_px(fit_homography(square, quad), square, quad), 1e-12);
}

TEST(PlaneParallax, DegenerateArraysAreErrorsNamingWhat) {
  const Array a = make_array(4, 0.5, 0.0, 9);
  const PlaneParallaxInput good = observe(a, 0.05, 2);
  ASSERT_NO_THROW(solve_plane_parallax(good));

  PlaneParallaxInput few = good;
  for (auto& pts : few.plane_points) pts.resize(3);
  EXPECT_NE(test::error_of([&] { solve_plane_parallax(few); }).find("at least 4"),
            std::string::npos);

  PlaneParallaxInput missing = good;
  missing.plane_points[5].pop_back();
  EXPECT_NE(test::error_of([&] { solve_plane_parallax(missing); }).find("camera 5"),
            std::string::npos);
  PlaneParallaxInput missing_off = good;
  missing_off.offplane_points[7].erase(missing_off.offplane_points[7].begin());
  std::string msg = test::error_of([&] { solve_plane_parallax(missing_off); });
  EXPECT_NE(msg.find("camera 7"), std::string::npos) << msg;
  PlaneParallaxInput nan = good;
  nan.camera_names.assign(a.cameras.size(), "cam");
  nan.camera_names[3] = "cam_0_3";
  nan.offplane_points[3][2] = Vec2(std::nan(""), 1.0);
  msg = test::error_of([&] { solve_plane_parallax(nan); });
  EXPECT_NE(msg.find("cam_0_3"), std::string::npos) << msg;

  // Off-plane points that lie on the plane: no parallax, exact and with noise.
  Array on = a;
  on.offplane.clear();
  for (int k = 0; k < 20; ++k) on.offplane.emplace_back(-0.3 + 0.03 * k, 0.1 - 0.01 * k, a.z0);
  for (double noise : {0.0, 0.1}) {
    msg = test::error_of([&] { solve_plane_parallax(observe(on, noise, 4)); });
    EXPECT_NE(msg.find("no parallax"), std::string::npos) << noise << ": " << msg;
  }

  PlaneParallaxInput collinear = good;
  for (auto& pts : collinear.plane_points)
    for (size_t k = 0; k < pts.size(); ++k) pts[k] = Vec2(10.0 + k, 20.0 + 2.0 * k);
  msg = test::error_of([&] { solve_plane_parallax(collinear); });
  EXPECT_NE(msg.find("singular"), std::string::npos) << msg;

  PlaneParallaxInput one_off = good;
  for (auto& pts : one_off.offplane_points) pts.resize(1);
  EXPECT_NE(test::error_of([&] { solve_plane_parallax(one_off); }).find("at least 2"),
            std::string::npos);
  PlaneParallaxInput bad_ref = good;
  bad_ref.reference = 99;
  EXPECT_NE(test::error_of([&] { solve_plane_parallax(bad_ref); }).find("reference camera 99"),
            std::string::npos);
}

TEST(PlaneParallax, CamerasOffTheirPlaneBreakTheRankOneModel) {
  // The model holds for camera centres on one plane; moving some cameras 5 cm along the optical
  // axis adds parallax that no rank-1 matrix explains, and the figures must show it.
  Array a = make_array(8, 0.3, 0.0, 21);
  const PlaneParallaxResult good = solve_plane_parallax(observe(a, 0.05, 6));
  for (size_t i = 0; i < a.cameras.size(); i += 5)
    if (int(i) != a.reference) a.cameras[i].center.z = 0.05;
  const PlaneParallaxResult bad = solve_plane_parallax(observe(a, 0.05, 6));
  std::printf("off-plane cameras: rank-1 residual %.3f px (coplanar %.3f px), ratio %.4f (%.4f)\n",
              bad.rank1_residual_px, good.rank1_residual_px, bad.singular_ratio,
              good.singular_ratio);
  EXPECT_LT(good.rank1_residual_px, 0.1);
  EXPECT_GT(bad.rank1_residual_px, 5.0 * good.rank1_residual_px);
  EXPECT_GT(bad.singular_ratio, 5.0 * good.singular_ratio);
}

TEST(PlaneParallax, ScaleFixAndReport) {
  const Array a = make_array(4, 0.2, 0.0, 13);
  PlaneParallaxInput in = observe(a, 0.0, 1);
  in.camera_names.assign(a.cameras.size(), "");
  for (size_t i = 0; i < a.cameras.size(); ++i) in.camera_names[i] = "cam" + std::to_string(i);
  in.scale = PlaneParallaxScale{0, 3, 3.0 * a.pitch};  // cameras 0 and 3 are three pitches apart
  const PlaneParallaxResult r = solve_plane_parallax(in);
  const std::vector<Vec2> truth = true_positions(a);
  for (size_t i = 0; i < truth.size(); ++i)
    EXPECT_LT(glm::length(r.positions[i] - truth[i]), 1e-9) << "camera " << i;
  EXPECT_LT(glm::length(r.positions[size_t(a.reference)]), 1e-12);
  const std::string report = plane_parallax_report(r, in.camera_names);
  EXPECT_NE(report.find("cam15"), std::string::npos) << report;
  EXPECT_NE(report.find("rank-1 residual"), std::string::npos) << report;
  EXPECT_NE(report.find("reference camera 10 (cam10)"), std::string::npos) << report;

  in.scale = PlaneParallaxScale{2, 2, 0.1};
  EXPECT_NE(test::error_of([&] { solve_plane_parallax(in); }).find("same recovered position"),
            std::string::npos);
  in.scale = PlaneParallaxScale{0, 40, 0.1};
  EXPECT_NE(test::error_of([&] { solve_plane_parallax(in); }).find("scale cameras 0 and 40"),
            std::string::npos);
}

// Renders a camera's view of a checkerboard: `cols` x `rows` inner corners of `square` metres,
// with a white margin of one square, on a plane through `origin` spanned by unit vectors e1, e2
// (corner (i, j) at origin + (i + 1) square e1 + (j + 1) square e2), grey elsewhere, 3 x 3
// samples per pixel.
Image render_board(const CameraModel& cam, int w, int h, const Vec3& origin, const Vec3& e1,
                   const Vec3& e2, int cols, int rows, double square) {
  Image img(w, h);
  const Vec3 n = glm::cross(e1, e2);
  const Mat3 to_rig = glm::transpose(cam.rotation);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sum = 0.0f;
      for (int sy = 0; sy < 3; ++sy)
        for (int sx = 0; sx < 3; ++sx) {
          const Vec2 px(x - 1.0 / 3.0 + sx / 3.0, y - 1.0 / 3.0 + sy / 3.0);
          const Vec2 nc = to_normalized(cam.intrinsics, px);
          const Vec3 d = to_rig * Vec3(nc, 1.0);
          const double t = glm::dot(n, origin - cam.center) / glm::dot(n, d);
          const Vec3 p = cam.center + t * d - origin;
          const double u = glm::dot(p, e1) / square, v = glm::dot(p, e2) / square;
          float value = 0.3f;
          if (u >= -1.0 && u < cols + 2.0 && v >= -1.0 && v < rows + 2.0) {
            value = 0.9f;
            if (u >= 0.0 && u < cols + 1.0 && v >= 0.0 && v < rows + 1.0 &&
                (int(std::floor(u)) + int(std::floor(v))) % 2 == 0)
              value = 0.02f;
          }
          sum += value;
        }
      img.at(x, y) = Rgba(sum / 9.0f, sum / 9.0f, sum / 9.0f, 1.0f);
    }
  return img;
}

TEST(PlaneParallax, FromRenderedCheckerboardShots) {
  // A 3 x 3 array (pitch 10 cm) photographs a board at 1 m (the plane) and the same board at
  // 1.6 m (the off-plane points); detection, ordering and the solve recover the positions.
  const std::filesystem::path dir = test::scratch_dir();
  const int cols = 8, rows = 6, w = 480, h = 360;
  const double pitch = 0.1;
  std::vector<CameraModel> cams;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      CameraModel cam;
      cam.intrinsics = Intrinsics{450.0, 450.0, 239.5, 179.5};
      cam.center = Vec3((c - 1) * pitch, (r - 1) * pitch, 0.0);
      if (r * 3 + c != 4) cam.rotation = rotation_from(Vec3(u(rng), u(rng), u(rng)) * 0.005);
      cams.push_back(cam);
    }
  const double tilt = 0.05;
  const Vec3 e1(std::cos(tilt), std::sin(tilt), 0.0), e2(-std::sin(tilt), std::cos(tilt), 0.0);
  PlaneParallaxImages images;
  images.cols = cols;
  images.rows = rows;
  images.reference = 4;
  for (size_t i = 0; i < cams.size(); ++i) {
    // Laid out as `lfedit calib --plane-parallax` reads them: one folder per camera.
    const std::string name = "cam" + std::to_string(i);
    std::filesystem::create_directories(dir / name);
    images.plane_shots.push_back(dir / name / "plane.png");
    images.offplane_shots.push_back(dir / name / "off.png");
    images.camera_names.push_back(name);
    write_image(images.plane_shots.back(),
                render_board(cams[i], w, h, Vec3(-0.18, -0.14, 1.0), e1, e2, cols, rows, 0.04));
    write_image(images.offplane_shots.back(),
                render_board(cams[i], w, h, Vec3(-0.25, -0.2, 1.6), e2, -e1, cols, rows, 0.06));
  }
  PlaneParallaxInput in = plane_parallax_input_from_images(images);
  in.scale = PlaneParallaxScale{4, 5, pitch};
  const PlaneParallaxResult r = solve_plane_parallax(in);
  std::vector<Vec2> truth;
  for (const CameraModel& c : cams) truth.emplace_back(c.center.x, c.center.y);
  double scale = 0.0, angle = 0.0;
  const double worst = align_similarity(r.positions, truth, &scale, &angle);
  double worst_h = 0.0;
  for (double v : r.homography_rms_px) worst_h = std::max(worst_h, v);
  std::printf(
      "rendered boards: worst position error %.4f pitch, scale %.4f, fit rms %.3f px, "
      "rank-1 residual %.3f px, ratio %.4f\n",
      worst / pitch, scale, worst_h, r.rank1_residual_px, r.singular_ratio);
  EXPECT_LT(worst, 0.02 * pitch);
  EXPECT_NEAR(scale, 1.0, 0.02);
  EXPECT_NEAR(angle, 0.0, 0.02);
  // Sub-pixel corners (of anti-aliased 8-bit renderings) on both boards.
  EXPECT_LT(worst_h, 0.25);
  EXPECT_LT(r.rank1_residual_px, 0.2);
  EXPECT_LT(r.singular_ratio, 0.01);

  // The same through the command: the centre camera is the reference, --pitch scales by its
  // right neighbour, so the left neighbour is one pitch away and a corner camera sqrt(2).
  const test::CommandResult cli = test::run_lfedit(
      "calib --plane-parallax " + dir.string() +
      " --board 8x6 --grid 3x3 --plane-shot plane.png --offplane-shot off.png --pitch 0.1");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_NE(cli.output.find("rank-1 residual"), std::string::npos) << cli.output;
  auto position_of = [&](const std::string& camera) {
    // Past the first line, which names the reference camera too.
    const size_t line = cli.output.find("(" + camera + ")", cli.output.find('\n'));
    EXPECT_NE(line, std::string::npos) << camera << "\n" << cli.output;
    const size_t at = cli.output.find("position (", line);
    double x = 0.0, y = 0.0;
    EXPECT_EQ(std::sscanf(cli.output.c_str() + at, "position (%lf, %lf)", &x, &y), 2);
    return Vec2(x, y);
  };
  EXPECT_NEAR(glm::length(position_of("cam3") - position_of("cam4")), pitch, 0.02 * pitch);
  EXPECT_NEAR(glm::length(position_of("cam8") - position_of("cam4")), std::sqrt(2.0) * pitch,
              0.02 * pitch);
  const test::CommandResult wrong_grid =
      test::run_lfedit("calib --plane-parallax " + dir.string() +
                       " --board 8x6 --grid 2x3 --plane-shot plane.png --offplane-shot off.png");
  EXPECT_EQ(wrong_grid.exit_code, 1);
  EXPECT_NE(wrong_grid.output.find("needs 6 camera folders, found 9"), std::string::npos)
      << wrong_grid.output;

  // A shot without the board is an error naming the file.
  const std::filesystem::path blank = dir / "blank.png";
  write_image(blank, Image(w, h, Rgba(0.5f, 0.5f, 0.5f, 1.0f)));
  images.offplane_shots[2] = blank;
  const std::string msg = test::error_of([&] { plane_parallax_input_from_images(images); });
  EXPECT_NE(msg.find("blank.png"), std::string::npos) << msg;
}

TEST(PlaneParallax, BoardOrderFollowsTheReference) {
  std::vector<Vec2> ref;
  const int cols = 4, rows = 3;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) ref.emplace_back(10.0 * c + 0.3 * r, 10.0 * r);
  std::vector<Vec2> reversed(ref.rbegin(), ref.rend());
  for (Vec2& p : reversed) p += Vec2(2.0, -1.0);
  const std::vector<Vec2> back = align_board_order(reversed, ref, cols, rows);
  for (size_t k = 0; k < ref.size(); ++k)
    EXPECT_LT(glm::length(back[k] - ref[k] - Vec2(2, -1)), 1e-12);
  // A square board numbered from another corner (90 degrees).
  std::vector<Vec2> sq, turned(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) sq.emplace_back(10.0 * c, 10.0 * r);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) turned[size_t(c * 3 + (2 - r))] = sq[size_t(r * 3 + c)];
  const std::vector<Vec2> fixed = align_board_order(turned, sq, 3, 3);
  for (size_t k = 0; k < sq.size(); ++k) EXPECT_LT(glm::length(fixed[k] - sq[k]), 1e-12);
}

// The real 7 x 7 Lytro views of a checkerboard (12 x 12 inner corners visible): the board is the
// plane and there are no points off it, so what can be checked is the homographies to the centre
// view (4, 4), their residuals, and that the board's own corners show no parallax.
TEST(PlaneParallax, LytroCheckerboardViews) {
  const std::filesystem::path dir = test::shared_data() / "lytro_checker_7x7";
  if (test::shared_data().empty() || !std::filesystem::exists(dir / "view_4_4.png"))
    GTEST_SKIP() << "no ../shared/data/lytro_checker_7x7 beside the source tree";
  PlaneParallaxImages images;
  images.cols = images.rows = 12;
  for (int r = 1; r <= 7; ++r)
    for (int c = 1; c <= 7; ++c) {
      const std::string name = "view_" + std::to_string(r) + "_" + std::to_string(c);
      images.plane_shots.push_back(dir / (name + ".png"));
      images.camera_names.push_back(name);
    }
  images.reference = 3 * 7 + 3;
  const PlaneParallaxInput in = plane_parallax_input_from_images(images);
  std::vector<Mat3> hs;
  std::vector<double> rms;
  fit_plane_homographies(in, hs, rms);

  // Homographies scaled to H[2][2] = 1: near pure translations.
  double worst_linear = 0.0, worst_projective = 0.0, worst_rms = 0.0, inner_rms = 0.0;
  std::vector<Vec2> t(hs.size());
  auto inner = [](int r, int c) { return r >= 1 && r <= 5 && c >= 1 && c <= 5; };
  for (size_t i = 0; i < hs.size(); ++i) {
    const Mat3 h = hs[i] / hs[i][2][2];
    worst_linear = std::max({worst_linear, std::abs(h[0][0] - 1.0), std::abs(h[1][1] - 1.0),
                             std::abs(h[1][0]), std::abs(h[0][1])});
    worst_projective = std::max({worst_projective, std::abs(h[0][2]), std::abs(h[1][2])});
    worst_rms = std::max(worst_rms, rms[i]);
    if (inner(int(i) / 7, int(i) % 7)) inner_rms = std::max(inner_rms, rms[i]);
    t[i] = apply_homography(h, Vec2(163.5, 163.5)) - Vec2(163.5, 163.5);  // the image centre's
  }
  // Translations linear in the view index, t = t0 + (row - 4) a + (col - 4) b, fitted by least
  // squares over the inner 5 x 5 views (the outermost sub-apertures of a lenslet camera are
  // vignetted and their corners noisier).
  Vec2 sa(0.0), sb(0.0), s0(0.0);
  double sum_rr = 0.0, sum_cc = 0.0;
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 7; ++c) {
      if (!inner(r, c)) continue;
      const Vec2 ti = t[size_t(r * 7 + c)];
      s0 += ti;
      sa += double(r - 3) * ti;
      sb += double(c - 3) * ti;
      sum_rr += double((r - 3) * (r - 3));
      sum_cc += double((c - 3) * (c - 3));
    }
  const Vec2 t0 = s0 / 25.0, row_step = sa / sum_rr, col_step = sb / sum_cc;
  double inner_dev = 0.0, all_dev = 0.0;
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 7; ++c) {
      const Vec2 model = t0 + double(r - 3) * row_step + double(c - 3) * col_step;
      const double d = glm::length(t[size_t(r * 7 + c)] - model);
      all_dev = std::max(all_dev, d);
      if (inner(r, c)) inner_dev = std::max(inner_dev, d);
    }

  std::vector<std::vector<Vec2>> residual(hs.size());
  for (size_t i = 0; i < hs.size(); ++i)
    for (size_t k = 0; k < in.plane_points[i].size(); ++k)
      residual[i].push_back(apply_homography(hs[i], in.plane_points[i][k]) -
                            in.plane_points[size_t(in.reference)][k]);
  const ParallaxFactorization f = factor_parallax(residual, in.reference);
  std::printf(
      "lytro: worst |A - I| %.4g, worst projective %.3g, fit rms worst %.3f px (inner "
      "5x5 %.3f px); row step (%.3f, %.3f) px, col step (%.3f, %.3f) px, t0 (%.3f, "
      "%.3f); deviation from linear: inner max %.3f px, all max %.3f px; board residual "
      "parallax rms %.3f px, rank-1 residual %.3f px, singular ratio %.3f\n",
      worst_linear, worst_projective, worst_rms, inner_rms, row_step.x, row_step.y, col_step.x,
      col_step.y, t0.x, t0.y, inner_dev, all_dev, f.parallax_rms_px, f.rank1_residual_px,
      f.singular_ratio);
  EXPECT_LT(worst_linear, 0.02);
  EXPECT_LT(worst_projective, 1e-4);
  EXPECT_LT(worst_rms, 0.45);
  EXPECT_LT(inner_rms, 0.25);
  // One view step moves the image by the same fraction of a pixel along rows (y) and columns
  // (x), and the translations are linear in the index within the corners' precision.
  EXPECT_GT(std::abs(row_step.y), 10.0 * std::abs(row_step.x));
  EXPECT_GT(std::abs(col_step.x), 10.0 * std::abs(col_step.y));
  EXPECT_NEAR(glm::length(row_step) / glm::length(col_step), 1.0, 0.2);
  EXPECT_GT(glm::length(col_step), 0.1);
  EXPECT_LT(inner_dev, 0.3 * glm::length(col_step));
  EXPECT_LT(all_dev, 1.5 * glm::length(col_step));  // the corner views too (a board misnumbered by
                                                    // a square would be off by ~24 px)
  EXPECT_LT(glm::length(t0), 0.1);
  // The corners' residual parallax is noise: small, with no dominant direction.
  EXPECT_LT(f.parallax_rms_px, 0.2);
  EXPECT_GT(f.singular_ratio, 0.3);

  // The board's corners as "off-plane" points: they are on the plane, so no parallax.
  PlaneParallaxInput board = in;
  board.offplane_points = in.plane_points;
  const std::string msg = test::error_of([&] { solve_plane_parallax(board); });
  EXPECT_NE(msg.find("no parallax"), std::string::npos) << msg;
}

}  // namespace
}  // namespace lf
