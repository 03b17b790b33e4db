// The synthetic rig: truth, rendered checkerboard shots and scene shots (calib_synth.hpp).
#include "calib_synth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "lf/error.hpp"
#include "parallel.hpp"

namespace lf::synth {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Rotation by `angle` (radians) about the unit axis (Rodrigues).
Mat3 rotation_about(const Vec3& axis, double angle) {
  const Vec3 a = glm::normalize(axis);
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  Mat3 m;  // m[col][row]
  m[0][0] = t * a.x * a.x + c;
  m[1][0] = t * a.x * a.y - s * a.z;
  m[2][0] = t * a.x * a.z + s * a.y;
  m[0][1] = t * a.x * a.y + s * a.z;
  m[1][1] = t * a.y * a.y + c;
  m[2][1] = t * a.y * a.z - s * a.x;
  m[0][2] = t * a.x * a.z - s * a.y;
  m[1][2] = t * a.y * a.z + s * a.x;
  m[2][2] = t * a.z * a.z + c;
  return m;
}

double radians(double deg) { return deg * kPi / 180.0; }

// Board frame -> rig frame with the board facing the cameras: board x -> rig x, board y -> rig
// -y (rows run down the images), then tilted.
Mat3 facing() {
  Mat3 m(0.0);
  m[0] = Vec3(1, 0, 0);
  m[1] = Vec3(0, -1, 0);
  m[2] = Vec3(0, 0, -1);
  return m;
}

// Where the ray of OpenCV pixel (u, v) of `cam` meets the plane through `origin` with normal
// `normal`: false when the pixel does not undistort or the plane is behind the camera.
bool pixel_ray_hit(const CameraModel& cam, double u, double v, const Vec3& origin,
                   const Vec3& normal, Vec3* hit) {
  const auto n = undistort(cam.distortion, to_normalized(cam.intrinsics, Vec2(u, v)));
  if (!n) return false;
  const Vec3 dir = glm::transpose(cam.rotation) * Vec3(n->x, n->y, 1.0);
  const double den = glm::dot(normal, dir);
  if (std::abs(den) < 1e-12) return false;
  const double t = glm::dot(normal, origin - cam.center) / den;
  if (!(t > 0.0)) return false;
  *hit = cam.center + t * dir;
  return true;
}

// Renders an image by supersampling `shade(plane point)`: 4x4 per pixel for a smooth image; for
// a sharp one (`refine_edges`), 16x16 where an edge is near, else the centre's shade: the plane
// point of each pixel centre is found exactly (through the lens), those of the subsamples by the
// local affine map between neighbouring centres. `plane` maps a rig point to the plane's 2D
// coordinates.
template <typename PlaneCoords, typename Shade>
std::vector<Vec3> render_plane(const CameraModel& cam, int width, int height, const Vec3& origin,
                               const Vec3& normal, PlaneCoords plane, Shade shade,
                               const Vec3& background, bool refine_edges) {
  std::vector<Vec2> at(size_t(width) * height);
  std::vector<uint8_t> ok(at.size(), 0);
  parallel_for(0, size_t(height), [&](size_t y) {
    for (int x = 0; x < width; ++x) {
      Vec3 hit;
      if (pixel_ray_hit(cam, x, double(y), origin, normal, &hit)) {
        at[y * width + x] = plane(hit);
        ok[y * width + x] = 1;
      }
    }
  });
  // The shade at each pixel centre; a pixel whose 3x3 neighbourhood of centres shades alike
  // is taken as uniform (the shaded features are several pixels wide).
  std::vector<Vec3> centre(at.size(), background);
  for (size_t i = 0; i < at.size(); ++i)
    if (ok[i]) centre[i] = shade(at[i]);
  std::vector<Vec3> out(at.size(), background);
  parallel_for(0, size_t(height), [&](size_t y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = y * width + x;
      if (!ok[i]) continue;
      bool uniform = refine_edges;
      for (int dy = -1; dy <= 1 && uniform; ++dy) {
        for (int dx = -1; dx <= 1 && uniform; ++dx) {
          const int nx = std::clamp(x + dx, 0, width - 1);
          const int ny = std::clamp(int(y) + dy, 0, height - 1);
          const size_t j = size_t(ny) * width + nx;
          uniform = ok[j] && centre[j] == centre[i];
        }
      }
      if (uniform) {
        out[i] = centre[i];
        continue;
      }
      auto diff = [&](int dx, int dy) {
        const int x0 = std::max(0, x - dx), x1 = std::min(width - 1, x + dx);
        const int y0 = std::max(0, int(y) - dy), y1 = std::min(height - 1, int(y) + dy);
        const size_t a = size_t(y0) * width + x0, b = size_t(y1) * width + x1;
        if (!ok[a] || !ok[b] || a == b) return Vec2(0.0);
        return (at[b] - at[a]) / double((x1 - x0) + (y1 - y0));
      };
      const Vec2 du = diff(1, 0), dv = diff(0, 1);
      // 16x16 samples near an edge of a sharp (board) image, 4x4 for a smooth one.
      const int m = refine_edges ? 16 : 4;
      Vec3 sum(0.0);
      for (int j = 0; j < m; ++j) {
        for (int k = 0; k < m; ++k) {
          const double ou = (k + 0.5) / m - 0.5, ov = (j + 0.5) / m - 0.5;
          sum += shade(at[i] + ou * du + ov * dv);
        }
      }
      out[i] = sum / double(m * m);
    }
  });
  return out;
}

