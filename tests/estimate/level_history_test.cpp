// The published level: the median of the recent estimates' up-facing luminance.
#include "estimate/level_history.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace probeless::estimate_detail {
namespace {

TimePoint at(double s) {
  return TimePoint{} + std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(s * 1e9)));
}

// A grey S of `level` with k = 0: the up-facing luminance is `level` itself.
std::array<double, 3> grey(double level) { return {level, level, level}; }

TEST(LevelHistory, TheFirstEstimateIsPublishedAsItIs) {
  LevelHistory h;
  auto S = grey(2.0);
  EXPECT_EQ(h.smooth(at(0), 1.0, 1.0, {0, 0, 0}, S), 1u);
  EXPECT_DOUBLE_EQ(S[0], 2.0);
}

TEST(LevelHistory, AnOutlyingFrameTakesTheMedianLevel) {
  LevelHistory h;
  for (int i = 0; i < 4; ++i) {
    auto S = grey(1.0);
    h.smooth(at(0.1 * i), 1.0, 1.0, {0, 0, 0}, S);
  }
  // A frame whose level is 3x off is published at the median (1), its colour kept.
  std::array<double, 3> S{3.0, 6.0, 3.0};
  const std::array<double, 3> k{0.5, 0.5, 0.5};
  const double y_before = 0.2126 * 3 * 1.5 + 0.7152 * 6 * 1.5 + 0.0722 * 3 * 1.5;
  EXPECT_EQ(h.smooth(at(0.4), 1.0, 1.0, k, S), 5u);
  const double scale = 1.0 / y_before * 1.0;  // median up-level of the five: 1.0 (k = 0 in the others)
  EXPECT_NEAR(S[0], 3.0 * scale, 1e-12);
  EXPECT_NEAR(S[1], 6.0 * scale, 1e-12);
}

TEST(LevelHistory, ForgetsEstimatesOlderThanTheWindow) {
  LevelHistory h;
  auto S = grey(1.0);
  h.smooth(at(0), 1.0, 1.0, {0, 0, 0}, S);
  S = grey(4.0);
  EXPECT_EQ(h.smooth(at(1.5), 1.0, 1.0, {0, 0, 0}, S), 1u);
  EXPECT_DOUBLE_EQ(S[0], 4.0);
}

TEST(LevelHistory, TimeGoingBackwardsStartsAgain) {
  LevelHistory h;
  for (int i = 0; i < 3; ++i) {
    auto S = grey(1.0);
    h.smooth(at(1.0 + 0.1 * i), 5.0, 1.0, {0, 0, 0}, S);
  }
  auto S = grey(4.0);
  EXPECT_EQ(h.smooth(at(0.5), 5.0, 1.0, {0, 0, 0}, S), 1u);
  EXPECT_DOUBLE_EQ(S[0], 4.0);
}

TEST(LevelHistory, AnUnusableLevelIsNotAddedAndLeavesSUnchanged) {
  LevelHistory h;
  auto S = grey(1.0);
  h.smooth(at(0), 1.0, 1.0, {0, 0, 0}, S);
  std::array<double, 3> bad{NAN, 1.0, 1.0};
  EXPECT_EQ(h.smooth(at(0.1), 1.0, 1.0, {0, 0, 0}, bad), 0u);
  EXPECT_TRUE(std::isnan(bad[0]));
  EXPECT_DOUBLE_EQ(bad[1], 1.0);
  S = grey(3.0);
  EXPECT_EQ(h.smooth(at(0.2), 1.0, 1.0, {0, 0, 0}, S), 2u);  // the bad frame was not counted
}

}  // namespace
}  // namespace probeless::estimate_detail
