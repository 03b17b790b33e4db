// The camera model against OpenCV's projectPoints (same conventions), and the distortion's
// inverse on ordinary, strong and folding distortions.
#include "lf/camera.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/calib3d.hpp>
#include <vector>

namespace lf {
namespace {

CameraModel tilted_camera() {
  CameraModel c;
  c.intrinsics = {812.5, 790.25, 319.5, 241.0};
  c.distortion.k = {-0.21, 0.08, 0.0012, -0.0007, -0.015};
  // A rotation of 10 degrees about (1, 2, 0.5) and a centre off the origin.
  const Mat4 r = glm::rotate(Mat4(1.0), glm::radians(10.0), glm::normalize(Vec3(1.0, 2.0, 0.5)));
  c.rotation = Mat3(r);
  c.center = Vec3(0.05, -0.02, 0.01);
  return c;
}

TEST(Camera, ProjectionMatchesOpenCv) {
  const CameraModel c = tilted_camera();
  std::vector<cv::Point3d> object;
  for (int i = -3; i <= 3; ++i)
    for (int j = -2; j <= 2; ++j) object.emplace_back(0.1 * i, 0.08 * j, 1.2 + 0.05 * i * j);
  // OpenCV wants X_cam = R X + t: t = -R C.
  cv::Matx33d R;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) R(row, col) = c.rotation[col][row];
  cv::Mat rvec;
  cv::Rodrigues(R, rvec);
  const Vec3 t = -(c.rotation * c.center);
  const cv::Vec3d tvec(t.x, t.y, t.z);
  const cv::Matx33d K(c.intrinsics.fx, 0, c.intrinsics.cx, 0, c.intrinsics.fy, c.intrinsics.cy, 0,
                      0, 1);
  const std::vector<double> dist(c.distortion.k.begin(), c.distortion.k.end());
  std::vector<cv::Point2d> expected;
  cv::projectPoints(object, rvec, tvec, K, dist, expected);
  for (size_t i = 0; i < object.size(); ++i) {
    const auto p = project(c, Vec3(object[i].x, object[i].y, object[i].z));
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x, expected[i].x, 1e-9) << i;
    EXPECT_NEAR(p->y, expected[i].y, 1e-9) << i;
  }
  EXPECT_FALSE(project(c, c.center - Vec3(c.rotation[0][2], c.rotation[1][2], c.rotation[2][2])));
}

TEST(Camera, UndistortInvertsDistortOverTheImage) {
  const Distortion d = tilted_camera().distortion;
  int checked = 0;
  for (double x = -0.45; x <= 0.45; x += 0.05)
    for (double y = -0.35; y <= 0.35; y += 0.05) {
      const Vec2 n(x, y);
      const auto back = undistort(d, distort(d, n));
      ASSERT_TRUE(back.has_value()) << x << " " << y;
      EXPECT_NEAR(back->x, x, 1e-10);
      EXPECT_NEAR(back->y, y, 1e-10);
      ++checked;
    }
  EXPECT_GT(checked, 200);
}

TEST(Camera, UndistortRefusesWhereTheModelFolds) {
  // Strong barrel distortion: xd = x (1 - 0.5 r^2) peaks at r = sqrt(2/3) (xd ~ 0.544) and folds
  // back beyond. A distorted radius above the peak has no preimage.
  Distortion d;
  d.k = {-0.5, 0.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(undistort(d, Vec2(0.6, 0.0)).has_value());
  const auto inside = undistort(d, Vec2(0.4, 0.0));
  ASSERT_TRUE(inside.has_value());
  EXPECT_NEAR(distort(d, *inside).x, 0.4, 1e-12);
  EXPECT_FALSE(undistort(d, Vec2(std::nan(""), 0.0)).has_value());
}

TEST(Camera, PixelConventionsConvert) {
  const Intrinsics k{500.0, 500.0, 319.5, 239.5};
  const Vec2 centre_pixel = to_pixel(k, Vec2(0.0));
  EXPECT_EQ(centre_pixel, Vec2(319.5, 239.5));
  EXPECT_EQ(corner_point(centre_pixel), Vec2(320.0, 240.0));  // the middle of a 640x480 image
  EXPECT_EQ(opencv_point(corner_point(Vec2(3.0, 4.0))), Vec2(3.0, 4.0));
  EXPECT_EQ(to_normalized(k, to_pixel(k, Vec2(0.25, -0.125))), Vec2(0.25, -0.125));
}

}  // namespace
}  // namespace lf
