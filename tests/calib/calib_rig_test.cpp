// The rig frame, the ST rectangle and the homographies, on the TRUE solution of synthetic rigs.
#include "calib_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "calib_synth.hpp"
#include "lf/calib.hpp"

namespace lf {
namespace {

// The problem a perfect detector would give for a synthetic rig (true corners), and the truth
// moved into an arbitrary solver frame (as a solver's gauge would leave it).
struct TrueCase {
  synth::SynthRig rig;
  CalibProblem problem;
  CalibSolution solution;
};

TrueCase true_case(const synth::SynthRigSpec& spec) {
  TrueCase t;
  t.rig = synth::make_synth_rig(spec);
  t.problem.board = spec.board;
  t.problem.shots = t.rig.shots;
  for (size_t c = 0; c < t.rig.cameras.size(); ++c) {
    t.problem.cameras.push_back(CalibCamera{t.rig.names[c], spec.width, spec.height, {}});
    for (size_t s = 0; s < t.rig.shots.size(); ++s) {
      if (synth::sees_whole_board(t.rig, int(c), int(s), 2.0))
        t.problem.detections.push_back(
            BoardDetection{int(c), int(s), synth::true_corners(t.rig, int(c), int(s))});
    }
  }
  // Solver frame = camera 0's frame: X_s = R0 (X - C0).
  const CameraModel c0 = t.rig.cameras[0];
  t.solution = synth::true_solution(t.rig);
  for (CalibCameraResult& r : t.solution.cameras) {
    r.model.center = c0.rotation * (r.model.center - c0.center);
    r.model.rotation = r.model.rotation * glm::transpose(c0.rotation);
  }
  for (Pose& b : t.solution.boards) {
    b.rotation = c0.rotation * b.rotation;
    b.translation = c0.rotation * (b.translation - c0.center);
  }
  return t;
}

Vec3 row_of(const Mat3& m, int r) { return Vec3(m[0][r], m[1][r], m[2][r]); }

void expect_sees_rectangle(const RigFrame& rig, double scale, bool all) {
  bool every = true;
  for (const RigCameraEntry& e : rig.cameras) {
    for (int j = 0; j <= 20; ++j) {
      for (int i = 0; i <= 20; ++i) {
        const Vec3 p((-1 + i / 10.0) * rig.half_width * scale,
                     (-1 + j / 10.0) * rig.half_height * scale, -rig.st_depth);
        const auto q = project(e.model, p);
        const bool in =
            q && q->x >= -0.5 && q->y >= -0.5 && q->x <= e.width - 0.5 && q->y <= e.height - 0.5;
        every = every && in;
      }
    }
  }
  EXPECT_EQ(every, all) << "rectangle scaled by " << scale;
}

TEST(CalibRig, FrameOfATrueThreeByThreeRig) {
  synth::SynthRigSpec spec;
  TrueCase t = true_case(spec);
  const RigFrame rig = fit_rig_frame(t.problem, t.solution, 3, 3);
  Vec3 mean(0.0);
  double sxz = 0, syz = 0, szz = 0, sxx = 0, syy = 0;
  for (const RigCameraEntry& e : rig.cameras) mean += e.model.center;
  mean /= 9.0;
  EXPECT_LT(glm::length(mean), 1e-12) << "origin at the centroid";
  for (const RigCameraEntry& e : rig.cameras) {
    const Vec3& c = e.model.center;
    sxz += c.x * c.z;
    syz += c.y * c.z;
    szz += c.z * c.z;
    sxx += c.x * c.x;
    syy += c.y * c.y;
    EXPECT_LT(row_of(e.model.rotation, 2).z, -0.99) << e.name << " looks toward -z";
  }
  EXPECT_LT(std::abs(sxz), 1e-12) << "z is the fitted plane's normal";
  EXPECT_LT(std::abs(syz), 1e-12);
  EXPECT_LT(szz, 0.01 * std::min(sxx, syy));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const Vec3 p = rig.cameras[size_t(r * 3 + c)].model.center;
      if (c > 0) {
        const Vec3 q = rig.cameras[size_t(r * 3 + c - 1)].model.center;
        EXPECT_NEAR(p.x - q.x, spec.pitch, 0.006) << "x along the columns";
        EXPECT_NEAR(p.y - q.y, 0.0, 0.006);
      }
      if (r > 0) {
        const Vec3 q = rig.cameras[size_t((r - 1) * 3 + c)].model.center;
        EXPECT_NEAR(q.y - p.y, spec.pitch, 0.006) << "y up, row 0 the top";
      }
      // Near the generator's own frame (it differs by the cameras' small offsets only).
      EXPECT_LT(glm::length(p - t.rig.cameras[size_t(r * 3 + c)].center), 0.006);
    }
  }
  // The median board depth (the boards are at 0.9 m +- 15%).
  EXPECT_GT(rig.st_depth, 0.75);
  EXPECT_LT(rig.st_depth, 1.05);
  EXPECT_EQ(rig.view_width, spec.width);
  EXPECT_EQ(rig.view_height, spec.height);
  EXPECT_NEAR(rig.half_width / rig.half_height, double(spec.width) / spec.height, 1e-12);
  expect_sees_rectangle(rig, 0.999, true);
  expect_sees_rectangle(rig, 1.02, false);  // and it is the largest
}

