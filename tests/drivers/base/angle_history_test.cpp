#include "probeless/angle_history.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

using std::chrono::milliseconds;

const TimePoint t0 = TimePoint(std::chrono::seconds(1'800'000'000));

AngleSample reading(int ms, std::optional<double> pan, std::optional<double> tilt) {
  return AngleSample{t0 + milliseconds(ms), pan, tilt};
}

TEST(AngleHistory, InterpolatesBetweenTheReadingsAroundTheTime) {
  AngleHistory h;
  h.add(reading(0, 10.0, -5.0));
  h.add(reading(100, 30.0, 5.0));
  const auto s = h.at(t0 + milliseconds(25), milliseconds(0));
  ASSERT_TRUE(s && s->pan_deg && s->tilt_deg);
  EXPECT_NEAR(*s->pan_deg, 15.0, 1e-9);
  EXPECT_NEAR(*s->tilt_deg, -2.5, 1e-9);
  EXPECT_EQ(s->t, t0 + milliseconds(25));
  EXPECT_NEAR(*h.at(t0 + milliseconds(100), milliseconds(0))->pan_deg, 30.0, 1e-9);
}

TEST(AngleHistory, PanTakesTheShorterWayRoundAcrossMinus180) {
  AngleHistory h;
  h.add(reading(0, 170.0, std::nullopt));
  h.add(reading(100, -170.0, std::nullopt));  // 20 degrees on, through 180
  EXPECT_NEAR(*h.at(t0 + milliseconds(25), milliseconds(0))->pan_deg, 175.0, 1e-9);
  EXPECT_NEAR(*h.at(t0 + milliseconds(75), milliseconds(0))->pan_deg, -175.0, 1e-9);
  EXPECT_NEAR(interpolate_degrees(-170, 170, 0.5), -180.0, 1e-9);
  EXPECT_NEAR(interpolate_degrees(0, 90, 0.5), 45.0, 1e-9);
}

TEST(AngleHistory, AnAxisAbsentOnEitherSideIsAbsent) {
  AngleHistory h;
  h.add(reading(0, 10.0, 1.0));
  h.add(reading(100, std::nullopt, 2.0));  // pan lost its position
  h.add(reading(200, 40.0, 3.0));          // and found it again at the index
  const auto before = h.at(t0 + milliseconds(50), milliseconds(0));
  ASSERT_TRUE(before);
  EXPECT_FALSE(before->pan_deg);
  EXPECT_NEAR(*before->tilt_deg, 1.5, 1e-9);
  EXPECT_FALSE(h.at(t0 + milliseconds(150), milliseconds(0))->pan_deg);
  EXPECT_NEAR(*h.at(t0 + milliseconds(200), milliseconds(0))->pan_deg, 40.0, 1e-9);
}

TEST(AngleHistory, HoldsAfterTheNewestReadingOnlyForTheHoldTime) {
  AngleHistory h;
  EXPECT_FALSE(h.at(t0, milliseconds(100)));
  EXPECT_FALSE(h.latest());
  h.add(reading(0, 10.0, 20.0));
  EXPECT_FALSE(h.at(t0 - milliseconds(1), milliseconds(100)));  // before the oldest
  EXPECT_NEAR(*h.at(t0 + milliseconds(100), milliseconds(100))->pan_deg, 10.0, 1e-9);
  EXPECT_FALSE(h.at(t0 + milliseconds(101), milliseconds(100)));
}

TEST(AngleHistory, AStillEncoderKeepsTwoReadingsAndOldOnesAreForgotten) {
  AngleHistory h(std::chrono::seconds(1));
  for (int ms = 0; ms <= 500; ms += 50) h.add(reading(ms, 5.0, 6.0));
  EXPECT_EQ(h.size(), 2u);
  EXPECT_EQ(h.latest()->t, t0 + milliseconds(500));
  EXPECT_NEAR(*h.at(t0 + milliseconds(250), milliseconds(0))->pan_deg, 5.0, 1e-9);
  for (int ms = 550; ms <= 3000; ms += 50) h.add(reading(ms, ms / 100.0, 6.0));
  EXPECT_FALSE(h.at(t0 + milliseconds(1500), milliseconds(0)));  // older than a second before 3000
  EXPECT_NEAR(*h.at(t0 + milliseconds(2025), milliseconds(0))->pan_deg, 20.25, 1e-9);
}

TEST(AngleHistory, AReadingStampedBeforeTheNewestCountsAtTheNewestsTime) {
  AngleHistory h;
  h.add(reading(100, 10.0, 0.0));
  h.add(reading(90, 20.0, 0.0));
  EXPECT_NEAR(*h.latest()->pan_deg, 20.0, 1e-9);
  EXPECT_EQ(h.latest()->t, t0 + milliseconds(100));
}

}  // namespace
}  // namespace probeless
