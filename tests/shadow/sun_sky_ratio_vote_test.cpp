#include "shadow/sun_sky_ratio_vote.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace probeless::shadow {
namespace {

// A Lambertian point of albedo a under sun (factor cos_sun on the sun's
// irradiance) and sky (factor vsky), lit and then fully shadowed.
struct LitShadow {
  cv::Vec3f lit, shadow;
};
LitShadow render(const cv::Vec3f& albedo, const cv::Vec3f& e_sun, const cv::Vec3f& e_sky, float cos_sun,
                 float vsky) {
  LitShadow p;
  for (int c = 0; c < 3; ++c) {
    p.shadow[c] = albedo[c] * vsky * e_sky[c];
    p.lit[c] = p.shadow[c] + albedo[c] * cos_sun * e_sun[c];
  }
  return p;
}

TEST(SunSkyRatioPoint, IsTheSunColourOverTheSkyColourWhateverTheAlbedoAndGeometry) {
  const cv::Vec3f e_sun(620, 582.8f, 527), e_sky(219, 233.1f, 252.9f);
  const float want_r = std::log((e_sun[0] / e_sun[1]) / (e_sky[0] / e_sky[1]));
  const float want_b = std::log((e_sun[2] / e_sun[1]) / (e_sky[2] / e_sky[1]));
  for (const cv::Vec3f& albedo : {cv::Vec3f(0.1f, 0.1f, 0.1f), cv::Vec3f(0.6f, 0.2f, 0.05f)})
    for (const float cos_sun : {0.05f, 0.6f, 1.0f})
      for (const float vsky : {0.2f, 0.5f, 1.0f}) {
        const LitShadow p = render(albedo, e_sun, e_sky, cos_sun, vsky);
        cv::Vec2f q;
        ASSERT_TRUE(sun_sky_ratio_point(p.lit, p.shadow, q));
        EXPECT_NEAR(q[0], want_r, 1e-4) << "cos " << cos_sun << " V " << vsky;
        EXPECT_NEAR(q[1], want_b, 1e-4) << "cos " << cos_sun << " V " << vsky;
      }
  // A sky bluer than the sun puts the blue component below zero.
  EXPECT_LT(want_b, 0.0f);
}

TEST(SunSkyRatioPoint, NeedsEveryChannelToDarken) {
  cv::Vec2f q;
  EXPECT_FALSE(sun_sky_ratio_point({1, 1, 1}, {0.5f, 0.5f, 1.0f}, q));  // blue unchanged
  EXPECT_FALSE(sun_sky_ratio_point({1, 1, 1}, {0.5f, 1.2f, 0.5f}, q));  // green brighter
  EXPECT_FALSE(sun_sky_ratio_point({1, 1, 1}, {0.0f, 0.5f, 0.5f}, q));  // black now
  EXPECT_FALSE(sun_sky_ratio_point({1, 1, 1}, {NAN, 0.5f, 0.5f}, q));
  EXPECT_TRUE(sun_sky_ratio_point({1, 1, 1}, {0.3f, 0.4f, 0.5f}, q));
}

std::vector<cv::Vec2f> cluster(cv::Vec2f centre, float spread, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, spread);
  std::vector<cv::Vec2f> v;
  for (int i = 0; i < n; ++i) v.emplace_back(centre[0] + g(rng), centre[1] + g(rng));
  return v;
}

TEST(SunSkyRatioVote, FindsTheDenseClusterNotTheMean) {
  // 600 shadow points at (0.05, -0.13) and 300 "feet" at (0.27, -0.8): the
  // mean would lie between; the vote must sit on the shadows.
  std::vector<cv::Vec2f> points = cluster({0.05f, -0.13f}, 0.03f, 600, 1);
  const auto feet = cluster({0.27f, -0.8f}, 0.15f, 300, 2);
  points.insert(points.end(), feet.begin(), feet.end());
  std::vector<int> histogram;
  std::vector<float> scratch;
  std::vector<int> integral;
  const RatioVoteResult r = vote_sun_sky_ratio(points, RatioVoteConfig{}, histogram, scratch, integral);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.mode[0], 0.05f, 0.01f);
  EXPECT_NEAR(r.mode[1], -0.13f, 0.01f);
  EXPECT_GE(r.support, 590);
}

