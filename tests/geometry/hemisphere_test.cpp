#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace probeless {
namespace {

struct Rendered {
  CameraIntrinsics cam = test::test_camera(320, 240, 100);  // wide view, 116 deg across
  Pose pose = test::looking_north(1.6, 25);
  cv::Mat depth, normals;
  explicit Rendered(const test::Scene& s) {
    depth = test::render_depth(s, cam, pose);
    normals = estimate_normals(depth, cam, pose);
  }
};

// Ground with a wall across it at y = wall_y (m), wall_h high (m; the
// default: taller than any ray climbs).
test::Scene wall_at(double wall_y, double wall_h = test::Scene{}.wall_h) {
  test::Scene s;
  s.wall = true;
  s.wall_y = wall_y;
  s.wall_h = wall_h;
  return s;
}

VskyConfig fine() {
  VskyConfig c;
  c.directions = 256;
  c.steps = 48;
  return c;
}

TEST(Hemisphere, OpenGroundSeesTheWholeSky) {
  Rendered r({});
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  const cv::Point p = test::project({0.3, 4, 0}, r.cam, r.pose);
  const auto s = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].vsky, 1.0, 1e-5);
  EXPECT_NEAR(s[0].sky_moment, 2.0 / 3.0, 1e-4);
  EXPECT_NEAR(s[0].hit_fraction, 0.0, 1e-6);
  EXPECT_NEAR(s[0].indirect[0], 0.0, 1e-6);
  const cv::Mat dense = sky_view_factor(r.depth, r.normals, r.cam, r.pose);
  EXPECT_NEAR(dense.at<float>(p), 1.0, 1e-5);
}

TEST(Hemisphere, OpenVerticalWallSeesHalfTheSkyAndTheGround) {
  Rendered r(wall_at(6));
  const cv::Vec3f P(0.2f, 0.3f, 0.4f);
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(P[0], P[1], P[2]));
  const cv::Point p = test::project({0, 6, 1.5}, r.cam, r.pose);
  ASSERT_NEAR(r.normals.at<cv::Vec3f>(p)[1], -1.0, 1e-2);  // faces the camera (south)
  r.normals.at<cv::Vec3f>(p) = cv::Vec3f(0, -1, 0);        // exact, to test the integration alone
  const auto s = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine())[0];
  EXPECT_NEAR(s.vsky, 0.5, 1e-3);
  EXPECT_NEAR(s.sky_moment, 2.0 / (3.0 * std::numbers::pi), 1e-3);
  // Below the horizon: seen ground or, out of view, the seen ground's colour.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.indirect[c], std::numbers::pi * P[c] / 2, 0.01 * P[c]);
  EXPECT_GT(s.hit_fraction, 0.05);
  EXPECT_LE(s.hit_fraction, 0.5 + 1e-6);
}

// Horizontal point at distance a from a long wall of height h:
// V = 1 - (1 - a / sqrt(a^2 + h^2)) / 2 (the wall hides the band from its top
// down to the horizon); at the foot (a = 0) V = 0.5.
TEST(Hemisphere, GroundInFrontOfAWallMatchesTheAnalyticValue) {
  Rendered r(wall_at(4, 2));
  r.normals.setTo(cv::Scalar(0, 0, 1));  // exact ground normals: this tests the integration alone
  for (double a : {0.05, 0.5, 1.5}) {
    const cv::Point p = test::project({0, 4 - a, 0}, r.cam, r.pose);
    const double expected = 1 - (1 - a / std::hypot(a, 2.0)) / 2;
    const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar::all(0.5));
    const auto s = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine())[0];
    EXPECT_NEAR(s.vsky, expected, 0.04) << "a = " << a;
    EXPECT_LT(s.sky_moment, 2.0 / 3.0);
    EXPECT_GT(s.hit_fraction, 0.8 * (1 - expected));  // the hidden sky is the seen wall
  }
}

