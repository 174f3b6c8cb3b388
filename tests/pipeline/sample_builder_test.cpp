#include "pipeline/sample_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;

namespace {

CameraIntrinsics camera() {
  CameraIntrinsics c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 40;
  c.cx = 31.5;
  c.cy = 23.5;
  c.baseline_m = 0.1;
  return c;
}

// A rough surface 3-8 m away whose normals lean every way (no physical
// scene: each pixel's gather differs from its neighbours').
struct RoughFrame {
  cv::Mat depth, normals, rgb;
  explicit RoughFrame(int seed) : depth(48, 64, CV_32F), normals(48, 64, CV_32FC3), rgb(48, 64, CV_32FC3) {
    cv::RNG rng(seed);
    rng.fill(depth, cv::RNG::UNIFORM, 3.0, 8.0);
    rng.fill(normals, cv::RNG::UNIFORM, -0.5, 0.5);
    normals += cv::Scalar(0, 0, 1);
    rng.fill(rgb, cv::RNG::UNIFORM, 0.0, 1.0);
  }
  GatherMaps maps(std::int64_t index) const {
    return make_gather_maps(index, TimePoint{}, 0.5, camera(), Pose{}, depth, normals, rgb);
  }
};

ShadowFrameResult observed_at(const std::vector<cv::Point>& pixels) {
  ShadowFrameResult r;
  for (const cv::Point& p : pixels) {
    ShadowObservation o;
    o.x = p.x;
    o.y = p.y;
    r.observations.push_back(o);
  }
  return r;
}

bool same(const cv::Vec3f& a, const cv::Vec3f& b) {
  for (int c = 0; c < 3; ++c)
    if (!(a[c] == b[c] || (std::isnan(a[c]) && std::isnan(b[c])))) return false;
  return true;
}

}  // namespace

// Image pixels 10-11 x 10-11 fall in map pixel (5, 5) at scale 0.5: one
// gather there serves all four, with the values of gathering the pixel
// itself, in the shadowed frame's maps and in the lit frame's.
TEST(BuildSamples, SamplesInOneMapPixelGetThatPixelsGather) {
  const RoughFrame now_frame(1), lit_frame(2);
  const GatherMaps now = now_frame.maps(1), lit = lit_frame.maps(0);
  const std::vector<cv::Point> pixels = {{10, 10}, {40, 30}, {11, 10}, {10, 11}, {11, 11}, {3, 44}};
  SampleBuilderConfig config;
  config.gather.directions = 16;
  const auto samples = build_samples(observed_at(pixels), now_frame.normals, now, &lit, config);
  ASSERT_EQ(samples.size(), pixels.size());
  const std::vector<cv::Point> map_px = {{5, 5}, {20, 15}, {1, 22}};
  const auto want_now =
      gather_hemisphere(map_px, now.depth, now.normals_world, now.linear_rgb, now.camera, now.pose,
                        config.gather, mean_upward_rgb(now.normals_world, now.linear_rgb));
  const auto want_lit =
      gather_hemisphere(map_px, lit.depth, lit.normals_world, lit.linear_rgb, lit.camera, lit.pose,
                        config.gather, mean_upward_rgb(lit.normals_world, lit.linear_rgb));
  const std::size_t which[] = {0, 1, 0, 0, 0, 2};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ShadowSample& s = samples[i];
    const std::size_t k = which[i];
    EXPECT_EQ(s.x, pixels[i].x);
    EXPECT_EQ(s.y, pixels[i].y);
    EXPECT_EQ(s.vsky_shadowed, want_now[k].vsky) << i;
    EXPECT_EQ(s.vsky_lit, want_lit[k].vsky) << i;
    EXPECT_EQ(s.sky_moment_shadowed, want_now[k].sky_moment) << i;
    EXPECT_EQ(s.sky_moment_lit, want_lit[k].sky_moment) << i;
    EXPECT_TRUE(same(s.indirect_shadowed, want_now[k].indirect)) << i;
    EXPECT_TRUE(same(s.indirect_lit, want_lit[k].indirect)) << i;
  }
  // The scene is rough enough that the three map pixels gather differently.
  EXPECT_NE(want_now[0].indirect[0], want_now[1].indirect[0]);
  EXPECT_NE(want_now[0].indirect[0], want_lit[0].indirect[0]);
}

// Without a lit frame the shadowed frame's values stand in for it.
TEST(BuildSamples, WithoutALitFrameTheShadowedValuesStandIn) {
  const RoughFrame f(3);
  const GatherMaps now = f.maps(0);
  const auto samples = build_samples(observed_at({{20, 20}, {21, 20}}), f.normals, now, nullptr, {});
  ASSERT_EQ(samples.size(), 2u);
  for (const ShadowSample& s : samples) {
    EXPECT_EQ(s.vsky_lit, s.vsky_shadowed);
    EXPECT_TRUE(same(s.indirect_lit, s.indirect_shadowed));
  }
  EXPECT_EQ(samples[0].vsky_shadowed, samples[1].vsky_shadowed);  // one map pixel
}