TEST(SunSkyRatioVote, TooFewVotesOrAllOutOfRangeFindNothing) {
  std::vector<int> histogram;
  std::vector<float> scratch;
  std::vector<int> integral;
  RatioVoteConfig config;
  EXPECT_FALSE(
      vote_sun_sky_ratio(cluster({0, -0.2f}, 0.01f, 20, 3), config, histogram, scratch, integral).found);
  EXPECT_FALSE(vote_sun_sky_ratio({}, config, histogram, scratch, integral).found);
  EXPECT_FALSE(
      vote_sun_sky_ratio(cluster({5, -5}, 0.01f, 500, 4), config, histogram, scratch, integral).found);
  std::vector<cv::Vec2f> nan_points(100, cv::Vec2f(NAN, 0.1f));
  EXPECT_FALSE(vote_sun_sky_ratio(nan_points, config, histogram, scratch, integral).found);
  config.min_votes = 10;
  EXPECT_TRUE(
      vote_sun_sky_ratio(cluster({0, -0.2f}, 0.01f, 20, 3), config, histogram, scratch, integral).found);
}

// The window with most votes by adding each window up, first in row order on
// a tie: what densest_window must find.
int brute_force_window(const std::vector<int>& h, int n, int w, int& best_sum) {
  int best = -1;
  best_sum = 0;
  for (int by = 0; by < n; ++by)
    for (int bx = 0; bx < n; ++bx) {
      int sum = 0;
      for (int y = std::max(0, by - w); y <= std::min(n - 1, by + w); ++y)
        for (int x = std::max(0, bx - w); x <= std::min(n - 1, bx + w); ++x) sum += h[y * n + x];
      if (sum > best_sum) best_sum = sum, best = by * n + bx;
    }
  return best;
}

TEST(DensestWindow, FindsTheWindowAndSumThatAddingEachWindowUpFinds) {
  // Sparse and dense histograms, windows at the edges and larger than the
  // grid, many ties (counts of 0..2).
  std::mt19937 rng(7);
  std::vector<int> integral;
  for (const int n : {1, 3, 8, 80})
    for (const int w : {0, 1, 2, 5})
      for (const int max_count : {0, 1, 2, 50}) {
        std::uniform_int_distribution<int> count(0, max_count);
        std::bernoulli_distribution occupied(0.1);
        std::vector<int> h(static_cast<std::size_t>(n * n));
        for (int& c : h) c = occupied(rng) ? count(rng) : 0;
        int want_sum = 0, got_sum = -1;
        const int want = brute_force_window(h, n, w, want_sum);
        EXPECT_EQ(densest_window(h, n, w, integral, got_sum), want) << n << " " << w << " " << max_count;
        EXPECT_EQ(got_sum, want_sum);
      }
}

TEST(DensestWindow, ATieGoesToTheFirstCentreInRowOrder) {
  // Two equal single-bin peaks that no window holds both: the first window
  // holding the earlier one (row 1, column 2; with w = 1 the centre (0, 1))
  // wins.
  std::vector<int> h(25, 0), integral;
  h[1 * 5 + 2] = 3;
  h[4 * 5 + 4] = 3;
  int sum = 0;
  EXPECT_EQ(densest_window(h, 5, 1, integral, sum), 0 * 5 + 1);
  EXPECT_EQ(sum, 3);
  h.assign(25, 0);
  EXPECT_EQ(densest_window(h, 5, 1, integral, sum), -1);
  EXPECT_EQ(sum, 0);
}

}  // namespace
}  // namespace probeless::shadow