TEST(Hemisphere, AMovingObjectInTheCurrentDepthHidesSky) {
  Rendered r({});
  const cv::Point p = test::project({0, 4, 0}, r.cam, r.pose);
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar::all(0.5));
  const float open = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose)[0].vsky;
  // A 1.8 m tall slab 0.4 m behind the point (further from the camera), as the
  // current frame sees it; the normals are the static ones.
  test::Scene with_wall;
  with_wall.wall = true;
  with_wall.wall_y = 4.4;
  with_wall.wall_h = 1.8;
  const cv::Mat current = test::render_depth(with_wall, r.cam, r.pose);
  const float hidden = gather_hemisphere({p}, current, r.normals, rgb, r.cam, r.pose)[0].vsky;
  EXPECT_NEAR(open, 1.0, 1e-5);
  EXPECT_LT(hidden, 0.8);
}

TEST(Hemisphere, InvalidPixelsAndFramesGiveNaNMarks) {
  Rendered r({});
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar::all(0.5));
  cv::Mat depth = r.depth.clone();
  depth.at<float>(200, 100) = NAN;
  const auto s = gather_hemisphere({{100, 200}, {-1, 5}, {5, 100000}}, depth, r.normals, rgb, r.cam, r.pose);
  for (const auto& h : s) {
    EXPECT_TRUE(std::isnan(h.vsky));
    EXPECT_TRUE(std::isnan(h.indirect[0]));
  }
  const cv::Mat none(r.depth.size(), CV_32F, cv::Scalar(NAN));
  const cv::Mat nn(r.depth.size(), CV_32FC3, cv::Scalar::all(NAN));
  const cv::Mat dense = sky_view_factor(none, nn, r.cam, r.pose);
  EXPECT_EQ(cv::countNonZero(dense == dense), 0);
  // NaN colours where rays land: G stays finite (the fill is used).
  cv::Mat bad_rgb = rgb.clone();
  bad_rgb(cv::Rect(0, 0, 320, 100)).setTo(cv::Scalar::all(NAN));
  const auto g = gather_hemisphere({{160, 200}}, r.depth, r.normals, bad_rgb, r.cam, r.pose)[0];
  EXPECT_TRUE(std::isfinite(g.indirect[0]));
  VskyConfig bad;
  bad.directions = 0;
  EXPECT_THROW(sky_view_factor(r.depth, r.normals, r.cam, r.pose, bad), InputError);
  EXPECT_THROW(sky_view_factor(r.depth, cv::Mat(), r.cam, r.pose), InputError);
}

// The coarse-grid dense V_sky (edge-aware upsampling) against marching every
// pixel: the same values on smooth surfaces, no blending across the crease.
TEST(Hemisphere, StridedDenseVskyMatchesEveryPixelMarching) {
  Rendered r(wall_at(5, 2));
  VskyConfig every, strided;
  every.dense_stride = 1;
  strided.dense_stride = 4;
  const cv::Mat a = sky_view_factor(r.depth, r.normals, r.cam, r.pose, every);
  const cv::Mat b = sky_view_factor(r.depth, r.normals, r.cam, r.pose, strided);
  EXPECT_EQ(cv::countNonZero(a == a), cv::countNonZero(b == b));  // same NaN marks
  const double mae = vsky_mae(b, a);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const double worst = cv::norm(diff, cv::NORM_INF, (a == a) & (b == b));
  std::printf("strided dense V_sky vs every pixel: MAE %.4f, max %.3f\n", mae, worst);
  EXPECT_LT(mae, 0.01);
  EXPECT_LT(worst, 0.2);
  // Grid nodes are marched exactly.
  EXPECT_FLOAT_EQ(b.at<float>(200, 160), a.at<float>(200, 160));
  VskyConfig bad;
  bad.dense_stride = 0;
  EXPECT_THROW(sky_view_factor(r.depth, r.normals, r.cam, r.pose, bad), InputError);
}

