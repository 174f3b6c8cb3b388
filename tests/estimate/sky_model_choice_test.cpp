// The uniform / gradient choice with hysteresis.
#include "estimate/sky_model_choice.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

using estimate_detail::SkyModelChoice;
constexpr double kMargin = 2.0;
constexpr int kFrames = 2;

TEST(SkyModelChoice, StartsUniform) { EXPECT_EQ(SkyModelChoice{}.current(), LightModel::SunUniformSky); }

TEST(SkyModelChoice, OneFrameSwingDoesNotSwitch) {
  SkyModelChoice c;
  EXPECT_EQ(c.decide(50, kMargin, kFrames), LightModel::SunUniformSky);
  EXPECT_EQ(c.decide(-1, kMargin, kFrames), LightModel::SunUniformSky);
  EXPECT_EQ(c.decide(50, kMargin, kFrames), LightModel::SunUniformSky);  // the streak restarted
}

TEST(SkyModelChoice, PersistentEvidenceSwitchesBothWays) {
  SkyModelChoice c;
  c.decide(5, kMargin, kFrames);
  EXPECT_EQ(c.decide(5, kMargin, kFrames), LightModel::SunGradientSky);
  EXPECT_EQ(c.decide(-5, kMargin, kFrames), LightModel::SunGradientSky);  // one frame is not enough
  EXPECT_EQ(c.decide(-5, kMargin, kFrames), LightModel::SunUniformSky);
}

TEST(SkyModelChoice, EvidenceWithinTheMarginKeepsTheModel) {
  SkyModelChoice c;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(c.decide(1.5, kMargin, kFrames), LightModel::SunUniformSky);
  c.decide(5, kMargin, kFrames);
  c.decide(5, kMargin, kFrames);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(c.decide(-1.5, kMargin, kFrames), LightModel::SunGradientSky);
}

TEST(SkyModelChoice, AnUnfittedGradientCountsForTheUniformSky) {
  SkyModelChoice c;
  c.decide(5, kMargin, kFrames);
  c.decide(5, kMargin, kFrames);
  c.decide(NAN, kMargin, kFrames);
  EXPECT_EQ(c.decide(NAN, kMargin, kFrames), LightModel::SunUniformSky);
  EXPECT_EQ(c.decide(NAN, kMargin, kFrames), LightModel::SunUniformSky);
}

TEST(SkyModelChoice, ResetForgets) {
  SkyModelChoice c;
  c.decide(5, kMargin, kFrames);
  c.decide(5, kMargin, kFrames);
  c.reset();
  EXPECT_EQ(c.current(), LightModel::SunUniformSky);
  EXPECT_EQ(c.decide(5, kMargin, kFrames), LightModel::SunUniformSky);
}

}  // namespace
}  // namespace probeless