Vec3 board_normal(const Pose& board) { return board.rotation * Vec3(0, 0, 1); }

}  // namespace

SynthRig make_synth_rig(const SynthRigSpec& spec) {
  LF_CHECK(spec.rows >= 1 && spec.cols >= 1 && spec.shots >= 1, "synthetic rig size");
  SynthRig rig;
  rig.spec = spec;
  std::mt19937 rng(spec.seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const Mat3 base = glm::transpose(Mat3(Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)));
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      CameraModel cam;
      const double e = spec.position_error;
      cam.center = Vec3((c - (spec.cols - 1) / 2.0) * spec.pitch + uniform(-e, e),
                        ((spec.rows - 1) / 2.0 - r) * spec.pitch + uniform(-e, e), uniform(-e, e));
      const double t = radians(spec.tilt_deg);
      const Mat3 tilt = rotation_about(Vec3(1, 0, 0), uniform(-t, t)) *
                        rotation_about(Vec3(0, 1, 0), uniform(-t, t)) *
                        rotation_about(Vec3(0, 0, 1), uniform(-t, t));
      cam.rotation = tilt * base;
      cam.intrinsics.fx = spec.focal * (1.0 + uniform(-0.01, 0.01));
      cam.intrinsics.fy = cam.intrinsics.fx * 1.002;
      cam.intrinsics.cx = (spec.width - 1) / 2.0 + uniform(-6, 6);
      cam.intrinsics.cy = (spec.height - 1) / 2.0 + uniform(-6, 6);
      cam.distortion = spec.distortion;
      if (!spec.distortion.is_zero()) {
        cam.distortion.k[0] *= 1.0 + uniform(-0.1, 0.1);
        cam.distortion.k[1] *= 1.0 + uniform(-0.1, 0.1);
      }
      rig.cameras.push_back(cam);
      char name[32];
      std::snprintf(name, sizeof name, "cam_%02d_%02d", r, c);
      rig.names.push_back(name);
    }
  }
  const BoardSpec& b = spec.board;
  const Vec3 centre_b((b.cols - 1) * b.square / 2.0, (b.rows - 1) * b.square / 2.0, 0.0);
  const double half_x = (spec.cols - 1) * spec.pitch / 2.0;
  for (int s = 0; s < spec.shots; ++s) {
    Pose p;
    const bool side_shot = spec.partial_shots && spec.shots >= 4 && s >= spec.shots - 2;
    const double t = side_shot ? 8.0 : 25.0;
    const Mat3 tilt = rotation_about(Vec3(1, 0, 0), radians(uniform(-t, t))) *
                      rotation_about(Vec3(0, 1, 0), radians(uniform(-t, t))) *
                      rotation_about(Vec3(0, 0, 1), radians(uniform(-12, 12)));
    p.rotation = tilt * facing();
    const double depth = spec.board_depth * uniform(0.85, 1.15);
    Vec3 centre(uniform(-spec.spread_x, spec.spread_x), uniform(-spec.spread_y, spec.spread_y),
                -depth);
    if (side_shot) {
      // Off to one side: the outer column on that side sees the whole board (with its white
      // border), the cameras on the other side only part of it.
      const double half_fov = (spec.width / 2.0) / spec.focal * depth;
      const double side = s % 2 ? 1.0 : -1.0;
      centre.x = side * (0.5 * half_x + half_fov - (b.cols + 3) * b.square / 2.0 - 0.01);
      centre.y = 0.0;
    }
    p.translation = centre - p.rotation * centre_b;
    rig.boards.push_back(p);
    char name[32];
    std::snprintf(name, sizeof name, "shot_%02d.png", s);
    rig.shots.push_back(name);
  }
  return rig;
}