TEST(Hemisphere, TheOccluderMapCountsTheSkyItsPixelsHide) {
  Rendered r(wall_at(6, 2));
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  const cv::Point p = test::project({0, 4, 0}, r.cam, r.pose);  // ground 2 m before the wall
  const HemisphereSample plain = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine())[0];
  EXPECT_TRUE(std::isnan(plain.occluder_sky)) << "no occluder map, no occluder share";
  ASSERT_LT(plain.vsky, 0.95f) << "the wall hides sky";
  // The wall's pixels marked, deep enough: every hidden sky direction is the wall's.
  cv::Mat wall(r.depth.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < r.depth.rows; ++y)
    for (int x = 0; x < r.depth.cols; ++x)
      if (r.normals.at<cv::Vec3f>(y, x)[2] < 0.5f) wall.at<float>(y, x) = 10.0f;
  const HemisphereSample marked =
      gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine(), std::nullopt, wall)[0];
  EXPECT_EQ(marked.vsky, plain.vsky) << "V_sky does not depend on the occluder map";
  EXPECT_NEAR(marked.occluder_sky, 1.0 - plain.vsky, 1e-5);
  const cv::Mat none(r.depth.size(), CV_32F, cv::Scalar(0));
  EXPECT_EQ(gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine(), std::nullopt, none)[0]
                .occluder_sky,
            0.0f);
  EXPECT_THROW(gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine(), std::nullopt,
                                 cv::Mat(3, 3, CV_32F, cv::Scalar(1))),
               InputError);
}

TEST(Hemisphere, AGivenFillColourIsUsedForUnseenGround) {
  Rendered r(wall_at(6));
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  const cv::Point p = test::project({0, 6, 1.5}, r.cam, r.pose);
  r.normals.at<cv::Vec3f>(p) = cv::Vec3f(0, -1, 0);
  const auto own = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine())[0];
  const auto same = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine(),
                                      mean_upward_rgb(r.normals, rgb))[0];
  const auto bright =
      gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine(), cv::Vec3f(1, 1, 1))[0];
  EXPECT_FLOAT_EQ(own.indirect[0], same.indirect[0]);
  EXPECT_GT(bright.indirect[0], own.indirect[0] + 0.01);  // some ground rays leave the view
  EXPECT_FLOAT_EQ(bright.vsky, own.vsky);
  const auto none =
      gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, fine(), cv::Vec3f(NAN, NAN, NAN))[0];
  EXPECT_TRUE(std::isnan(none.indirect[0]));  // explicit invalid mark, V still finite
  EXPECT_TRUE(std::isfinite(none.vsky));
}

TEST(Hemisphere, MeanUpwardRgbUsesOnlyUpFacingPixels) {
  Rendered r({});
  cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.1, 0.2, 0.3));
  const cv::Vec3f m = mean_upward_rgb(r.normals, rgb);
  EXPECT_NEAR(m[1], 0.2, 1e-5);
  const cv::Mat down(r.depth.size(), CV_32FC3, cv::Scalar(0, 0, -1));
  EXPECT_TRUE(std::isnan(mean_upward_rgb(down, rgb)[0]));
}

}  // namespace
}  // namespace probeless

