#include "pipeline/static_scene_updates.hpp"

#include "../geometry/synthetic_scene.hpp"
#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

namespace probeless {
namespace {

VskyConfig small_vsky() {
  VskyConfig vc;
  vc.directions = 16;
  return vc;
}

struct ViewOfAWall {
  CameraIntrinsics camera = test::test_camera(160, 120, 80);
  Pose pose = test::looking_north(1.6, 25);
  StaticGeometryCache cache() const { return StaticGeometryCache(camera, {}, small_vsky()); }
};

// Frame t's static depth: a wall with a box growing in front of it, so every
// frame changes the cached maps.
std::vector<cv::Mat> growing_box(const ViewOfAWall& s, int frames) {
  test::Scene scene;
  scene.wall = true;
  scene.wall_y = 5;
  scene.wall_h = 2;
  const cv::Mat wall = test::render_depth(scene, s.camera, s.pose);
  std::vector<cv::Mat> out;
  for (int t = 0; t < frames; ++t) {
    cv::Mat d = wall.clone();
    d(cv::Rect(20 + 4 * t, 60, 20, 14)).setTo(2.0f + 0.5f * t);
    out.push_back(d);
  }
  return out;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const cv::Mat ca = a.isContinuous() ? a : a.clone(), cb = b.isContinuous() ? b : b.clone();
  return std::memcmp(ca.data, cb.data, ca.total() * ca.elemSize()) == 0;
}

// V_sky after a cache fed the given frames' depths one after another.
std::vector<cv::Mat> vsky_after(const ViewOfAWall& s, const std::vector<cv::Mat>& depths,
                                const std::vector<int>& fed) {
  StaticGeometryCache cache = s.cache();
  std::vector<cv::Mat> out;
  for (int t : fed) {
    cache.update(depths[static_cast<std::size_t>(t)], s.pose);
    out.push_back(cache.vsky().clone());
  }
  return out;
}

TEST(StaticSceneUpdates, AFrameReportsTheUpdateStartedLagFramesBeforeIt) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 8);
  // lag 2: frame 0 at once; updates start at frames 1, 3, 5, 7 and are
  // joined two frames later.
  const std::vector<cv::Mat> ref = vsky_after(s, depths, {0, 1, 3, 5});
  const std::vector<int> expected_from = {0, 0, 0, 1, 1, 2, 2, 3};  // index into ref
  StaticSceneUpdates updates(s.cache(), 2);
  for (int t = 0; t < 8; ++t) {
    const StaticSceneMaps& maps = updates.frame(depths[static_cast<std::size_t>(t)], s.pose);
    ASSERT_TRUE(maps.valid()) << "frame " << t;
    EXPECT_TRUE(same_bytes(maps.vsky, ref[static_cast<std::size_t>(expected_from[t])])) << "frame " << t;
  }
  // The frames' maps did change along the way (the test can tell them apart).
  EXPECT_FALSE(same_bytes(ref[0], ref[3]));
}

TEST(StaticSceneUpdates, ReportsTheSameMapsHoweverLongAnUpdateTakes) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 7);
  std::vector<cv::Mat> quick, slow;
  {
    StaticSceneUpdates updates(s.cache(), 2);
    for (const cv::Mat& d : depths) quick.push_back(updates.frame(d, s.pose).vsky);
  }
  {
    // Frames that take their time: every update is done a frame before it is
    // joined, and still is not reported before then.
    StaticSceneUpdates updates(s.cache(), 2);
    for (const cv::Mat& d : depths) {
      slow.push_back(updates.frame(d, s.pose).vsky);
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  }
  ASSERT_EQ(quick.size(), slow.size());
  for (std::size_t t = 0; t < quick.size(); ++t) EXPECT_TRUE(same_bytes(quick[t], slow[t])) << "frame " << t;
}

TEST(StaticSceneUpdates, TheCallerMayChangeTheDepthOnceTheFrameReturns) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 4);
  const std::vector<cv::Mat> ref = vsky_after(s, depths, {0, 1});
  StaticSceneUpdates updates(s.cache(), 2);
  cv::Mat reused;  // one buffer for every frame, as the static depth model keeps it
  for (int t = 0; t < 4; ++t) {
    depths[static_cast<std::size_t>(t)].copyTo(reused);
    const cv::Mat vsky = updates.frame(reused, s.pose).vsky;
    reused.setTo(0.5f);  // overwritten while the update may still run
    EXPECT_TRUE(same_bytes(vsky, ref[t < 3 ? 0 : 1])) << "frame " << t;
  }
}

TEST(StaticSceneUpdates, AfterAResetTheNextFrameHasItsOwnMapsAtOnce) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 4);
  StaticSceneUpdates updates(s.cache(), 2);
  updates.frame(depths[0], s.pose);
  updates.frame(depths[1], s.pose);  // starts an update, still in flight
  updates.reset();
  EXPECT_FALSE(updates.maps().valid());
  const cv::Mat after = updates.frame(depths[3], s.pose).vsky;
  EXPECT_TRUE(same_bytes(after, vsky_after(s, depths, {0, 1, 3}).back()));
  // A new cache forgets what the old one saw: frame 3's maps from scratch.
  updates.reset(s.cache());
  EXPECT_TRUE(same_bytes(updates.frame(depths[3], s.pose).vsky, vsky_after(s, depths, {3}).back()));
}

