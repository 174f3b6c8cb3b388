#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

TEST(ComputeGeometry, UsesCameraSuppliedDisparity) {
  Rig rig;
  rig.camera = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  const cv::Mat depth = test::render_depth({}, rig.camera, pose);
  Frame f;
  f.left = cv::Mat(depth.size(), CV_8UC3, cv::Scalar::all(100));  // untextured: matching would fail
  f.right = f.left.clone();
  f.disparity = rig.camera.fx * rig.camera.baseline_m / depth;
  GeometryConfig cfg;
  cfg.dense_vsky = true;
  const FrameGeometry g = compute_geometry(f, rig, pose, cfg);
  EXPECT_NEAR(g.depth.at<float>(100, 80), depth.at<float>(100, 80), 1e-4);
  EXPECT_NEAR(g.points_world.at<cv::Vec3f>(100, 80)[2], 0.0, 1e-3);
  EXPECT_NEAR(g.normals_world.at<cv::Vec3f>(100, 80)[2], 1.0, 1e-4);
  EXPECT_NEAR(g.vsky.at<float>(100, 80), 1.0, 1e-5);
  // With a cache, V_sky comes from it.
  StaticGeometryCache cache(rig.camera);
  const FrameGeometry g2 = compute_geometry(f, rig, pose, GeometryConfig{}, &cache);
  EXPECT_EQ(cache.recomputations(), 1);
  EXPECT_NEAR(g2.vsky.at<float>(100, 80), 1.0, 1e-5);
  f.disparity = cv::Mat(10, 10, CV_32F);
  EXPECT_THROW(compute_geometry(f, rig, pose, cfg), InputError);
}

TEST(ComputeGeometry, WithACacheTheNormalsAreFittedOnlyWhereTheDepthChanged) {
  Rig rig;
  rig.camera = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  const cv::Mat depth = test::render_depth({}, rig.camera, pose);
  Frame f;
  f.left = cv::Mat(depth.size(), CV_8UC3, cv::Scalar::all(100));
  f.right = f.left.clone();
  f.disparity = rig.camera.fx * rig.camera.baseline_m / depth;
  StaticGeometryCache cache(rig.camera);
  compute_geometry(f, rig, pose, GeometryConfig{}, &cache);  // fills the cache
  // Disparity 0.1 px larger everywhere (within the reuse tolerance; a fit
  // would tilt every normal a little) and a nearer patch: fitted there, the
  // cache's normals (the same bits) elsewhere.
  f.disparity = f.disparity + 0.1f;
  f.disparity(cv::Rect(60, 80, 12, 12)).setTo(cv::Scalar(30.0f));
  const cv::Mat cached = cache.normals_world().clone();
  const FrameGeometry g = compute_geometry(f, rig, pose, GeometryConfig{}, &cache);
  const cv::Vec3f far = g.normals_world.at<cv::Vec3f>(110, 140), kept = cached.at<cv::Vec3f>(110, 140);
  EXPECT_TRUE(far == kept);
  EXPECT_NEAR(far[2], 1.0f, 1e-4);  // ground
  const cv::Vec3f patch = g.normals_world.at<cv::Vec3f>(86, 66);
  EXPECT_LT(patch[2], 0.9f);  // a face towards the camera, not the ground's up
  const cv::Vec3f refit = estimate_normals(g.depth, rig.camera, pose).at<cv::Vec3f>(110, 140);
  EXPECT_FALSE(refit == kept);  // so the kept normal was taken, not fitted again
}

TEST(ComputeGeometry, ComputesDisparityWhenTheFrameHasNone) {
  Rig rig;
  rig.camera = test::test_camera(160, 120, 80);
  Frame f;
  cv::Mat tex(120, 200, CV_8UC3);
  cv::RNG(3).fill(tex, cv::RNG::UNIFORM, 0, 255);
  f.left = tex(cv::Rect(0, 0, 160, 120)).clone();
  f.right = tex(cv::Rect(8, 0, 160, 120)).clone();  // right(x) = left(x + 8): disparity 8
  GeometryConfig cfg;
  cfg.disparity.method = DisparityConfig::Method::SGBM;
  const FrameGeometry g = compute_geometry(f, rig, Pose{}, cfg);
  EXPECT_NEAR(g.disparity.at<float>(60, 100), 8.0, 0.3);
  EXPECT_TRUE(g.vsky.empty());
}

}  // namespace
}  // namespace probeless
