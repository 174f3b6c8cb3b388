#include "shadow/blue_shift_vote.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace probeless::shadow {
namespace {

std::vector<cv::Vec2f> cluster(float angle_deg, float magnitude, float spread, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, spread);
  const float a = angle_deg * static_cast<float>(M_PI) / 180.0f;
  std::vector<cv::Vec2f> v;
  for (int i = 0; i < n; ++i)
    v.emplace_back(magnitude * std::cos(a) + g(rng), magnitude * std::sin(a) + g(rng));
  return v;
}

TEST(BlueShiftVote, FindsTheDominantBlueDirection) {
  auto shifts = cluster(110, 0.1f, 0.02f, 500, 1);
  const auto red = cluster(-30, 0.1f, 0.02f, 200, 2);  // off direction
  shifts.insert(shifts.end(), red.begin(), red.end());
  std::vector<int> hist;
  const auto r = vote_blue_shift(shifts, {}, hist);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(std::atan2(r.direction[1], r.direction[0]) * 180 / M_PI, 110.0, 3.0);
  EXPECT_NEAR(std::hypot(r.direction[0], r.direction[1]), 1.0, 1e-5);
  EXPECT_GE(r.support, 450);
}

TEST(BlueShiftVote, RedHalfPlaneCannotWin) {
  // Many votes towards red/yellow (s_B < 0), few towards blue.
  auto shifts = cluster(-60, 0.1f, 0.01f, 1000, 3);
  const auto blue = cluster(100, 0.1f, 0.01f, 40, 4);
  shifts.insert(shifts.end(), blue.begin(), blue.end());
  std::vector<int> hist;
  const auto r = vote_blue_shift(shifts, {72, 40.0, 30}, hist);
  ASSERT_TRUE(r.found);
  EXPECT_GT(r.direction[1], 0.9f);
}

TEST(BlueShiftVote, IdenticalShiftsAreAllSupported) {
  // A cluster narrower than a bin fits many windows; the winner must still be
  // centred on it so that every vote is within tolerance.
  const std::vector<cv::Vec2f> shifts(1000, cv::Vec2f(-0.095f, 0.141f));
  std::vector<int> hist;
  for (const double tol : {20.0, 40.0, 60.0, 80.0}) {
    const auto r = vote_blue_shift(shifts, {72, tol, 30}, hist);
    ASSERT_TRUE(r.found) << tol;
    EXPECT_EQ(r.support, 1000) << tol;
    EXPECT_NEAR(std::atan2(r.direction[1], r.direction[0]), std::atan2(0.141, -0.095), 1e-4) << tol;
  }
}

TEST(BlueShiftVote, TooFewVotesFindNothing) {
  std::vector<int> hist;
  EXPECT_FALSE(vote_blue_shift(cluster(110, 0.1f, 0.02f, 10, 5), {}, hist).found);
  EXPECT_FALSE(vote_blue_shift({}, {}, hist).found);
  EXPECT_FALSE(vote_blue_shift(cluster(-90, 0.1f, 0.01f, 500, 6), {}, hist).found);
}

TEST(BlueShiftVote, ConsistencyNeedsAngleAndBlueSign) {
  const cv::Vec2f d(0.0f, 1.0f);
  const float cos40 = std::cos(40.0f * static_cast<float>(M_PI) / 180.0f);
  EXPECT_TRUE(consistent_with({0.1f, 0.3f}, d, cos40));
  EXPECT_FALSE(consistent_with({0.3f, 0.1f}, d, cos40));
  const cv::Vec2f flat(1.0f, 0.0f);
  EXPECT_FALSE(consistent_with({0.3f, -0.01f}, flat, cos40));  // within angle, but not blue
}

}  // namespace
}  // namespace probeless::shadow
