#include "pipeline/sample_builder.hpp"

#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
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

namespace {

// Maps of a 100 x 60 view at 10 m, fx = 100 (one pixel is 0.1 m at 10 m).
GatherMaps flat_maps(float depth_m) {
  GatherMaps m;
  m.camera.width = 100;
  m.camera.height = 60;
  m.camera.fx = m.camera.fy = 100;
  m.camera.cx = 50;
  m.camera.cy = 30;
  m.depth = cv::Mat(60, 100, CV_32F, cv::Scalar(depth_m));
  m.normals_world = cv::Mat(60, 100, CV_32FC3, cv::Scalar(0, 0, 1));
  m.linear_rgb = cv::Mat(60, 100, CV_32FC3, cv::Scalar(0.2, 0.2, 0.2));
  return m;
}

struct MovedObject {
  GatherMaps lit = flat_maps(10), now = flat_maps(10);
  cv::Mat moving = cv::Mat(60, 100, CV_8U, cv::Scalar(0));
  MovedObject() {
    // Now: a body 8 px wide (0.4 m at 5 m) at columns 40..47; in the lit
    // frame it stood at columns 70..77, which the depth change marks too.
    now.depth(cv::Rect(40, 10, 8, 40)).setTo(5.0f);
    lit.depth(cv::Rect(70, 10, 8, 40)).setTo(5.0f);
    moving(cv::Rect(40, 10, 8, 40)).setTo(255);
    moving(cv::Rect(70, 10, 8, 40)).setTo(255);
  }
};

TEST(SampleBuilder, TheMovingObjectIsARoundBodyWhereItIsNow) {
  const MovedObject o;
  const cv::Mat e = moving_object_extent(o.moving, o.now, &o.lit, 0, 0.03f);
  ASSERT_EQ(e.type(), CV_32F);
  ASSERT_EQ(e.size(), o.now.depth.size());
  // Half-width r = 0.2 m; the pixel centred 0.025 m off the middle is
  // 2 sqrt(r^2 - x^2) deep, the outermost (0.175 m off) much less.
  EXPECT_NEAR(e.at<float>(20, 43), 2 * std::sqrt(0.04 - 0.025 * 0.025), 1e-4);
  EXPECT_NEAR(e.at<float>(20, 40), 2 * std::sqrt(0.04 - 0.175 * 0.175), 1e-4);
  EXPECT_LT(e.at<float>(20, 40), e.at<float>(20, 43));
  EXPECT_EQ(e.at<float>(20, 73), 0.0f) << "where the object was, the depth is the background's";
  EXPECT_EQ(e.at<float>(5, 43), 0.0f);
  EXPECT_EQ(e.at<float>(20, 30), 0.0f);
}

TEST(SampleBuilder, TheObjectIsWhatIsNearerThanTheToleranceSays) {
  MovedObject o;
  // The body 2 % nearer than the lit frame's background: within a 3 %
  // tolerance it is background, beyond a 1 % one it is the object.
  o.now.depth(cv::Rect(40, 10, 8, 40)).setTo(9.8f);
  EXPECT_EQ(cv::countNonZero(moving_object_extent(o.moving, o.now, &o.lit, 0, 0.03f)), 0);
  const cv::Mat e = moving_object_extent(o.moving, o.now, &o.lit, 0, 0.01f);
  EXPECT_GT(e.at<float>(20, 43), 0.0f);
  EXPECT_EQ(e.at<float>(20, 73), 0.0f);
}

TEST(SampleBuilder, AMovingMaskOfAnotherTypeIsAnError) {
  const MovedObject o;
  cv::Mat wrong;
  o.moving.convertTo(wrong, CV_32F);
  EXPECT_THROW(moving_object_extent(wrong, o.now, &o.lit, 0, 0.03f), InputError);
}

TEST(SampleBuilder, TheStereoSpillIsLeftOutOfTheMovingObject) {
  const MovedObject o;
  // 2 px at each end: the run 42..45 remains, 0.2 m wide.
  const cv::Mat e = moving_object_extent(o.moving, o.now, &o.lit, 2, 0.03f);
  EXPECT_EQ(e.at<float>(20, 41), 0.0f);
  EXPECT_EQ(e.at<float>(20, 46), 0.0f);
  EXPECT_NEAR(e.at<float>(20, 43), 2 * std::sqrt(0.01 - 0.025 * 0.025), 1e-4);
  // A run no wider than the spill on both sides is dropped.
  const cv::Mat thin = moving_object_extent(o.moving, o.now, &o.lit, 4, 0.03f);
  EXPECT_EQ(cv::countNonZero(thin), 0);
  // Maps at half the full resolution: the spill is half as many map pixels.
  MovedObject half;
  half.now.scale = 0.5;
  const cv::Mat h = moving_object_extent(half.moving, half.now, &half.lit, 4, 0.03f);
  EXPECT_EQ(h.at<float>(20, 41), 0.0f);
  EXPECT_GT(h.at<float>(20, 42), 0.0f);
}

// Into kept buffers: the same extent, in the same memory from call to call,
// and a buffer of another size or with old values is made right.
TEST(SampleBuilder, TheExtentIntoKeptBuffersIsTheSame) {
  const MovedObject o;
  const cv::Mat fresh = moving_object_extent(o.moving, o.now, &o.lit, 2, 0.03f);
  cv::Mat out(7, 3, CV_32F, cv::Scalar(5)), mask;
  moving_object_extent(o.moving, o.now, &o.lit, 2, 0.03f, out, mask);
  ASSERT_EQ(out.size(), fresh.size());
  EXPECT_EQ(cv::norm(out, fresh, cv::NORM_INF), 0.0);
  const uchar* kept = out.data;
  out.setTo(7);  // the last frame's values go
  const cv::Mat& again = moving_object_extent(o.moving, o.now, &o.lit, 2, 0.03f, out, mask);
  EXPECT_EQ(&again, &out);
  EXPECT_EQ(out.data, kept);
  EXPECT_EQ(cv::norm(out, fresh, cv::NORM_INF), 0.0);
  moving_object_extent(cv::Mat(), o.now, &o.lit, 2, 0.03f, out, mask);
  EXPECT_EQ(cv::countNonZero(out), 0) << "no moving mask: no object";
}

TEST(SampleBuilder, SamplesCarryTheSkyTheMovingObjectHides) {
  MovedObject o;
  // A ground plane seen from 1.6 m, looking down: the maps of a real view.
  CameraIntrinsics cam = o.now.camera;
  cam.width = 100;
  cam.height = 60;
  Pose pose;
  pose.R_world_from_camera = cv::Matx33d(1, 0, 0, 0, 0, 1, 0, -1, 0);  // camera z = north, y = down
  o.now.pose = o.lit.pose = pose;
  ShadowFrameResult shadows;
  shadows.compared = true;
  ShadowObservation obs;
  obs.x = 44, obs.y = 52;  // below the body, on the background
  obs.lit = {0.5f, 0.5f, 0.5f};
  obs.shadow = {0.2f, 0.2f, 0.2f};
  shadows.observations.push_back(obs);
  o.now.normals_world.setTo(cv::Scalar(0, -1, 0));  // facing the camera, for rays that see the body
  o.lit.normals_world.setTo(cv::Scalar(0, -1, 0));
  SampleBuilderConfig cfg;
  cfg.gather.directions = 256;
  cfg.gather.steps = 96;
  cfg.moving_spill_px = 0;
  auto without = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg);
  ASSERT_EQ(without.size(), 1u);
  EXPECT_TRUE(std::isnan(without[0].hidden_sky)) << "no moving mask, no gathered hidden sky";
  // Only the place the object left is marked: it hides nothing now.
  shadows.moving = o.moving.clone();
  shadows.moving(cv::Rect(40, 10, 8, 40)).setTo(0);
  auto left = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].hidden_sky, 0.0f);
  shadows.moving = o.moving;
  auto with = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_GT(with[0].hidden_sky, 0.0f);
  EXPECT_LE(with[0].hidden_sky, with[0].vsky_lit - with[0].vsky_shadowed + 1e-6f)
      << "the round body hides no more than its outline as a wall";
  EXPECT_EQ(with[0].vsky_shadowed, without[0].vsky_shadowed) << "V_sky is the gather's, with or without";
}