TEST(StaticSceneUpdates, AnUpdateThatFailsReachesTheFrameThatJoinsIt) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 2);
  StaticSceneUpdates updates(s.cache(), 2);
  const cv::Mat wrong(depths[0].size(), CV_64FC1, cv::Scalar(3.0));
  EXPECT_THROW(updates.frame(wrong, s.pose), InputError);  // the first frame runs it at once
  updates.frame(depths[0], s.pose);
  updates.frame(wrong, s.pose);                                // started here...
  EXPECT_NO_THROW(updates.frame(depths[1], s.pose));           // ...not joined yet...
  EXPECT_THROW(updates.frame(depths[1], s.pose), InputError);  // ...and refused when joined
  EXPECT_TRUE(updates.maps().valid());                         // the maps before it stay
  EXPECT_NO_THROW(updates.frame(depths[1], s.pose));
}

TimePoint at_seconds(double s) {
  return TimePoint{} + std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

TEST(StaticSceneUpdates, UpdatesStartNoOftenerThanTheMinimumInterval) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 11);
  // Frames 0.25 s apart, updates at least 1 s apart: frame 0 at once, then
  // updates start at frames 4 and 8 (not 1, 3, 5, ...) and are joined two
  // frames later.
  const std::vector<cv::Mat> ref = vsky_after(s, depths, {0, 4, 8});
  const std::vector<int> expected_from = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2};
  StaticSceneUpdates updates(s.cache(), 2, 1.0);
  for (int t = 0; t < 11; ++t) {
    const StaticSceneMaps& maps =
        updates.frame(depths[static_cast<std::size_t>(t)], s.pose, at_seconds(0.25 * t));
    EXPECT_TRUE(same_bytes(maps.vsky, ref[static_cast<std::size_t>(expected_from[t])])) << "frame " << t;
  }
  EXPECT_FALSE(same_bytes(ref[1], ref[2]));
}

TEST(StaticSceneUpdates, AnUpdateIsJoinedOnceTheJoinDelayOfFrameTimeHasPassed) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 12);
  // Frames 0.25 s apart, updates at least 1 s apart and joined 0.75 s after
  // they start: frame 0 at once, then updates start at frames 4 and 8 and are
  // joined at frames 7 and 11 (three frames later, not two).
  const std::vector<cv::Mat> ref = vsky_after(s, depths, {0, 4, 8});
  const std::vector<int> expected_from = {0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2};
  StaticSceneUpdates updates(s.cache(), 2, 1.0, 0.75);
  for (int t = 0; t < 12; ++t) {
    const StaticSceneMaps& maps =
        updates.frame(depths[static_cast<std::size_t>(t)], s.pose, at_seconds(0.25 * t));
    EXPECT_TRUE(same_bytes(maps.vsky, ref[static_cast<std::size_t>(expected_from[t])])) << "frame " << t;
  }
  EXPECT_FALSE(same_bytes(ref[1], ref[2]));
}

TEST(StaticSceneUpdates, AShortJoinDelayStillWaitsTheLagInFrames) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 5);
  // Joined 0.1 s after the start, but not before two frames: frame 1 starts
  // an update, frame 3 (not frame 2) reports it.
  const std::vector<cv::Mat> ref = vsky_after(s, depths, {0, 1});
  const std::vector<int> expected_from = {0, 0, 0, 1, 1};
  StaticSceneUpdates updates(s.cache(), 2, 0.0, 0.1);
  for (int t = 0; t < 5; ++t) {
    const StaticSceneMaps& maps =
        updates.frame(depths[static_cast<std::size_t>(t)], s.pose, at_seconds(0.25 * t));
    EXPECT_TRUE(same_bytes(maps.vsky, ref[static_cast<std::size_t>(expected_from[t])])) << "frame " << t;
  }
}

TEST(StaticSceneUpdates, TimeRunningBackwardsStartsAnUpdate) {
  const ViewOfAWall s;
  const std::vector<cv::Mat> depths = growing_box(s, 4);
  StaticSceneUpdates updates(s.cache(), 1, 10.0);
  updates.frame(depths[0], s.pose, at_seconds(100));
  updates.frame(depths[1], s.pose, at_seconds(101));  // within the interval: nothing starts
  updates.frame(depths[2], s.pose, at_seconds(5));    // earlier than the last start: starts
  const cv::Mat joined = updates.frame(depths[3], s.pose, at_seconds(5.25)).vsky;
  EXPECT_TRUE(same_bytes(joined, vsky_after(s, depths, {0, 2}).back()));
}

TEST(StaticSceneUpdates, ALagBelowOneFrameOrANegativeIntervalOrDelayIsRefused) {
  const ViewOfAWall s;
  EXPECT_THROW(StaticSceneUpdates(s.cache(), 0), std::invalid_argument);
  EXPECT_THROW(StaticSceneUpdates(s.cache(), 2, -1.0), std::invalid_argument);
  EXPECT_THROW(StaticSceneUpdates(s.cache(), 2, NAN), std::invalid_argument);
  EXPECT_THROW(StaticSceneUpdates(s.cache(), 2, 1.0, -0.5), std::invalid_argument);
  StaticSceneUpdates updates(s.cache(), 2);
  EXPECT_THROW(updates.set_join_after_s(INFINITY), std::invalid_argument);
}

}  // namespace
}  // namespace probeless