std::vector<Vec2> true_corners(const SynthRig& rig, int camera, int shot) {
  std::vector<Vec2> out;
  const BoardSpec& b = rig.spec.board;
  for (int k = 0; k < b.corners(); ++k) {
    const auto p =
        project(rig.cameras[size_t(camera)], rig.boards[size_t(shot)].apply(b.corner(k)));
    out.push_back(p ? *p : Vec2(-1e9));
  }
  return out;
}

bool sees_whole_board(const SynthRig& rig, int camera, int shot, double margin) {
  // The board's outer squares and white border must be in view too for a detector to find it.
  const BoardSpec& b = rig.spec.board;
  const CameraModel& cam = rig.cameras[size_t(camera)];
  for (int j = -2; j <= b.rows + 1; ++j) {
    for (int i = -2; i <= b.cols + 1; ++i) {
      const bool edge = i == -2 || j == -2 || i == b.cols + 1 || j == b.rows + 1;
      if (!edge && !(i >= 0 && j >= 0 && i < b.cols && j < b.rows)) continue;
      const double m = edge ? 0.0 : margin;
      const auto p =
          project(cam, rig.boards[size_t(shot)].apply(Vec3(i * b.square, j * b.square, 0.0)));
      if (!p || p->x < m || p->y < m || p->x > rig.spec.width - 1 - m ||
          p->y > rig.spec.height - 1 - m)
        return false;
    }
  }
  return true;
}

Image render_board_shot(const SynthRig& rig, int camera, int shot) {
  const SynthRigSpec& spec = rig.spec;
  const BoardSpec& b = spec.board;
  const Pose& board = rig.boards[size_t(shot)];
  const Mat3 to_board = glm::transpose(board.rotation);
  constexpr double kBlack = 25.0, kWhite = 225.0, kGrey = 120.0;
  const double sq = b.square;
  const std::vector<Vec3> codes = render_plane(
      rig.cameras[size_t(camera)], spec.width, spec.height, board.translation, board_normal(board),
      [&](const Vec3& p) {
        const Vec3 q = to_board * (p - board.translation);
        return Vec2(q.x, q.y);
      },
      [&](const Vec2& q) {
        if (q.x < -2 * sq || q.y < -2 * sq || q.x > (b.cols + 1) * sq || q.y > (b.rows + 1) * sq)
          return Vec3(kGrey);
        if (q.x < -sq || q.y < -sq || q.x > b.cols * sq || q.y > b.rows * sq) return Vec3(kWhite);
        const long parity = long(std::floor(q.x / sq)) + long(std::floor(q.y / sq));
        return Vec3(parity % 2 == 0 ? kBlack : kWhite);
      },
      Vec3(kGrey), true);
  std::mt19937 rng(spec.seed * 7919u + unsigned(camera) * 131u + unsigned(shot));
  std::normal_distribution<double> noise(0.0, spec.noise_sigma);
  Image img(spec.width, spec.height);
  const float* table = srgb8_to_linear_table();
  for (size_t i = 0; i < codes.size(); ++i) {
    const double v = codes[i].x + (spec.noise_sigma > 0 ? noise(rng) : 0.0);
    const int code = std::clamp(int(std::lround(v)), 0, 255);
    img.pixels[i] = Rgba(table[code], table[code], table[code], 1.0f);
  }
  return img;
}

