// `ingest rig` with lens distortion: raw images synthesized from a known analytic ST pattern
// through a known lens (OpenCV's radial-tangential model, inverted with OpenCV's own
// undistortPoints) and a known homography rectify back to the pattern; ignoring the distortion
// visibly does not; one resampling beats OpenCV's undistort-then-warp; coverage leaves out what
// lies past a fold of the lens model; a fold inside the used image and bad lens fields are
// errors naming the camera and the field. Without a distortion the output is byte-identical.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "ingest_support.hpp"
#include "lf/camera.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;
using Mat3r = std::array<double, 9>;  // row-major

Mat3r mul3(const Mat3r& a, const Mat3r& b) {
  Mat3r c{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        c[size_t(r * 3 + j)] += a[size_t(r * 3 + k)] * b[size_t(k * 3 + j)];
  return c;
}
Mat3r shift3(double dx, double dy) { return {1, 0, dx, 0, 1, dy, 0, 0, 1}; }
Vec2 map_point(const Mat3r& h, const Vec2& p) {
  const double w = h[6] * p.x + h[7] * p.y + h[8];
  return Vec2((h[0] * p.x + h[1] * p.y + h[2]) / w, (h[3] * p.x + h[4] * p.y + h[5]) / w);
}
Mat3r inverse(const Mat3r& m) {
  const cv::Matx33d a(m.data());
  const cv::Matx33d b = a.inv();
  Mat3r out;
  for (int i = 0; i < 9; ++i) out[size_t(i)] = b.val[i];
  return out;
}

// The analytic ST pattern (texel coordinates, corner convention), premultiplied linear RGBA:
// sinusoids (periods of 19 texels and more, and a weak one of 7.4 texels that tells filters
// apart) and a soft alpha edge across the view.
Rgba pattern(double s, double t) {
  constexpr double tau = 6.283185307179586;
  const double a = 0.15 + 0.85 * (0.5 + 0.5 * std::tanh((0.8 * s + 0.6 * t - 95.0) / 7.0));
  const double r = 0.45 + 0.2 * std::sin(tau * (s / 37.0 + t / 53.0) + 0.3) +
                   0.1 * std::cos(tau * (s / 23.0 - t / 41.0));
  const double g = 0.5 + 0.25 * std::cos(tau * (s / 29.0) - 0.7) * std::sin(tau * t / 31.0 + 1.1) +
                   0.06 * std::sin(tau * (s / 9.0 + t / 13.0));
  const double b = 0.4 + 0.2 * std::sin(tau * (t / 19.0 + s / 61.0)) +
                   0.15 * std::cos(tau * (s / 44.0 + t / 27.0) + 2.0);
  return Rgba(float(r * a), float(g * a), float(b * a), float(a));
}

struct Lens {
  Intrinsics k;
  Distortion d;
};

struct RigCam {
  Lens lens;
  Mat3r h;  // undistorted camera point (corner convention) -> ST texel
  int width = 0, height = 0;
};

constexpr int kViewW = 160, kViewH = 120;  // the whole ST rectangle, texels
constexpr int kRawW = 200, kRawH = 150;    // raw images

// Camera v of the 2x2 rig: its own lens (k1 from -0.12 to -0.2, small tangential terms and k3,
// principal points off centre) and a homography of scale 0.8 with a small rotation and keystone
// about the principal point.
RigCam rig_camera(int v) {
  RigCam c;
  c.width = kRawW;
  c.height = kRawH;
  c.lens.k =
      Intrinsics{160.0 + 3.0 * v, 158.0 + 2.0 * v, 99.5 + 1.5 * (v - 1.5), 74.5 - 1.0 * (v - 1.5)};
  c.lens.d.k = {-0.12 - 0.025 * v, 0.02 + 0.004 * v, 0.0015 - 0.001 * v, -0.001 + 0.0006 * v,
                -0.004 + 0.002 * v};
  const double angle = (v - 1.5) * 0.03, scale = 0.8;
  const double cs = std::cos(angle) * scale, sn = std::sin(angle) * scale;
  const Mat3r rotate{cs, -sn, 0, sn, cs, 0, 0, 0, 1};
  const Mat3r keystone{1, 0, 0, 0, 1, 0, 0.0004 * (v % 2 ? 1 : -1), 0.0003 * (v / 2 ? 1 : -1), 1};
  c.h = mul3(shift3(kViewW / 2.0, kViewH / 2.0),
             mul3(rotate, mul3(keystone, shift3(-(c.lens.k.cx + 0.5), -(c.lens.k.cy + 0.5)))));
  return c;
}

// The raw image of camera `c`: every raw pixel centre undistorted by OpenCV (iterated to
// 1e-15), through the homography to its ST point, and the pattern's value there: no resampling.
// `checked`: OpenCV's inverse must reproduce every pixel (not where the lens model folds over
// inside the image and some pixels have no inverse; those get whatever OpenCV returns).
Image raw_image(const RigCam& c, bool checked) {
  std::vector<cv::Point2d> pts;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) pts.emplace_back(x, y);  // OpenCV convention
  const cv::Matx33d k(c.lens.k.fx, 0, c.lens.k.cx, 0, c.lens.k.fy, c.lens.k.cy, 0, 0, 1);
  const std::vector<double> d(c.lens.d.k.begin(), c.lens.d.k.end());
  std::vector<cv::Point2d> und;
  cv::undistortPoints(
      pts, und, k, d, cv::noArray(), k,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  Image raw(c.width, c.height);
  double worst = 0.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec2 u(und[i].x, und[i].y);
    // Check OpenCV's inverse against the forward model (tested against cv::projectPoints).
    const Vec2 back = to_pixel(c.lens.k, distort(c.lens.d, to_normalized(c.lens.k, u)));
    worst = std::max(worst, glm::length(back - Vec2(pts[i].x, pts[i].y)));
    const Vec2 st = map_point(c.h, corner_point(u));
    if (std::isfinite(st.x) && std::isfinite(st.y)) raw.pixels[i] = pattern(st.x, st.y);
  }
  if (checked) {
    EXPECT_LT(worst, 1e-6) << "OpenCV's undistortPoints did not converge";
  }
  return raw;
}

