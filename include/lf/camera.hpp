// A calibrated camera: pinhole intrinsics, OpenCV's radial-tangential lens distortion and a pose,
// in double precision. Shared by calibration (calib/), which estimates them, and `ingest rig`,
// which undistorts raw images with them.
//
// Conventions (those of OpenCV's calibrateCamera, so figures compare directly):
//  - Camera frame: x right, y down, z forward (the camera looks along +z).
//  - A point X (rig frame) is in the camera frame at Xc = R (X - C): R rotates rig axes into
//    camera axes, C is the camera centre in the rig frame.
//  - Normalized coordinates (x, y) = (Xc.x / Xc.z, Xc.y / Xc.z); with r^2 = x^2 + y^2,
//      radial = 1 + k1 r^2 + k2 r^4 + k3 r^6
//      xd = x radial + 2 p1 x y + p2 (r^2 + 2 x^2)
//      yd = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y
//  - Pixel (u, v) = (fx xd + cx, fy yd + cy) with pixel CENTRES at integers (u = 0 is the centre
//    of the left column).
//  - Elsewhere lfedit measures image points from the top-left CORNER of the top-left pixel
//    (pixel centres at +0.5): rig.json's homographies act on such points of the undistorted
//    image. corner_point() and opencv_point() convert between the two.
#pragma once

#include <array>
#include <optional>

#include "lf/geometry.hpp"

namespace lf {

using Vec2 = glm::dvec2;
using Mat3 = glm::dmat3;  // column-major (glm): m[col][row]

// OpenCV's order: k1, k2, p1, p2, k3.
struct Distortion {
  std::array<double, 5> k{0.0, 0.0, 0.0, 0.0, 0.0};
  bool is_zero() const { return k[0] == 0 && k[1] == 0 && k[2] == 0 && k[3] == 0 && k[4] == 0; }
};

struct Intrinsics {
  double fx = 1.0, fy = 1.0;  // focal lengths in pixels
  double cx = 0.0, cy = 0.0;  // principal point, OpenCV convention (pixel centres at integers)
};

struct CameraModel {
  Intrinsics intrinsics;
  Distortion distortion;
  Mat3 rotation{1.0};  // rig frame -> camera frame (rows are the camera axes in rig coordinates)
  Vec3 center{0.0};    // camera centre in the rig frame
};

// The distortion model applied to normalized coordinates.
Vec2 distort(const Distortion& d, const Vec2& normalized);
// Its inverse by Newton's method on the 2x2 Jacobian, started from the distorted point: the
// normalized point that distort() maps to `distorted` within 1e-12, or nullopt when the
// iteration does not converge there (the model folds over, or the point is outside where it is
// invertible).
std::optional<Vec2> undistort(const Distortion& d, const Vec2& distorted);

// Pixel <-> normalized through the intrinsics (no distortion).
inline Vec2 to_pixel(const Intrinsics& k, const Vec2& n) {
  return Vec2(k.fx * n.x + k.cx, k.fy * n.y + k.cy);
}
inline Vec2 to_normalized(const Intrinsics& k, const Vec2& p) {
  return Vec2((p.x - k.cx) / k.fx, (p.y - k.cy) / k.fy);
}
// OpenCV pixel convention <-> lfedit's corner convention.
inline Vec2 corner_point(const Vec2& opencv) { return opencv + Vec2(0.5); }
inline Vec2 opencv_point(const Vec2& corner) { return corner - Vec2(0.5); }

// The point in the camera frame, or nullopt when `camera` sees it at depth <= 0 (behind it).
std::optional<Vec3> to_camera(const CameraModel& camera, const Vec3& rig_point);
// Where the camera images a rig-frame point (OpenCV pixel convention, distortion applied), or
// nullopt when the point is not in front of the camera.
std::optional<Vec2> project(const CameraModel& camera, const Vec3& rig_point);

// The 3x3 matrix K of the intrinsics (row-major array: K[row][col]).
std::array<std::array<double, 3>, 3> camera_matrix(const Intrinsics& k);

}  // namespace lf