int write_board_shots(const SynthRig& rig, const fs::path& dir, bool skip_unseen) {
  int written = 0;
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    fs::create_directories(dir / rig.names[c]);
    for (size_t s = 0; s < rig.shots.size(); ++s) {
      if (skip_unseen && !sees_whole_board(rig, int(c), int(s), 2.0)) continue;
      write_image(dir / rig.names[c] / rig.shots[s], render_board_shot(rig, int(c), int(s)));
      ++written;
    }
  }
  return written;
}

Rgba photo_colour(double x, double y) {
  const double w = 2.0 * kPi;
  const double r = 0.45 + 0.25 * std::sin(w * x / 0.11 + 0.3) * std::sin(w * y / 0.07) +
                   0.15 * std::sin(w * (x + y) / 0.043);
  const double g = 0.45 + 0.25 * std::cos(w * x / 0.05 - 0.7) + 0.1 * std::sin(w * y / 0.033);
  const double bl = 0.4 + 0.3 * std::sin(w * (x - 0.6 * y) / 0.09) * std::cos(w * y / 0.15);
  return Rgba(float(std::clamp(r, 0.02, 0.98)), float(std::clamp(g, 0.02, 0.98)),
              float(std::clamp(bl, 0.02, 0.98)), 1.0f);
}

Image render_scene_shot(const SynthRig& rig, int camera, double depth) {
  const SynthRigSpec& spec = rig.spec;
  const std::vector<Vec3> rgb = render_plane(
      rig.cameras[size_t(camera)], spec.width, spec.height, Vec3(0, 0, -depth), Vec3(0, 0, 1),
      [](const Vec3& p) { return Vec2(p.x, p.y); },
      [](const Vec2& q) {
        const Rgba c = photo_colour(q.x, q.y);
        return Vec3(c.r, c.g, c.b);
      },
      Vec3(0.0), false);
  std::mt19937 rng(spec.seed * 104729u + unsigned(camera));
  std::normal_distribution<double> noise(0.0, spec.scene_noise_sigma / 255.0);
  auto noisy = [&](double v) {
    if (spec.scene_noise_sigma <= 0.0) return float(v);
    const double e = std::clamp(linear_to_srgb(float(v)) + noise(rng), 0.0, 1.0);
    return srgb_to_linear(float(e));
  };
  Image img(spec.width, spec.height);
  for (size_t i = 0; i < rgb.size(); ++i)
    img.pixels[i] = Rgba(noisy(rgb[i].x), noisy(rgb[i].y), noisy(rgb[i].z), 1.0f);
  return img;
}

void write_scene_shots(const SynthRig& rig, const fs::path& dir, double depth) {
  fs::create_directories(dir);
  for (size_t c = 0; c < rig.cameras.size(); ++c)
    write_image(dir / (rig.names[c] + ".png"), render_scene_shot(rig, int(c), depth));
}

CalibSolution true_solution(const SynthRig& rig) {
  CalibSolution s;
  for (const CameraModel& m : rig.cameras) {
    CalibCameraResult r;
    r.model = m;
    s.cameras.push_back(r);
  }
  s.boards = rig.boards;
  return s;
}

}  // namespace lf::synth