std::string json_matrix3(const Mat3r& m) {
  char text[512];
  std::snprintf(text, sizeof text,
                "[[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]]", m[0], m[1],
                m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
  return text;
}

std::string intrinsics_json(const Intrinsics& k) {
  char text[256];
  std::snprintf(text, sizeof text, "{\"fx\": %.17g, \"fy\": %.17g, \"cx\": %.17g, \"cy\": %.17g}",
                k.fx, k.fy, k.cx, k.cy);
  return text;
}

std::string distortion_json(const Distortion& d) {
  char text[256];
  std::snprintf(text, sizeof text, "[%.17g, %.17g, %.17g, %.17g, %.17g]", d.k[0], d.k[1], d.k[2],
                d.k[3], d.k[4]);
  return text;
}

// Lens fields of camera v in RIG.json (", \"intrinsics\": ..."), or "".
using LensFields = std::function<std::string(int v, const RigCam& c)>;

LensFields with_distortion() {
  return [](int, const RigCam& c) {
    return ", \"intrinsics\": " + intrinsics_json(c.lens.k) +
           ", \"distortion\": " + distortion_json(c.lens.d);
  };
}

struct Rig {
  std::vector<RigCam> cams;
  fs::path dir, images;
};

// Writes the raw images (EXR, premultiplied) of `cams` (a 2x2 grid, row-major) under dir/raw.
Rig write_images(const fs::path& dir, std::vector<RigCam> cams, bool checked = true) {
  Rig rig;
  rig.cams = std::move(cams);
  rig.dir = dir;
  rig.images = dir / "raw";
  fs::create_directories(rig.images);
  for (size_t v = 0; v < rig.cams.size(); ++v)
    write_image(rig.images / ("cam" + std::to_string(v) + ".exr"), raw_image(rig.cams[v], checked));
  return rig;
}

fs::path write_rig_json(const Rig& rig, const std::string& name, const LensFields& lens) {
  std::string cameras;
  for (size_t v = 0; v < rig.cams.size(); ++v) {
    char head[256];
    std::snprintf(head, sizeof head,
                  "%s{\"name\": \"cam%zu\", \"image\": \"cam%zu.exr\", \"row\": %zu, \"col\": %zu, "
                  "\"position\": [%g, %g], \"homography\": ",
                  v ? ",\n    " : "", v, v, v / 2, v % 2, v % 2 ? 0.025 : -0.025,
                  v / 2 ? -0.025 : 0.025);
    cameras += head + json_matrix3(rig.cams[v].h) + (lens ? lens(int(v), rig.cams[v]) : "") + "}";
  }
  const fs::path file = rig.dir / name;
  write_text(file, R"({"format": "lfedit-rig", "grid": {"rows": 2, "cols": 2},
  "st": {"depth": 1.0, "half_width": 0.5, "half_height": 0.375},
  "view_size": {"width": 160, "height": 120},
  "cameras": [
    )" + cameras + "]}\n");
  return file;
}

