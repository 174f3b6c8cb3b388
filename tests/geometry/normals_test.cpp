#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

// Depth of the camera-frame plane n.X = c.
cv::Mat plane_depth(const CameraIntrinsics& cam, const cv::Vec3d& n, double c) {
  cv::Mat d(cam.height, cam.width, CV_32F);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double den = n.dot(cv::Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1));
      d.at<float>(v, u) = den > 0 ? static_cast<float>(c / den) : NAN;
    }
  return d;
}

TEST(Normals, TiltedPlaneGivesItsNormalFacingTheCamera) {
  const auto cam = test::test_camera();
  const cv::Vec3d n = cv::normalize(cv::Vec3d(0.3, -0.4, 1.0));  // points away from the camera
  const cv::Mat depth = plane_depth(cam, n, 3.0);
  const Pose pose;  // world = camera
  const cv::Mat normals = estimate_normals(depth, cam, pose);
  const cv::Vec3f got = normals.at<cv::Vec3f>(100, 150);
  EXPECT_NEAR(got.dot(cv::Vec3f(-n)), 1.0, 1e-5);
  EXPECT_NEAR(
      normal_median_error_deg(normals, cv::Mat(depth.size(), CV_32FC3, cv::Scalar(-n[0], -n[1], -n[2]))), 0.0,
      0.05);
}

TEST(Normals, GroundIsUpInTheWorldFrame) {
  const auto cam = test::test_camera();
  const Pose pose = test::looking_north(2.0, 35);
  const cv::Mat normals = estimate_normals(test::render_depth({}, cam, pose), cam, pose);
  const cv::Vec3f n = normals.at<cv::Vec3f>(200, 160);
  EXPECT_NEAR(n[2], 1.0, 1e-4);
}

TEST(Normals, NoSmearingAcrossADepthEdge) {
  // A near box (fronto-parallel, z = 2) in front of a far plane (z = 6).
  const auto cam = test::test_camera();
  cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(6.0f));
  depth(cv::Rect(100, 60, 80, 80)).setTo(2.0f);
  // Tilt the background so the two planes have different normals.
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
      if (depth.at<float>(v, u) > 5)
        depth.at<float>(v, u) = static_cast<float>(6.0 / (1 + 0.3 * (u - cam.cx) / cam.fx));
  const cv::Mat normals = estimate_normals(depth, cam, Pose{});
  const cv::Vec3f expected_box(0, 0, -1);
  // Right next to the edge on both sides the normal is that side's own.
  EXPECT_GT(normals.at<cv::Vec3f>(100, 101).dot(expected_box), 0.9999);
  const cv::Vec3f bg = normals.at<cv::Vec3f>(100, 98);
  const cv::Vec3f bg_far = normals.at<cv::Vec3f>(200, 30);
  EXPECT_GT(bg.dot(bg_far), 0.9999);
  EXPECT_LT(bg.dot(expected_box), 0.99);
}

TEST(Normals, InvalidInputsGiveNaNNotACrash) {
  const auto cam = test::test_camera();
  cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(NAN));
  cv::Mat n = estimate_normals(depth, cam, Pose{});
  EXPECT_EQ(cv::countNonZero(n.reshape(1) == n.reshape(1)), 0);  // all NaN
  depth.setTo(INFINITY);
  n = estimate_normals(depth, cam, Pose{});
  EXPECT_EQ(cv::countNonZero(n.reshape(1) == n.reshape(1)), 0);
  depth.setTo(-1.0f);
  n = estimate_normals(depth, cam, Pose{});
  EXPECT_EQ(cv::countNonZero(n.reshape(1) == n.reshape(1)), 0);
  EXPECT_THROW(estimate_normals(cv::Mat(), cam, Pose{}), InputError);
  NormalConfig bad;
  bad.min_radius = 0;
  EXPECT_THROW(estimate_normals(depth, cam, Pose{}, bad), InputError);
}

}  // namespace
}  // namespace probeless
