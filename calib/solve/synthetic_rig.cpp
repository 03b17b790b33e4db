// make_synthetic_rig (synthetic_rig.hpp).
#include "synthetic_rig.hpp"

#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <string>

namespace lf {

namespace {

Mat3 rotation_about(const Vec3& axis, double degrees) {
  if (degrees == 0.0) return Mat3(1.0);
  return Mat3(glm::rotate(Mat4(1.0), glm::radians(degrees), glm::normalize(axis)));
}

}  // namespace

SyntheticRig make_synthetic_rig(const SyntheticRigOptions& o) {
  std::mt19937 rng(o.seed);
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  std::normal_distribution<double> noise(0.0, 1.0);
  auto random_axis = [&] {
    Vec3 a(0.0);
    while (glm::length(a) < 0.1) a = Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    return a;
  };
  auto jitter = [&](double m) { return Vec3(uniform(-m, m), uniform(-m, m), uniform(-m, m)); };

  SyntheticRig rig;
  CalibProblem& p = rig.problem;
  p.board = o.board;
  const double x0 = -(o.cols - 1) * o.pitch / 2, y0 = -(o.rows - 1) * o.pitch / 2;
  for (int r = 0; r < o.rows; ++r)
    for (int c = 0; c < o.cols; ++c) {
      CameraModel t;
      t.intrinsics = {o.focal * uniform(0.99, 1.01), 0.0, o.width / 2.0 - 0.5 + uniform(-8, 8),
                      o.height / 2.0 - 0.5 + uniform(-8, 8)};
      t.intrinsics.fy = t.intrinsics.fx * 1.002;
      t.distortion.k = o.distortion;
      t.rotation = rotation_about(random_axis(), uniform(0.0, o.rotation_deg));
      t.center = Vec3(x0 + c * o.pitch, y0 + r * o.pitch, 0.0) + jitter(o.position_m);
      rig.truth.push_back(t);

      CalibCamera cam;
      char name[32];
      std::snprintf(name, sizeof name, "cam%02d", static_cast<int>(p.cameras.size()));
      cam.name = name;
      cam.width = o.width;
      cam.height = o.height;
      CameraModel& init = cam.initial;
      init.intrinsics = {t.intrinsics.fx * (1.0 + uniform(-o.focal_frac, o.focal_frac)),
                         t.intrinsics.fy * (1.0 + uniform(-o.focal_frac, o.focal_frac)),
                         t.intrinsics.cx + uniform(-o.pp_px, o.pp_px),
                         t.intrinsics.cy + uniform(-o.pp_px, o.pp_px)};
      if (p.cameras.empty()) {
        init.rotation = t.rotation;
        init.center = t.center;
      } else {
        init.rotation = rotation_about(random_axis(), uniform(0.0, o.pose_deg)) * t.rotation;
        init.center = t.center + jitter(o.pose_m);
      }
      p.cameras.push_back(cam);
    }

  const Vec3 half_board((o.board.cols - 1) * o.board.square / 2,
                        (o.board.rows - 1) * o.board.square / 2, 0.0);
  const double ex = (o.cols - 1) * o.pitch / 2 * o.spread + 0.15;
  const double ey = (o.rows - 1) * o.pitch / 2 * o.spread + 0.15;
  for (int s = 0; s < o.shots; ++s) {
    const double phi = uniform(0.0, 2.0 * 3.14159265358979);
    const Mat3 rot = rotation_about(Vec3(std::cos(phi), std::sin(phi), 0.0),
                                    uniform(o.tilt_min_deg, o.tilt_max_deg)) *
                     rotation_about(Vec3(0, 0, 1), uniform(-20.0, 20.0));
    const Vec3 centre(uniform(-ex, ex), uniform(-ey, ey), uniform(o.depth_min, o.depth_max));
    Pose b{rot, centre - rot * half_board};
    rig.true_boards.push_back(b);
    p.shots.push_back("shot" + std::to_string(s) + ".png");
    p.initial_boards.push_back(Pose{rotation_about(random_axis(), uniform(0.0, o.pose_deg)) * rot,
                                    b.translation + jitter(o.pose_m)});
    for (int c = 0; c < static_cast<int>(rig.truth.size()); ++c) {
      BoardDetection d{c, s, {}};
      bool inside = true;
      for (int k = 0; k < o.board.corners() && inside; ++k) {
        const std::optional<Vec2> px = project(rig.truth[c], b.apply(o.board.corner(k)));
        inside =
            px && px->x >= 0.0 && px->y >= 0.0 && px->x <= o.width - 1.0 && px->y <= o.height - 1.0;
        if (inside) d.points.push_back(*px + o.noise_px * Vec2(noise(rng), noise(rng)));
      }
      if (inside) p.detections.push_back(std::move(d));
    }
  }
  return rig;
}

}  // namespace lf