std::vector<RigCam> four_cameras() {
  std::vector<RigCam> cams;
  for (int v = 0; v < 4; ++v) cams.push_back(rig_camera(v));
  return cams;
}

// The pattern at the texel centres of the common rectangle.
Image truth_view(const RigReport& rep) {
  Image truth(rep.x1 - rep.x0, rep.y1 - rep.y0);
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      truth.at(x, y) = pattern(rep.x0 + x + 0.5, rep.y0 + y + 0.5);
  return truth;
}

// The worst view's PSNR (the lower of sRGB colour and alpha) of an ingested light field
// against the pattern.
double worst_psnr(const fs::path& lf_dir, const RigReport& rep) {
  auto lf = LightField::open(lf_dir);
  lf->load_all_views(Channels::Rgba);
  const Image truth = truth_view(rep);
  double worst = HUGE_VAL;
  for (int v = 0; v < lf->info().view_count(); ++v)
    worst = std::min(worst, psnr_rgba(lf->view_image(v), truth));
  return worst;
}

// The ingest's clamps, for the two-step comparison: linear colour >= 0, alpha in [0, 1].
void clamp_like_ingest(Image& im) {
  for (Rgba& p : im.pixels) {
    p.a = std::clamp(p.a, 0.0f, 1.0f);
    p.r = std::max(p.r, 0.0f);
    p.g = std::max(p.g, 0.0f);
    p.b = std::max(p.b, 0.0f);
  }
}

