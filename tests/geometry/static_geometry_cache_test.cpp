#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

TEST(StaticGeometryCache, RecomputesOnlyWhenPoseOrDepthChange) {
  const auto cam = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  test::Scene scene;
  scene.wall = true;
  scene.wall_y = 5;
  scene.wall_h = 2;
  const cv::Mat depth = test::render_depth(scene, cam, pose);
  VskyConfig vc;
  vc.directions = 16;
  StaticGeometryCache cache(cam, {}, vc);
  EXPECT_FALSE(cache.valid());
  EXPECT_TRUE(cache.update(depth, pose));
  ASSERT_TRUE(cache.valid());
  EXPECT_EQ(cache.vsky().size(), depth.size());
  // Same depth with small noise and one small changed spot: no recomputation.
  cv::Mat noisy = depth.clone();
  noisy(cv::Rect(10, 100, 5, 5)).setTo(1.0f);  // 25 of 19200 pixels
  noisy *= 1.001;
  EXPECT_FALSE(cache.update(noisy, pose));
  EXPECT_EQ(cache.recomputations(), 1);
  // A large change of the static depth.
  cv::Mat moved = depth.clone();
  moved(cv::Rect(0, 60, 160, 30)).setTo(1.0f);
  EXPECT_TRUE(cache.update(moved, pose));
  // A pose change (camera panned by 1 degree).
  Pose panned = pose;
  const double a = CV_PI / 180;
  panned.R_world_from_camera =
      cv::Matx33d(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1) *
      pose.R_world_from_camera;
  EXPECT_TRUE(cache.update(moved, panned));
  EXPECT_FALSE(cache.update(moved, panned));
  EXPECT_EQ(cache.recomputations(), 3);
  EXPECT_THROW(cache.update(cv::Mat(), pose), InputError);
}

TEST(StaticGeometryCache, VskyMatchesTheDenseComputation) {
  const auto cam = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  const cv::Mat depth = test::render_depth({}, cam, pose);
  StaticGeometryCache cache(cam);
  cache.update(depth, pose);
  const cv::Mat direct = sky_view_factor(depth, estimate_normals(depth, cam, pose), cam, pose);
  cv::Mat diff;
  cv::absdiff(cache.vsky(), direct, diff);
  EXPECT_LT(cv::norm(diff, cv::NORM_INF, direct == direct), 1e-6);
}

}  // namespace
}  // namespace probeless