namespace probeless {
namespace {

// Depth with stereo-like noise: Gaussian of relative sigma in 1/Z (a fixed
// disparity error), so sigma_Z grows as Z^2. Seeded, so every run is the same.
cv::Mat with_stereo_noise(const cv::Mat& depth, double sigma) {
  cv::Mat noisy = depth.clone();
  cv::RNG rng(3);
  for (int y = 0; y < noisy.rows; ++y)
    for (int x = 0; x < noisy.cols; ++x) {
      float& z = noisy.at<float>(y, x);
      if (std::isfinite(z)) z = 1.0f / (1.0f / z * (1.0f + static_cast<float>(rng.gaussian(sigma))));
    }
  return noisy;
}

TEST(Hemisphere, ANoiseScaledMarginKeepsNoisyGroundFromHidingItsOwnSky) {
  // Open ground whose depth carries stereo-like noise (Gaussian in 1/Z, so
  // sigma_Z grows as Z^2): grazing rays "hit" the noise with the relative
  // margin alone; a margin of 3 sigma of the measured noise gives most of the
  // sky back. Normals from the noise-free depth isolate the margin's effect.
  Rendered r({});
  const cv::Mat noisy = with_stereo_noise(r.depth, 0.02);
  std::vector<cv::Point> px;
  for (double x = -1.0; x <= 1.0; x += 0.5)
    for (double y = 4; y <= 8; y += 1) px.push_back(test::project({x, y, 0}, r.cam, r.pose));
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  VskyConfig c;
  c.steps = 48;
  auto mean_v = [&](const cv::Mat& depth, float sigmas) {
    c.noise_sigmas = sigmas;
    double sum = 0;
    for (const auto& s : gather_hemisphere(px, depth, r.normals, rgb, r.cam, r.pose, c)) sum += s.vsky;
    return sum / static_cast<double>(px.size());
  };
  const double relative = mean_v(noisy, 0), scaled = mean_v(noisy, 3);
  EXPECT_LT(relative, 0.95);  // about 0.91
  EXPECT_GT(scaled, relative + 0.05);
  EXPECT_NEAR(mean_v(r.depth, 3), 1.0, 1e-5);  // no noise, no change
}

// No ray from level ground meets ground above its horizon: the "hits" on
// noisy open ground's own depth are the backs of the ground, and with the
// front-face rule they bring no light (G = 0). V_sky keeps them unless
// sky_front_faces_only, which gives open ground its whole sky back.
TEST(Hemisphere, NoisyGroundGathersNoLightFromTheBackOfItsOwnSurface) {
  Rendered r({});
  const cv::Mat noisy = with_stereo_noise(r.depth, 0.02);
  r.normals.setTo(cv::Scalar(0, 0, 1));  // level ground, as the gravity prior makes it
  std::vector<cv::Point> px;
  for (double x = -1.0; x <= 1.0; x += 0.5)
    for (double y = 4; y <= 8; y += 1) px.push_back(test::project({x, y, 0}, r.cam, r.pose));
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  VskyConfig c;
  c.steps = 48;
  auto mean_of = [&](auto field) {
    double sum = 0;
    for (const auto& s : gather_hemisphere(px, noisy, r.normals, rgb, r.cam, r.pose, c)) sum += field(s);
    return sum / static_cast<double>(px.size());
  };
  auto g = [](const HemisphereSample& s) { return static_cast<double>(s.indirect[1]); };
  auto v = [](const HemisphereSample& s) { return static_cast<double>(s.vsky); };
  const double g_plain = mean_of(g), v_plain = mean_of(v);
  ASSERT_GT(g_plain, 0.01) << "the noise's false hits gather the ground's light";
  ASSERT_LT(v_plain, 0.95);
  c.front_faces_only = true;
  EXPECT_NEAR(mean_of(g), 0.0, 1e-9);
  EXPECT_EQ(mean_of(v), v_plain) << "V_sky still stops at the first surface";
  c.sky_front_faces_only = true;
  EXPECT_NEAR(mean_of(v), 1.0, 1e-5);
  EXPECT_NEAR(mean_of(g), 0.0, 1e-9);
}

// A wall faces the ground before it: the rule leaves that G and V_sky as they were.
TEST(Hemisphere, TheFrontFaceRuleKeepsAWallsLightOnTheGroundBeforeIt) {
  Rendered r(wall_at(4, 2));
  const cv::Mat rgb(r.depth.size(), CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
  const cv::Point p = test::project({0, 3, 0}, r.cam, r.pose);
  VskyConfig c = fine();
  const HemisphereSample plain = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, c)[0];
  ASSERT_GT(plain.indirect[0], 0.01f);
  c.front_faces_only = true;
  c.sky_front_faces_only = true;
  const HemisphereSample told = gather_hemisphere({p}, r.depth, r.normals, rgb, r.cam, r.pose, c)[0];
  EXPECT_NEAR(told.indirect[0], plain.indirect[0], 0.02 * plain.indirect[0]);
  EXPECT_NEAR(told.vsky, plain.vsky, 0.01);
}

}  // namespace
}  // namespace probeless