TEST(RigUndistortTest, OneResamplingRectifiesDistortedImagesToThePattern) {
  const fs::path dir = scratch_dir();
  const Rig rig = write_images(dir, four_cameras());
  const fs::path with = write_rig_json(rig, "rig.json", with_distortion());
  RigReport rep;
  ingest_rig(with, rig.images, dir / "undistorted.lf", IngestOptions{true, {}}, &rep);
  const double psnr = worst_psnr(dir / "undistorted.lf", rep);
  EXPECT_GT(psnr, 40.0);
  ASSERT_EQ(rep.cameras.size(), 4u);
  double moved = 0.0;
  for (const RigCameraReport& c : rep.cameras) {
    EXPECT_TRUE(c.undistorted) << c.name;
    moved = std::max(moved, c.distortion_px);
  }
  EXPECT_GT(moved, 5.0);  // the lens moves points by several pixels: a real test
  EXPECT_NE(rep.summary().find("undistorted"), std::string::npos) << rep.summary();
  const int w = rep.x1 - rep.x0, h = rep.y1 - rep.y0;
  EXPECT_GE(w, 120);
  EXPECT_GE(h, 90);

  // The same rig.json without the distortion (intrinsics kept): the homography alone, on the
  // raw images, is clearly wrong.
  const fs::path without = write_rig_json(rig, "plain.json", [](int, const RigCam& c) {
    return ", \"intrinsics\": " + intrinsics_json(c.lens.k);
  });
  RigReport plain_rep;
  ingest_rig(without, rig.images, dir / "plain.lf", IngestOptions{true, {}}, &plain_rep);
  const double plain = worst_psnr(dir / "plain.lf", plain_rep);
  EXPECT_LT(plain, 30.0);
  EXPECT_LT(plain, psnr - 10.0);
  for (const RigCameraReport& c : plain_rep.cameras) EXPECT_FALSE(c.undistorted) << c.name;

  // Two resamplings with OpenCV: undistort the raw image (cv::undistort, bilinear; or its map
  // with Lanczos), then warp by the homography (Lanczos, as the ingest does), on the same
  // premultiplied values the ingest read, over the same common rectangle. The raw image is
  // padded first (principal point moved with it) so that the undistorted intermediate holds
  // all the barrel lens shows beyond the raw frame, which the common rectangle uses: only the
  // resampling differs.
  const Image truth = truth_view(rep);
  double two_bilinear = HUGE_VAL, two_lanczos = HUGE_VAL;
  constexpr int pad = 32;
  for (int v = 0; v < 4; ++v) {
    const RigCam& c = rig.cams[size_t(v)];
    Image raw = read_image(rig.images / ("cam" + std::to_string(v) + ".exr"));
    const cv::Mat src(raw.height, raw.width, CV_32FC4, raw.pixels.data());
    cv::Mat padded;
    cv::copyMakeBorder(src, padded, pad, pad, pad, pad, cv::BORDER_REPLICATE);
    const cv::Matx33d k(c.lens.k.fx, 0, c.lens.k.cx + pad, 0, c.lens.k.fy, c.lens.k.cy + pad, 0, 0,
                        1);
    const std::vector<double> d(c.lens.d.k.begin(), c.lens.d.k.end());
    const Mat3r to_crop =
        mul3(shift3(-0.5 - rep.x0, -0.5 - rep.y0), mul3(c.h, shift3(0.5 - pad, 0.5 - pad)));
    const cv::Matx33d warp(to_crop.data());
    cv::Mat und_bilinear, und_lanczos, mx, my;
    cv::undistort(padded, und_bilinear, k, d);
    cv::initUndistortRectifyMap(k, d, cv::noArray(), k, padded.size(), CV_32FC1, mx, my);
    cv::remap(padded, und_lanczos, mx, my, cv::INTER_LANCZOS4, cv::BORDER_REPLICATE);
    const std::array<std::pair<const cv::Mat*, double*>, 2> two_steps = {
        std::pair{&und_bilinear, &two_bilinear}, std::pair{&und_lanczos, &two_lanczos}};
    for (const auto& [und, out] : two_steps) {
      Image view(w, h);
      cv::Mat dst(h, w, CV_32FC4, view.pixels.data());
      cv::warpPerspective(*und, dst, cv::Mat(warp), dst.size(), cv::INTER_LANCZOS4,
                          cv::BORDER_REPLICATE);
      clamp_like_ingest(view);
      *out = std::min(*out, psnr_rgba(view, truth));
    }
  }
  EXPECT_GT(psnr, two_bilinear + 3.0);  // bilinear undistortion blurs the pattern
  EXPECT_GE(psnr, two_lanczos);         // and two Lanczos passes still lose to one
  RecordProperty("one_step_psnr_db", std::to_string(psnr));
  RecordProperty("two_step_lanczos_psnr_db", std::to_string(two_lanczos));
  std::printf(
      "rig undistort: common %dx%d of %dx%d, lens moves points up to %.1f px; worst view PSNR "
      "one step %.1f dB, homography only %.1f dB, cv::undistort+warp %.1f dB, Lanczos "
      "undistort+warp %.1f dB\n",
      w, h, kViewW, kViewH, moved, psnr, plain, two_bilinear, two_lanczos);
}