// The shadowed pixel's gather meets the body's side away from the sun: the
// body's light in G is its image's times its unsunlit fraction, and nothing
// changes without a moving object or a sun.
TEST(SampleBuilder, TheShadowGathersTheMovingObjectsUnsunlitSide) {
  MovedObject o;
  Pose pose;
  pose.R_world_from_camera = cv::Matx33d(1, 0, 0, 0, 0, 1, 0, -1, 0);  // camera z = north, y = down
  o.now.pose = o.lit.pose = pose;
  o.now.normals_world.setTo(cv::Scalar(0, -1, 0));  // every surface faces the camera (south)
  o.lit.normals_world.setTo(cv::Scalar(0, -1, 0));
  // A patch of up-facing ground gives the fill of the directions that leave the view.
  o.now.normals_world(cv::Rect(90, 0, 10, 5)).setTo(cv::Scalar(0, 0, 1));
  o.lit.normals_world(cv::Rect(90, 0, 10, 5)).setTo(cv::Scalar(0, 0, 1));
  const cv::Rect body(40, 10, 8, 40);
  o.now.linear_rgb(body).setTo(cv::Scalar(0.6, 0.5, 0.4));
  ShadowFrameResult shadows;
  shadows.compared = true;
  ShadowObservation obs;
  obs.x = 44, obs.y = 52;
  obs.lit = {0.5f, 0.5f, 0.5f};
  obs.shadow = {0.2f, 0.2f, 0.2f};
  shadows.observations.push_back(obs);
  SampleBuilderConfig cfg;
  cfg.gather.directions = 128;
  cfg.moving_spill_px = 0;
  cfg.occluder_unsunlit = true;
  OccluderLight light;
  light.active = true;
  light.sun_enu = cv::Vec3d(0, -std::cos(0.5), std::sin(0.5));  // in the south, behind the camera
  light.k = {8, 5, 2};
  light.ground_albedo = {0.3, 0.3, 0.3};

  const auto without_object = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg, light);
  const auto image = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg);
  ASSERT_EQ(without_object.size(), 1u);
  EXPECT_TRUE(same(without_object[0].indirect_shadowed, image[0].indirect_shadowed))
      << "no moving mask: the image's radiance";
  shadows.moving = o.moving;
  const auto seen = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg);
  const auto unsunlit = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg, light);
  MovedObject black_body = o;
  black_body.now.linear_rgb = o.now.linear_rgb.clone();
  black_body.now.linear_rgb(body).setTo(cv::Scalar(0, 0, 0));
  const auto black = build_samples(shadows, o.now.normals_world, black_body.now, &o.lit, cfg);
  ASSERT_EQ(unsunlit.size(), 1u);
  const double ns = light.sun_enu.dot(cv::Vec3d(0, -1, 0));
  for (int c = 0; c < 3; ++c) {
    const double k = light.k[static_cast<std::size_t>(c)];
    const double shaded = 0.5 + 0.3 * (1 + k * light.sun_enu[2]) * 0.5;  // V + b of a vertical surface
    const double f = shaded / (shaded + k * ns);
    const double body_seen = seen[0].indirect_shadowed[c] - black[0].indirect_shadowed[c];
    const double body_sent = unsunlit[0].indirect_shadowed[c] - black[0].indirect_shadowed[c];
    ASSERT_GT(body_seen, 1e-3) << "the body is in the gather, channel " << c;
    EXPECT_NEAR(body_sent, f * body_seen, 1e-5) << "channel " << c;
    EXPECT_EQ(unsunlit[0].indirect_lit[c], seen[0].indirect_lit[c]) << "the lit frame is the image's";
  }
  EXPECT_EQ(unsunlit[0].vsky_shadowed, seen[0].vsky_shadowed);
  // The spill left out of the hidden sky (2 px at each end of a row) is
  // still the object's radiance.
  cfg.moving_spill_px = 2;
  const auto spilled = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg, light);
  EXPECT_TRUE(same(spilled[0].indirect_shadowed, unsunlit[0].indirect_shadowed));
  // Kept buffers (the pipeline's, from frame to frame) give the same samples
  // in every call, after a call with other maps in them.
  SampleScratch scratch;
  build_samples(shadows, o.now.normals_world, black_body.now, &o.lit, cfg, light, &scratch);
  for (int call = 0; call < 2; ++call) {
    const auto kept = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg, light, &scratch);
    ASSERT_EQ(kept.size(), 1u);
    EXPECT_TRUE(same(kept[0].indirect_shadowed, spilled[0].indirect_shadowed)) << "call " << call;
    EXPECT_EQ(kept[0].hidden_sky, spilled[0].hidden_sky) << "call " << call;
  }
  cfg.occluder_unsunlit = false;  // the default
  const auto off = build_samples(shadows, o.now.normals_world, o.now, &o.lit, cfg, light);
  EXPECT_TRUE(same(off[0].indirect_shadowed, seen[0].indirect_shadowed));
}

}  // namespace
}  // namespace probeless
