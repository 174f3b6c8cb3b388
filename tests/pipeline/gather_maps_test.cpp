#include "pipeline/gather_maps.hpp"

#include "probeless/geometry.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>

using namespace probeless;

namespace {

CameraIntrinsics camera() {
  CameraIntrinsics c;
  c.width = 8;
  c.height = 6;
  c.fx = c.fy = 10;
  c.cx = 3.5;
  c.cy = 2.5;
  c.baseline_m = 0.1;
  return c;
}

GatherMaps maps(std::int64_t index, double t_s, double scale) {
  const cv::Mat depth(6, 8, CV_32F, cv::Scalar(5.0f));
  const cv::Mat normals(6, 8, CV_32FC3, cv::Scalar(0, 0, 1));
  const cv::Mat rgb(6, 8, CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  return make_gather_maps(index, TimePoint{} + std::chrono::milliseconds(static_cast<long long>(t_s * 1000)),
                          scale, camera(), Pose{}, depth, normals, rgb);
}

}  // namespace

TEST(GatherMaps, HalfResolutionScalesIntrinsicsAboutPixelCentres) {
  const GatherMaps m = maps(0, 0, 0.5);
  EXPECT_EQ(m.depth.size(), cv::Size(4, 3));
  EXPECT_DOUBLE_EQ(m.camera.fx, 5.0);
  // The optical centre (3.5, 2.5) is the centre of the full image; it stays the
  // centre of the half image: (1.5, 1.0).
  EXPECT_DOUBLE_EQ(m.camera.cx, 1.5);
  EXPECT_DOUBLE_EQ(m.camera.cy, 1.0);
  EXPECT_EQ(m.to_map(0, 0), cv::Point(0, 0));
  EXPECT_EQ(m.to_map(7, 5), cv::Point(3, 2));
  EXPECT_EQ(m.to_map(100, -4), cv::Point(3, 0));  // clamped inside
  EXPECT_NEAR(m.linear_rgb.at<cv::Vec3f>(1, 1)[2], 0.4f, 1e-6);
}

TEST(GatherHistory, FindsByIndexThenByTimeAndStaysBounded) {
  GatherHistory h(3, 0.1);
  for (int i = 0; i < 10; ++i) h.push(maps(i, i * 0.25, 1.0));
  EXPECT_EQ(h.size(), 3u);
  ASSERT_NE(h.find(8, TimePoint{}, 0.0), nullptr);
  EXPECT_EQ(h.find(8, TimePoint{}, 0.0)->index, 8);
  EXPECT_EQ(h.find(2, TimePoint{}, 0.1), nullptr);  // evicted, and no entry near t = 0
  const auto t = TimePoint{} + std::chrono::milliseconds(2260);
  ASSERT_NE(h.find(99, t, 0.05), nullptr);
  EXPECT_EQ(h.find(99, t, 0.05)->index, 9);
  h.push(maps(10, 2.30, 1.0));  // closer than the spacing to the last: not stored
  EXPECT_EQ(h.find(10, TimePoint{}, 0.0), nullptr);
}

TEST(GatherHistory, DropsEntriesOlderThanTheMaximumAgeBehindTheNewest) {
  GatherHistory h(8, 0.1, 0.76);
  for (int i = 0; i < 6; ++i) h.push(maps(i, i * 0.25, 1.0));  // t = 0 .. 1.25 s
  // Kept: t = 0.5 .. 1.25 s (at most 0.75 s behind the newest); dropped: 0 and
  // 0.25 s, which the capacity alone would keep.
  EXPECT_EQ(h.size(), 4u);
  EXPECT_EQ(h.find(1, TimePoint{}, 0.0), nullptr);
  ASSERT_NE(h.find(2, TimePoint{}, 0.0), nullptr);
  EXPECT_EQ(h.find(2, TimePoint{}, 0.0)->index, 2);
}

// From a pool: the same maps as without one, in buffers a held entry never shares.
TEST(GatherMaps, PooledMapsMatchFreshOnesAndAreNotShared) {
  cv::Mat depth(6, 8, CV_32F);
  cv::Mat normals(6, 8, CV_32FC3);
  cv::Mat rgb(6, 8, CV_32FC3);
  cv::randu(depth, 1.0f, 9.0f);
  cv::randu(normals, -1.0f, 1.0f);
  cv::randu(rgb, 0.0f, 1.0f);
  for (const double scale : {0.5, 1.0}) {
    MatPool pool(8);
    const GatherMaps fresh = make_gather_maps(0, TimePoint{}, scale, camera(), Pose{}, depth, normals, rgb);
    const GatherMaps held =
        make_gather_maps(0, TimePoint{}, scale, camera(), Pose{}, depth, normals, rgb, &pool);
    const GatherMaps next =
        make_gather_maps(1, TimePoint{}, scale, camera(), Pose{}, depth, normals, rgb, &pool);
    EXPECT_EQ(pool.size(), 6u);
    for (const GatherMaps* m : {&held, &next}) {
      EXPECT_EQ(cv::norm(m->depth, fresh.depth, cv::NORM_INF), 0.0);
      EXPECT_EQ(cv::norm(m->normals_world, fresh.normals_world, cv::NORM_INF), 0.0);
      EXPECT_EQ(cv::norm(m->linear_rgb, fresh.linear_rgb, cv::NORM_INF), 0.0);
    }
    EXPECT_NE(held.depth.data, next.depth.data);
    EXPECT_NE(held.linear_rgb.data, next.linear_rgb.data);
    EXPECT_NE(held.depth.data, depth.data);  // a copy even at full resolution: the frame's maps move on
  }
}

// The fill colour is the maps' mean upward colour, and follows the maps when
// they are given other buffers (a copy with its colours replaced).
// The depth and normals are sampled as cv::resize's INTER_NEAREST samples
// them, at the default scale and at others (NaN included, to the bit).
TEST(GatherMaps, DepthAndNormalsAreCvResizesNearestSamples) {
  for (const cv::Size full : {cv::Size(640, 480), cv::Size(97, 61)}) {
    cv::Mat depth(full, CV_32F), normals(full, CV_32FC3), rgb(full, CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
    cv::randu(depth, 1.0, 50.0);
    cv::randu(normals, -1.0, 1.0);
    depth.at<float>(full.height / 2, full.width / 2) = NAN;
    CameraIntrinsics c = camera();
    c.width = full.width;
    c.height = full.height;
    for (const double scale : {0.5, 0.3, 0.77}) {
      const GatherMaps m = make_gather_maps(0, TimePoint{}, scale, c, Pose{}, depth, normals, rgb);
      cv::Mat want_depth, want_normals;
      cv::resize(depth, want_depth, m.depth.size(), 0, 0, cv::INTER_NEAREST);
      cv::resize(normals, want_normals, m.normals_world.size(), 0, 0, cv::INTER_NEAREST);
      ASSERT_EQ(m.depth.type(), CV_32F);
      ASSERT_EQ(m.normals_world.type(), CV_32FC3);
      const std::size_t depth_bytes = want_depth.total() * want_depth.elemSize();
      const std::size_t normal_bytes = want_normals.total() * want_normals.elemSize();
      EXPECT_EQ(std::memcmp(m.depth.data, want_depth.data, depth_bytes), 0) << full << " scale " << scale;
      EXPECT_EQ(std::memcmp(m.normals_world.data, want_normals.data, normal_bytes), 0)
          << full << " scale " << scale;
    }
  }
}

TEST(GatherMaps, FillColourIsTheMeanUpwardColourOfTheMapsNow) {
  const GatherMaps m = maps(0, 0, 1.0);
  const cv::Vec3f fill = m.fill_rgb();
  EXPECT_NEAR(fill[1], 0.3f, 1e-6);
  EXPECT_EQ(m.fill_rgb(), mean_upward_rgb(m.normals_world, m.linear_rgb));
  GatherMaps other = m;
  other.linear_rgb = cv::Mat(m.linear_rgb.size(), CV_32FC3, cv::Scalar(0.5, 0.6, 0.7));
  EXPECT_NEAR(other.fill_rgb()[1], 0.6f, 1e-6);
  EXPECT_NEAR(m.fill_rgb()[1], 0.3f, 1e-6);
}