// Without a distortion (absent, or all zeros, with every other lens field given) the views are
// the warpPerspective path's, byte for byte.
TEST(RigUndistortTest, NoDistortionGivesByteIdenticalViews) {
  const fs::path dir = scratch_dir();
  const Rig rig = write_images(dir, four_cameras());
  const fs::path bare = write_rig_json(rig, "bare.json", nullptr);
  const fs::path zero = write_rig_json(rig, "zero.json", [](int, const RigCam& c) {
    return ", \"intrinsics\": " + intrinsics_json(c.lens.k) +
           ", \"distortion\": [0, 0, 0, 0, 0], \"center\": [0.1, -0.2, 0.0], "
           "\"rotation\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], \"rms_px\": 0.3, "
           "\"sigma\": {\"fx\": 0.5, \"fy\": 0.5, \"cx\": 0.2, \"cy\": 0.2, \"center_m\": 0.001}";
  });
  RigReport a, b;
  ingest_rig(bare, rig.images, dir / "bare.lf", IngestOptions{true, {}}, &a);
  ingest_rig(zero, rig.images, dir / "zero.lf", IngestOptions{true, {}}, &b);
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.y0, b.y0);
  EXPECT_EQ(a.x1, b.x1);
  EXPECT_EQ(a.y1, b.y1);
  ASSERT_EQ(b.cameras.size(), 4u);
  EXPECT_FALSE(b.cameras[0].undistorted);
  ASSERT_TRUE(b.cameras[0].rms_px.has_value());
  EXPECT_EQ(*b.cameras[0].rms_px, 0.3);
  // The decoded texels (the EXR files themselves carry a time stamp) are bit for bit equal.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "bare.lf" / "views")) {
    const fs::path other = dir / "zero.lf" / "views" / e.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    const Image x = read_image(e.path()), y = read_image(other);
    ASSERT_EQ(x.pixels.size(), y.pixels.size());
    EXPECT_TRUE(std::equal(
        x.pixels.begin(), x.pixels.end(), y.pixels.begin(),
        [](const Rgba& p, const Rgba& q) { return std::memcmp(&p, &q, sizeof(Rgba)) == 0; }))
        << e.path().filename();
    ++files;
  }
  EXPECT_EQ(files, 4);
}

// Strong barrel distortion (k1 = -0.25) and an ST rectangle far wider than the camera sees:
// past the fold of r (1 + k1 r^2) (r^2 = -1 / (3 k1)) the model sends directions back into the
// image, onto pixels that belong to directions inside the fold. Those texels are not covered.
// The expected coverage is counted here from the analytic fold radius.
TEST(RigUndistortTest, CoverageLeavesOutWhatLiesPastTheFold) {
  const fs::path dir = scratch_dir();
  std::vector<RigCam> cams;
  constexpr double k1 = -0.25;
  for (int v = 0; v < 4; ++v) {
    RigCam c;
    c.width = 120;
    c.height = 80;
    c.lens.k = Intrinsics{100.0, 100.0, 59.5 + (v % 2), 39.5 + (v / 2)};
    c.lens.d.k = {k1, 0, 0, 0, 0};
    // ST texel = (undistorted point - principal point) / 2.5 + centre: the 160 x 120 ST
    // rectangle spans +-2 x +-1.5 normalized units, past the fold's radius 1.15.
    const double g = 1.0 / 2.5;
    c.h = mul3(Mat3r{g, 0, kViewW / 2.0, 0, g, kViewH / 2.0, 0, 0, 1},
               shift3(-(c.lens.k.cx + 0.5), -(c.lens.k.cy + 0.5)));
    cams.push_back(c);
  }
  const Rig rig = write_images(dir, cams);
  const fs::path file = write_rig_json(rig, "rig.json", with_distortion());
  RigReport rep;
  ingest_rig(file, rig.images, dir / "out.lf", IngestOptions{true, {}}, &rep);
  const double r_fold = std::sqrt(-1.0 / (3.0 * k1));
  std::vector<uint8_t> all(size_t(kViewW) * kViewH, 1);  // texels every camera covers
  for (int v = 0; v < 4; ++v) {
    const RigCam& c = rig.cams[size_t(v)];
    const Mat3r h_inv = inverse(c.h);
    int64_t expected = 0, naive = 0, undistorted_hull = 0;
    for (int y = 0; y < kViewH; ++y) {
      for (int x = 0; x < kViewW; ++x) {
        const Vec2 q = map_point(h_inv, Vec2(x + 0.5, y + 0.5));  // undistorted, corner convention
        const Vec2 n = to_normalized(c.lens.k, opencv_point(q));
        const double r2 = n.x * n.x + n.y * n.y;
        const Vec2 raw = corner_point(to_pixel(c.lens.k, n * (1.0 + k1 * r2)));
        auto inside = [&](const Vec2& p) {
          return p.x >= 0.5 && p.x <= c.width - 0.5 && p.y >= 0.5 && p.y <= c.height - 0.5;
        };
        naive += inside(raw);
        const bool covered = inside(raw) && std::sqrt(r2) < r_fold;
        expected += covered;
        if (!covered) all[size_t(y) * kViewW + x] = 0;
        undistorted_hull += inside(q);
        // The common rectangle lies inside the fold for every camera.
        if (x >= rep.x0 && x < rep.x1 && y >= rep.y0 && y < rep.y1) {
          EXPECT_TRUE(inside(raw) && std::sqrt(r2) < r_fold) << x << ", " << y;
        }
      }
    }
    const double total = double(kViewW) * kViewH;
    EXPECT_NEAR(rep.cameras[size_t(v)].coverage * total, double(expected), 2.0) << v;
    EXPECT_GT(naive - expected, 1000) << "no texel past the fold lands in the image";
    // Barrel distortion shows the camera more than its pinhole frame would.
    EXPECT_GT(expected, undistorted_hull) << v;
    if (v == 0) {
      std::printf(
          "rig fold: camera 0 covers %lld texels (%.2f%%); %lld more land in the image "
          "past the fold; the pinhole frame alone would cover %lld\n",
          (long long)expected, 100.0 * expected / total, (long long)(naive - expected),
          (long long)undistorted_hull);
    }
  }
  // The common rectangle cannot grow by a texel on any side within what every camera covers.
  auto all_in = [&](int x0, int y0, int x1, int y1) {
    if (x0 < 0 || y0 < 0 || x1 > kViewW || y1 > kViewH) return false;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        if (!all[size_t(y) * kViewW + x]) return false;
    return true;
  };
  EXPECT_TRUE(all_in(rep.x0, rep.y0, rep.x1, rep.y1));
  EXPECT_FALSE(all_in(rep.x0 - 1, rep.y0, rep.x1, rep.y1));
  EXPECT_FALSE(all_in(rep.x0, rep.y0 - 1, rep.x1, rep.y1));
  EXPECT_FALSE(all_in(rep.x0, rep.y0, rep.x1 + 1, rep.y1));
  EXPECT_FALSE(all_in(rep.x0, rep.y0, rep.x1, rep.y1 + 1));
  EXPECT_GT(rep.x1 - rep.x0, 30);
  EXPECT_GT(rep.y1 - rep.y0, 20);
}