TEST(CalibRig, GantryTakesItsMissingAxisFromTheViewingDirection) {
  synth::SynthRigSpec spec;
  spec.rows = 1;
  spec.cols = 5;
  spec.position_error = 0.0005;
  TrueCase t = true_case(spec);
  const RigFrame rig = fit_rig_frame(t.problem, t.solution, 1, 5);
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const RigCameraEntry& e = rig.cameras[i];
    EXPECT_LT(row_of(e.model.rotation, 2).z, -0.99) << e.name;
    EXPECT_LT(glm::length(e.model.center - t.rig.cameras[i].center), 0.003) << e.name;
    if (i > 0) {
      EXPECT_NEAR(e.model.center.x - rig.cameras[i - 1].model.center.x, spec.pitch, 0.002);
    }
    // y up: the cameras' own y axes (down) point to -y.
    EXPECT_LT(row_of(e.model.rotation, 1).y, -0.99) << e.name;
  }
  // A column gantry (5x1): y along the rows (down the rows), x from y and z.
  spec.rows = 5;
  spec.cols = 1;
  TrueCase u = true_case(spec);
  const RigFrame col = fit_rig_frame(u.problem, u.solution, 5, 1);
  for (size_t i = 0; i < col.cameras.size(); ++i) {
    EXPECT_LT(glm::length(col.cameras[i].model.center - u.rig.cameras[i].center), 0.003);
    EXPECT_GT(row_of(col.cameras[i].model.rotation, 0).x, 0.99);
  }
}

// A distortion model the shots do not constrain toward the corners (k3 of -14 from 4 shots of
// a 1x2 rig, as a clang-built synthetic capture gave) folds over inside the image: undistort()
// fails on most of the border (the solver warns of the fold). The camera still sees the ST plane's
// centre, so the frame is fitted, and the ST rectangle keeps to where the model inverts.
TEST(CalibRig, AModelThatFoldsNearTheCornersStillSeesTheCentre) {
  synth::SynthRigSpec spec;
  spec.rows = 1;
  spec.cols = 2;
  spec.width = 320;
  spec.height = 240;
  spec.focal = 280;
  TrueCase t = true_case(spec);
  const RigFrame plain = fit_rig_frame(t.problem, t.solution, 1, 2);
  t.solution.cameras[0].model.distortion.k = {-0.159, 1.589, 0.0, 0.0, -14.3};
  RigFrame rig;
  ASSERT_NO_THROW(rig = fit_rig_frame(t.problem, t.solution, 1, 2));
  EXPECT_GT(rig.half_height, 0.1 * plain.half_height);
  EXPECT_LT(rig.half_height, plain.half_height);
  // Every point of the rectangle: inside camera 0's image and where its model inverts.
  const RigCameraEntry& e = rig.cameras[0];
  for (int j = 0; j <= 20; ++j) {
    for (int i = 0; i <= 20; ++i) {
      const Vec3 p((-1 + i / 10.0) * rig.half_width * 0.999,
                   (-1 + j / 10.0) * rig.half_height * 0.999, -rig.st_depth);
      const auto c = to_camera(e.model, p);
      ASSERT_TRUE(c && c->z > 0.0);
      const Vec2 n(c->x / c->z, c->y / c->z);
      const Vec2 d = distort(e.model.distortion, n);
      const Vec2 q = to_pixel(e.model.intrinsics, d);
      EXPECT_TRUE(q.x >= -0.5 && q.y >= -0.5 && q.x <= e.width - 0.5 && q.y <= e.height - 0.5);
      const auto back = undistort(e.model.distortion, d);
      ASSERT_TRUE(back.has_value()) << i << ", " << j;
      EXPECT_LT(glm::length(*back - n), 1e-6);
    }
  }
}

