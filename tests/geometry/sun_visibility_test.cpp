#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::test {
namespace {

// Ground normals up, wall normals facing the camera (south), from the depth.
cv::Mat scene_normals(const cv::Mat& depth, const CameraIntrinsics& c, const Pose& pose, double wall_y) {
  const cv::Mat pts = points_world_from_depth(depth, c, pose);
  cv::Mat n(depth.size(), CV_32FC3, cv::Scalar::all(NAN));
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const cv::Vec3f p = pts.at<cv::Vec3f>(y, x);
      if (!std::isfinite(p[0])) continue;
      n.at<cv::Vec3f>(y, x) = std::abs(p[1] - wall_y) < 1e-3 ? cv::Vec3f(0, -1, 0) : cv::Vec3f(0, 0, 1);
    }
  return n;
}

struct WallScene : ::testing::Test {
  CameraIntrinsics cam = test_camera();
  Pose pose = looking_north(1.6, 25);
  Scene scene{true, true, 5.0, 1.0};  // a 1 m wall 5 m north of the camera
  cv::Mat depth = render_depth(scene, cam, pose);
  cv::Mat normals = scene_normals(depth, cam, pose, 5.0);
};

TEST_F(WallScene, TheWallShadowsTheGroundInFrontOfItWhenTheSunIsBehindIt) {
  const double el = 20 * CV_PI / 180;
  const cv::Vec3d from_north(0, std::cos(el), std::sin(el));
  VskyConfig rays;
  rays.steps = 48;  // fine enough steps not to jump over the 1 m wall
  const cv::Mat vis = sun_visibility(depth, normals, cam, pose, from_north, rays);
  // The shadow reaches 1 m / tan(20 deg) = 2.75 m south of the wall.
  const double edge = 5.0 - 1.0 / std::tan(el);
  for (double y : {3.0, 4.0, 4.7}) {
    const cv::Point p = project({0.2, y, 0}, cam, pose);
    EXPECT_EQ(vis.at<float>(p), 0.0f) << "ground at y = " << y;
  }
  for (double y : {edge - 0.5, 1.5}) {
    const cv::Point p = project({0.2, y, 0}, cam, pose);
    EXPECT_EQ(vis.at<float>(p), 1.0f) << "ground at y = " << y;
  }
  const cv::Point wall_top = project({0.2, 5.0, 0.8}, cam, pose);
  EXPECT_EQ(vis.at<float>(wall_top), 0.0f);  // its own back faces the sun: blocked by itself
}

TEST_F(WallScene, NothingBlocksASunFromTheCamerasSide) {
  const cv::Mat vis = sun_visibility(depth, normals, cam, pose, {0, -0.8, 0.6});
  for (double y : {2.0, 3.0, 4.7}) EXPECT_EQ(vis.at<float>(project({0.2, y, 0}, cam, pose)), 1.0f) << y;
  EXPECT_EQ(vis.at<float>(project({0.2, 5.0, 0.5}, cam, pose)), 1.0f);
  EXPECT_TRUE(std::isnan(vis.at<float>(0, 0)));  // sky: no surface
}

TEST_F(WallScene, BadInputIsNamed) {
  try {
    sun_visibility(depth, normals, cam, pose, {0, 0, 0});
    FAIL() << "no error for a zero sun vector";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sun_visibility"), std::string::npos);
  }
  EXPECT_THROW(sun_visibility(depth, cv::Mat(), cam, pose, {0, 0, 1}), InputError);
}

}  // namespace
}  // namespace probeless::test
