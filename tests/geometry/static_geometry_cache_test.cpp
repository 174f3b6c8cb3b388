#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstring>
#include <vector>

namespace probeless {
namespace {

bool same(float p, float q) { return p == q || (std::isnan(p) && std::isnan(q)); }

int differing(const cv::Mat& a, const cv::Mat& b) {
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      for (int c = 0; c < a.channels(); ++c)
        n += !same(a.ptr<float>(y)[x * a.channels() + c], b.ptr<float>(y)[x * b.channels() + c]);
  return n;
}

TEST(StaticGeometryCache, RecomputesWhereTheDepthChangedAndWholeWhenThePoseDoes) {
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
  EXPECT_TRUE(cache.last_update().full);
  EXPECT_EQ(cache.vsky().size(), depth.size());
  // Noise within the tolerance changes nothing, nor does a spot of fewer
  // than 1 % of the pixels.
  EXPECT_FALSE(cache.update(depth * 1.001, pose));
  cv::Mat noisy = depth.clone();
  noisy(cv::Rect(10, 100, 5, 5)).setTo(1.0f);  // 25 of 19200 pixels
  noisy *= 1.001;
  EXPECT_FALSE(cache.update(noisy, pose));
  // 1.25 % changed: only those pixels are taken, and V_sky is brought up to date around them.
  noisy(cv::Rect(10, 100, 20, 12)).setTo(1.0f);
  EXPECT_TRUE(cache.update(noisy, pose));
  EXPECT_FALSE(cache.last_update().full);
  EXPECT_EQ(cache.last_update().changed_pixels, 240u);
  EXPECT_EQ(cache.depth().at<float>(100, 10), noisy.at<float>(100, 10));
  EXPECT_EQ(cache.depth().at<float>(50, 80), depth.at<float>(50, 80));  // within tolerance: kept
  EXPECT_EQ(cache.recomputations(), 1);
  EXPECT_EQ(cache.partial_updates(), 1);
  // A change of more than a quarter of the static depth: everything anew.
  cv::Mat moved = depth.clone();
  moved(cv::Rect(0, 50, 160, 40)).setTo(1.0f);
  EXPECT_TRUE(cache.update(moved, pose));
  EXPECT_TRUE(cache.last_update().full);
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

// A box placed in the scene, then taken away again: after each partial
// update the cache holds what a computation from scratch on its depth gives,
// and the maps it handed out before are left as they were.
TEST(StaticGeometryCache, APartialUpdateEqualsARecomputationFromScratch) {
  const auto cam = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  test::Scene scene;
  scene.wall = true;
  scene.wall_y = 6;
  scene.wall_h = 2;
  const cv::Mat depth = test::render_depth(scene, cam, pose);
  VskyConfig vc;
  vc.directions = 16;
  vc.steps = 12;
  NormalConfig nc;
  nc.max_radius = 16;  // a change moves the normals within about this distance
  CacheConfig every_change;
  every_change.min_changed_fraction = 0;
  StaticGeometryCache cache(cam, nc, vc, every_change);
  cache.update(depth, pose);
  const cv::Mat vsky_before = cache.vsky(), kept = vsky_before.clone();
  cv::Mat placed = depth.clone();
  placed(cv::Rect(70, 70, 14, 12)).setTo(3.2f);
  for (const cv::Mat& next : {placed, depth}) {
    ASSERT_TRUE(cache.update(next, pose));
    if (next.data == placed.data) {
      EXPECT_GT(differing(cache.vsky(), vsky_before), 0);
      EXPECT_EQ(differing(vsky_before, kept), 0);
    }
    EXPECT_FALSE(cache.last_update().full);
    EXPECT_EQ(cache.last_update().changed_pixels, 14u * 12u);
    EXPECT_GT(cache.last_update().normals_changed, 0u);
    EXPECT_LT(cache.last_update().nodes_marched, 41u * 31u / 2);
    EXPECT_LT(cache.last_update().pixels_recomputed, 160u * 120u / 2);
    EXPECT_EQ(differing(cache.depth(), next), 0);
    // The normals are taken where they moved by more than the tolerance (a
    // fit over a changed map moves normals far from the change), and V_sky
    // is exactly that of the cached depth and normals.
    const cv::Mat fitted = estimate_normals(next, cam, pose, nc);
    cv::Mat diff;
    cv::absdiff(cache.normals_world(), fitted, diff);
    EXPECT_LE(cv::norm(diff.reshape(1), cv::NORM_INF, fitted.reshape(1) == fitted.reshape(1)), 0.01);
    EXPECT_EQ(differing(cache.vsky(), sky_view_factor(next, cache.normals_world(), cam, pose, vc)), 0);
    // And close to V_sky from scratch: a normal within 0.01 moves V_open by
    // at most 0.005 and a ray's outcome only near an occluder's edge.
    const cv::Mat scratch = sky_view_factor(next, fitted, cam, pose, vc);
    cv::absdiff(cache.vsky(), scratch, diff);
    EXPECT_LE(cv::mean(diff, scratch == scratch)[0], 0.005);
  }
  EXPECT_EQ(cache.recomputations(), 1);
}

// Over stereo-like depth a change moves the refitted normals far from it,
// most by less than the tolerance: those keep their cached value (and their
// V_sky rays), so fewer normals are taken than the fit moved, none more than
// 0.01 from the fit, and V_sky stays exactly that of the cached maps.
TEST(StaticGeometryCache, NormalsMovedWithinTheToleranceKeepTheirCachedValue) {
  const auto cam = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  test::Scene scene;
  scene.wall = true;
  scene.wall_y = 6;
  scene.wall_h = 2;
  cv::Mat depth = test::render_depth(scene, cam, pose);
  cv::Mat noise(depth.size(), CV_32F);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.01);
  depth = depth.mul(1.0f + noise);
  cv::Mat placed = depth.clone();
  placed(cv::Rect(70, 70, 14, 12)).setTo(3.2f);
  NormalConfig nc;
  nc.max_radius = 16;
  VskyConfig vc;
  vc.directions = 16;
  vc.steps = 12;
  CacheConfig every_change;
  every_change.min_changed_fraction = 0;
  StaticGeometryCache cache(cam, nc, vc, every_change);
  cache.update(depth, pose);
  const cv::Mat before = cache.normals_world().clone();
  ASSERT_TRUE(cache.update(placed, pose));
  const cv::Mat fitted = estimate_normals(placed, cam, pose, nc);
  int moved = 0;  // pixels whose fitted normal differs from the cached one at all
  for (int y = 0; y < fitted.rows; ++y)
    for (int x = 0; x < fitted.cols; ++x) {
      const cv::Vec3f f = fitted.at<cv::Vec3f>(y, x), b = before.at<cv::Vec3f>(y, x);
      moved += std::isnan(f[0]) != std::isnan(b[0]) || (!std::isnan(f[0]) && f != b);
    }
  EXPECT_GT(cache.last_update().normals_changed, 0u);
  EXPECT_LT(static_cast<double>(cache.last_update().normals_changed), 0.8 * moved);
  cv::Mat diff;
  cv::absdiff(cache.normals_world(), fitted, diff);
  EXPECT_LE(cv::norm(diff.reshape(1), cv::NORM_INF, fitted.reshape(1) == fitted.reshape(1)), 0.01);
  EXPECT_EQ(differing(cache.vsky(), sky_view_factor(placed, cache.normals_world(), cam, pose, vc)), 0);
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

// The maps a cache leaves after its first (full) update and after a partial
// one, computed with OpenCV's loops on `threads` threads.
std::vector<cv::Mat> maps_with_threads(int threads) {
  const auto cam = test::test_camera(160, 120, 80);
  const Pose pose = test::looking_north(1.6, 25);
  test::Scene scene;
  scene.wall = true;
  scene.wall_y = 6;
  scene.wall_h = 2;
  const cv::Mat depth = test::render_depth(scene, cam, pose);
  cv::Mat placed = depth.clone();
  placed(cv::Rect(70, 70, 14, 12)).setTo(3.2f);
  CacheConfig every_change;
  every_change.min_changed_fraction = 0;
  const int before = cv::getNumThreads();
  cv::setNumThreads(threads);
  StaticGeometryCache cache(cam, NormalConfig{}, VskyConfig{}, every_change);
  cache.update(depth, pose);
  std::vector<cv::Mat> maps{cache.normals_world(), cache.vsky()};
  cache.update(placed, pose);
  maps.push_back(cache.normals_world());
  maps.push_back(cache.vsky());
  cv::setNumThreads(before);
  return maps;
}

// The rows and grid nodes are split among OpenCV's threads; each value is
// computed by one of them from the same inputs, so the maps do not depend on
// how many there are (the first frame's full update runs on every core).
TEST(StaticGeometryCache, ParallelMapsAreThoseOfTheSerialComputation) {
  const std::vector<cv::Mat> serial = maps_with_threads(1), parallel = maps_with_threads(4);
  ASSERT_EQ(serial.size(), parallel.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    ASSERT_EQ(serial[i].size(), parallel[i].size());
    ASSERT_EQ(serial[i].type(), parallel[i].type());
    // Byte for byte, NaN included.
    EXPECT_EQ(std::memcmp(serial[i].data, parallel[i].data, serial[i].total() * serial[i].elemSize()), 0)
        << "map " << i;
  }
}

}  // namespace
}  // namespace probeless