TEST(CalibRig, HomographyMapsIdealPixelsToTheirPlaneTexels) {
  synth::SynthRigSpec spec;
  TrueCase t = true_case(spec);
  RigFrameOptions options;
  options.st_depth = 1.5;
  options.view_width = 400;
  options.view_height = 300;
  const RigFrame rig = fit_rig_frame(t.problem, t.solution, 3, 3, options);
  EXPECT_EQ(rig.st_depth, 1.5);
  for (const RigCameraEntry& e : rig.cameras) {
    for (const Vec2 xy : {Vec2(0.0), Vec2(0.2, -0.1), Vec2(-0.3, 0.25)}) {
      const Vec3 p(xy.x, xy.y, -1.5);
      const auto c = to_camera(e.model, p);
      ASSERT_TRUE(c.has_value());
      const Vec2 ideal = corner_point(to_pixel(e.model.intrinsics, Vec2(c->x, c->y) / c->z));
      const auto& h = e.homography;
      const double w = h[2][0] * ideal.x + h[2][1] * ideal.y + h[2][2];
      const double s = (h[0][0] * ideal.x + h[0][1] * ideal.y + h[0][2]) / w;
      const double tt = (h[1][0] * ideal.x + h[1][1] * ideal.y + h[1][2]) / w;
      EXPECT_NEAR(s, (xy.x + rig.half_width) / (2 * rig.half_width) * 400, 1e-7) << e.name;
      EXPECT_NEAR(tt, (rig.half_height - xy.y) / (2 * rig.half_height) * 300, 1e-7) << e.name;
    }
  }
  // RIG.json: valid JSON with every field, finite.
  const auto j = nlohmann::json::parse(rig_json_text(rig));
  EXPECT_EQ(j["format"], "lfedit-rig");
  EXPECT_EQ(j["cameras"].size(), 9u);
  const auto& c4 = j["cameras"][4];
  EXPECT_EQ(c4["name"], "cam_01_01");
  EXPECT_EQ(c4["image"], "cam_01_01.png");
  EXPECT_EQ(c4["row"], 1);
  EXPECT_EQ(c4["col"], 1);
  EXPECT_DOUBLE_EQ(c4["intrinsics"]["fx"].get<double>(), rig.cameras[4].model.intrinsics.fx);
  EXPECT_DOUBLE_EQ(c4["distortion"][0].get<double>(), rig.cameras[4].model.distortion.k[0]);
  EXPECT_DOUBLE_EQ(c4["rotation"][2][1].get<double>(), rig.cameras[4].model.rotation[1][2]);
  EXPECT_DOUBLE_EQ(c4["center"][2].get<double>(), rig.cameras[4].model.center.z);
  EXPECT_DOUBLE_EQ(c4["position"][0].get<double>(), rig.cameras[4].model.center.x);
  EXPECT_TRUE(c4["sigma"].contains("center_m"));
  EXPECT_EQ(j["view_size"]["width"], 400);
}

}  // namespace
}  // namespace lf