// A lens model that folds over inside the image where the view samples it (k1 = -0.7 turns
// r (1 + k1 r^2) back at r = 0.69, r_d = 0.46, inside the image's half height 0.47, and the ST
// rectangle's corners reach r = 0.78) is an error naming the camera; the same lens is fine when
// the view only samples the centre of the image.
TEST(RigUndistortTest, AFoldInsideTheUsedImageIsAnError) {
  const fs::path dir = scratch_dir();
  std::vector<RigCam> cams = four_cameras();
  cams[2].lens.d.k = {-0.7, 0, 0, 0, 0};
  const Rig rig = write_images(dir, cams, false);
  const fs::path file = write_rig_json(rig, "rig.json", with_distortion());
  const std::string msg = error_of([&] {
    ingest_rig(file, rig.images, dir / "out.lf", IngestOptions{true, {}});
  });
  EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("cameras[2].distortion"), std::string::npos) << msg;
  EXPECT_NE(msg.find("camera cam2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("folds"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "out.lf"));

  // Zoomed in (the ST rectangle spans the central 0.4 x 0.3 normalized units), the fold is
  // outside the part of the image the view uses.
  const Mat3r zoom = mul3(shift3(kViewW / 2.0, kViewH / 2.0),
                          mul3(Mat3r{2.5, 0, 0, 0, 2.5, 0, 0, 0, 1},
                               shift3(-(cams[2].lens.k.cx + 0.5), -(cams[2].lens.k.cy + 0.5))));
  cams[2].h = zoom;
  const Rig zoomed = write_images(dir / "zoomed", cams, false);
  RigReport rep;
  ingest_rig(write_rig_json(zoomed, "rig.json", with_distortion()), zoomed.images,
             dir / "zoomed.lf", IngestOptions{true, {}}, &rep);
  EXPECT_EQ(rep.cameras[2].coverage, 1.0);
}

TEST(RigUndistortTest, BadLensFieldsAreNamed) {
  const fs::path dir = scratch_dir();
  const Rig rig = write_images(dir, four_cameras());
  struct Case {
    std::string fields, field, why;
  };
  const std::string k = R"(, "intrinsics": {"fx": 160, "fy": 160, "cx": 99.5, "cy": 74.5})";
  const std::string d = R"(, "distortion": [-0.1, 0, 0, 0, 0])";
  const std::vector<Case> cases = {
      {d, "cameras[1].distortion", "intrinsics"},  // distortion without intrinsics
      {k + R"(, "distortion": [-0.1, 0, 0, 0])", "cameras[1].distortion", "5 numbers"},
      {k + R"(, "distortion": [-0.1, 0, 0, 0, 0, 0])", "cameras[1].distortion", "5 numbers"},
      {k + R"(, "distortion": [-0.1, "NaN", 0, 0, 0])", "cameras[1].distortion[1]", "NaN"},
      {k + R"(, "distortion": [-0.1, null, 0, 0, 0])", "cameras[1].distortion[1]", "null"},
      {k + R"(, "distortion": {"k1": -0.1})", "cameras[1].distortion", "5 numbers"},
      {R"(, "intrinsics": {"fx": 0, "fy": 160, "cx": 99.5, "cy": 74.5})" + d,
       "cameras[1].intrinsics.fx", "positive"},
      {R"(, "intrinsics": {"fx": 160, "fy": -5, "cx": 99.5, "cy": 74.5})" + d,
       "cameras[1].intrinsics.fy", "positive"},
      {R"(, "intrinsics": {"fx": 160, "fy": null, "cx": 99.5, "cy": 74.5})",
       "cameras[1].intrinsics.fy", "finite"},
      {R"(, "intrinsics": {"fx": 160, "fy": 160, "cx": "NaN", "cy": 74.5})",
       "cameras[1].intrinsics.cx", "NaN"},
      {R"(, "intrinsics": {"fx": 160, "fy": 160, "cx": 99.5})", "cameras[1].intrinsics.cy",
       "missing"},
      {R"(, "intrinsics": [160, 160, 99.5, 74.5])", "cameras[1].intrinsics", "object"},
      {k + R"(, "center": [0, 0])", "cameras[1].center", "3 numbers"},
      {k + R"(, "rotation": [[1, 0, 0], [0, 1, 0]])", "cameras[1].rotation", "3 rows"},
      {k + R"(, "rotation": [[1, 0, 0], [0, 1, 0], [0, 0]])", "cameras[1].rotation[2]",
       "3 numbers"},
      {k + R"(, "rotation": [[2, 0, 0], [0, 1, 0], [0, 0, 1]])", "cameras[1].rotation",
       "not a rotation"},
      {k + R"(, "rms_px": -0.5)", "cameras[1].rms_px", "negative"},
      {k + R"(, "sigma": {"fx": "x"})", "cameras[1].sigma.fx", "number"},
      {k + R"(, "sigma": {"center_m": -1})", "cameras[1].sigma.center_m", "negative"},
      {k + R"(, "lens": {"model": "k4"})", "cameras[1].lens.model", "\"k4\""},
      {k + R"(, "lens": {"reason": "x"})", "cameras[1].lens.model", "k1k2p"},
      {k + R"(, "lens": {"model": "k1", "reason": 3})", "cameras[1].lens.reason", "string"},
      {k + R"(, "lens": "k1")", "cameras[1].lens", "object"},
  };
  for (const Case& c : cases) {
    const fs::path file = write_rig_json(
        rig, "rig.json", [&](int v, const RigCam&) { return v == 1 ? c.fields : std::string(); });
    const std::string msg = error_of([&] {
      ingest_rig(file, rig.images, dir / "out.lf", IngestOptions{true, {}});
    });
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.field + ":"), std::string::npos) << c.field << ": " << msg;
    EXPECT_NE(msg.find("camera cam1"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.why), std::string::npos) << c.why << ": " << msg;
    EXPECT_FALSE(fs::exists(dir / "out.lf"));
  }
}

}  // namespace
}  // namespace lf::test
