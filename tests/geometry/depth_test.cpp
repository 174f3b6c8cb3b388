#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

namespace probeless {
namespace {

TEST(DepthFromDisparity, InvertsFxBaseline) {
  const auto cam = test::test_camera();
  cv::Mat disp(2, 3, CV_32F);
  disp.at<float>(0, 0) = 10;
  disp.at<float>(0, 1) = 0;
  disp.at<float>(0, 2) = -3;
  disp.at<float>(1, 0) = NAN;
  disp.at<float>(1, 1) = INFINITY;
  disp.at<float>(1, 2) = std::numeric_limits<float>::denorm_min();  // depth overflows: none
  const cv::Mat z = depth_from_disparity(disp, cam);
  EXPECT_NEAR(z.at<float>(0, 0), cam.fx * cam.baseline_m / 10, 1e-5);
  for (int i = 1; i < 6; ++i) EXPECT_TRUE(std::isnan(z.at<float>(i / 3, i % 3))) << i;
}

// Every pixel, in the vector body and in the row's tail (37 columns), bit for
// bit what the per-pixel definition gives: fx B / d where d and the depth are
// positive and finite, else NaN (0, negative, NaN, Inf, denormal, huge).
TEST(DepthFromDisparity, EveryPixelIsThePerPixelDefinition) {
  const auto cam = test::test_camera();
  const float specials[] = {
      0.0f,   -0.0f, -3.0f, NAN, INFINITY, -INFINITY, std::numeric_limits<float>::denorm_min(),
      1e-30f, 3e38f, 0.25f};
  cv::Mat disp(5, 37, CV_32F);
  cv::RNG(11).fill(disp, cv::RNG::UNIFORM, 0.01, 120.0);
  for (int i = 0; i < disp.rows * disp.cols; i += 3)
    disp.at<float>(i / disp.cols, i % disp.cols) = specials[(i / 3) % std::size(specials)];
  const cv::Mat z = depth_from_disparity(disp, cam);
  const float fb = static_cast<float>(cam.fx * cam.baseline_m);
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x) {
      const float v = disp.at<float>(y, x);
      const float q = v > 0 && std::isfinite(v) ? fb / v : NAN;
      const float want = std::isfinite(q) && q > 0 ? q : NAN;
      const float got = z.at<float>(y, x);
      EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << "at " << x << "," << y << " d = " << v;
    }
}

TEST(DepthFromDisparity, WritesIntoAGivenBufferOfTheRightShape) {
  const auto cam = test::test_camera();
  cv::Mat disp(2, 3, CV_32F, cv::Scalar(4));
  disp.at<float>(1, 2) = NAN;
  const cv::Mat buffer(2, 3, CV_32F, cv::Scalar(-1));
  const cv::Mat z = depth_from_disparity(disp, cam, buffer);
  EXPECT_EQ(z.data, buffer.data);
  const cv::Mat fresh = depth_from_disparity(disp, cam);
  EXPECT_EQ(std::memcmp(z.data, fresh.data, fresh.total() * fresh.elemSize()), 0)
      << "the same depths, and NaN where the fresh map has NaN";
  EXPECT_NE(depth_from_disparity(disp, cam, cv::Mat(3, 2, CV_32F)).data, nullptr);  // wrong shape: a new map
  EXPECT_EQ(depth_from_disparity(disp, cam, cv::Mat(3, 2, CV_32F)).size(), disp.size());
}

TEST(DepthFromDisparity, RejectsBadInput) {
  auto cam = test::test_camera();
  EXPECT_THROW(depth_from_disparity(cv::Mat(), cam), InputError);
  EXPECT_THROW(depth_from_disparity(cv::Mat(2, 2, CV_8U), cam), InputError);
  cam.baseline_m = 0;
  EXPECT_THROW(depth_from_disparity(cv::Mat(2, 2, CV_32F, cv::Scalar(1)), cam), InputError);
}

TEST(DisparityFromDepth, IsTheInverseAndMarksNoDepth) {
  const auto cam = test::test_camera();
  cv::Mat depth(1, 5, CV_32F);
  depth.at<float>(0, 0) = 2.0f;
  depth.at<float>(0, 1) = 0.0f;
  depth.at<float>(0, 2) = -1.0f;
  depth.at<float>(0, 3) = NAN;
  depth.at<float>(0, 4) = INFINITY;
  const cv::Mat d = disparity_from_depth(depth, cam);
  EXPECT_NEAR(d.at<float>(0, 0), cam.fx * cam.baseline_m / 2.0, 1e-5);
  for (int x = 1; x < 5; ++x) EXPECT_TRUE(std::isnan(d.at<float>(0, x))) << x;
  EXPECT_NEAR(depth_from_disparity(d, cam).at<float>(0, 0), 2.0f, 1e-6);
  EXPECT_THROW(disparity_from_depth(cv::Mat(), cam), InputError);
}

TEST(PointsWorld, RecoverTheGroundPlane) {
  const auto cam = test::test_camera();
  const Pose pose = test::looking_north(2.0, 30);
  const cv::Mat depth = test::render_depth({}, cam, pose);
  const cv::Mat pw = points_world_from_depth(depth, cam, pose);
  int n = 0;
  for (int v = 0; v < cam.height; v += 7)
    for (int u = 0; u < cam.width; u += 7) {
      if (std::isnan(depth.at<float>(v, u))) {
        EXPECT_TRUE(std::isnan(pw.at<cv::Vec3f>(v, u)[2]));
        continue;
      }
      EXPECT_NEAR(pw.at<cv::Vec3f>(v, u)[2], 0.0, 1e-3 * depth.at<float>(v, u));
      ++n;
    }
  EXPECT_GT(n, 100);
  // The camera-frame point of the principal pixel lies on the optical axis.
  const cv::Mat pc = points_camera_from_depth(depth, cam);
  const cv::Vec3f c = pc.at<cv::Vec3f>(static_cast<int>(cam.cy), static_cast<int>(cam.cx));
  EXPECT_NEAR(c[0], 0.0, 0.02 * c[2]);
}

}  // namespace
}  // namespace probeless
