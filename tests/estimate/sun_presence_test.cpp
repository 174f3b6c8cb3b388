// The sun / no-sun decision: the k test, evidence without a sun, and the memory.
#include "estimate/sun_presence.hpp"

#include "probeless/estimate.hpp"
#include "synthetic_samples.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

using estimate_detail::EstimateState;
using estimate_detail::presence_without_sun;
using estimate_detail::PresenceMemory;
using estimate_detail::test_fitted_sun;

EstimateState fitted(double k, double sigma) {
  EstimateState st;
  st.model = LightModel::SunUniformSky;
  st.sky_rel = {0.8, 1.0, 1.3};
  st.k = {k, k, k};
  st.sigma_k = {sigma, sigma, sigma};
  return st;
}

TEST(SunPresence, FittedSunIsPresentOnlyWellAboveTheFloor) {
  const EstimatorConfig c;  // floor 0.5, 2 sigma
  EXPECT_EQ(test_fitted_sun(fitted(3.0, 0.2), c).presence, SunPresence::Present);
  EXPECT_EQ(test_fitted_sun(fitted(0.8, 0.1), c).presence, SunPresence::Present);  // 0.6 >= 0.5
  EXPECT_EQ(test_fitted_sun(fitted(0.8, 0.2), c).presence, SunPresence::Unknown);  // 0.4 .. 1.2
  EXPECT_EQ(test_fitted_sun(fitted(0.1, 0.15), c).presence, SunPresence::Absent);  // 0.4 < 0.5
  EXPECT_NE(test_fitted_sun(fitted(0.1, 0.15), c).why.find("no sun"), std::string::npos);
}

// A direct sun is broadband: a fit whose luminance k clears the floor but whose
// blue k cannot be told from it is no confirmed sun.
TEST(SunPresence, EveryChannelMustConfirmTheSun) {
  const EstimatorConfig c;
  EstimateState st = fitted(3.0, 0.2);
  st.k[2] = 0.34;
  st.sigma_k[2] = 0.23;  // 0.34 + 2 x 0.23 straddles 0.5
  const auto t = test_fitted_sun(st, c);
  EXPECT_EQ(t.presence, SunPresence::Unknown);
  EXPECT_NE(t.why.find("blue"), std::string::npos) << t.why;
  st.sigma_k[2] = 0.01;  // surely below the floor in blue, luminance well above it: still not "no sun"
  EXPECT_EQ(test_fitted_sun(st, c).presence, SunPresence::Unknown);
  st.k[2] = 1.2;
  st.sigma_k[2] = 0.3;  // 0.6 >= 0.5
  EXPECT_EQ(test_fitted_sun(st, c).presence, SunPresence::Present);
}

TEST(SunPresence, ExtremesGiveAnAnswerNotANaN) {
  const EstimatorConfig c;
  EXPECT_EQ(test_fitted_sun(fitted(1e6, 1e5), c).presence, SunPresence::Present);
  EXPECT_EQ(test_fitted_sun(fitted(0, 0), c).presence, SunPresence::Absent);
  EXPECT_EQ(test_fitted_sun(fitted(NAN, 0.1), c).presence, SunPresence::Unknown);
  EstimateState no_sky = fitted(3, 0.1);
  no_sky.sky_rel = {0, 0, 0};
  EXPECT_EQ(test_fitted_sun(no_sky, c).presence, SunPresence::Unknown);
}

TEST(SunPresence, NoShadowIsEvidenceOfNoSunOnlyWhenSomethingMoved) {
  EXPECT_EQ(presence_without_sun({}), SunPresence::Unknown);
  EXPECT_EQ(presence_without_sun({true, false}), SunPresence::Unknown);  // compared, nothing moved
  EXPECT_EQ(presence_without_sun({false, true}), SunPresence::Unknown);  // no reference yet
  EXPECT_EQ(presence_without_sun({true, true}), SunPresence::Absent);
}

TEST(SunPresence, MemoryHoldsADecidedNoSunThroughUndecidedFrames) {
  PresenceMemory m;
  std::string why;
  EXPECT_EQ(m.decide(SunPresence::Unknown, test::at_seconds(0), 60, 0, why), SunPresence::Unknown);
  EXPECT_EQ(m.decide(SunPresence::Absent, test::at_seconds(1), 60, 0, why), SunPresence::Absent);
  why.clear();
  EXPECT_EQ(m.decide(SunPresence::Unknown, test::at_seconds(2), 60, 0, why), SunPresence::Absent);
  EXPECT_NE(why.find("as decided"), std::string::npos);
  EXPECT_EQ(m.decide(SunPresence::Unknown, test::at_seconds(70), 60, 0, why),
            SunPresence::Unknown);  // too old
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(71), 60, 0, why), SunPresence::Present);
  EXPECT_EQ(m.decide(SunPresence::Unknown, test::at_seconds(72), 60, 0, why), SunPresence::Unknown);
}

TEST(SunPresence, ADecidedNoSunNeedsASunOverSeveralFramesToTurn) {
  PresenceMemory m;
  std::string why;
  const double confirm = 1.0;
  EXPECT_EQ(m.decide(SunPresence::Absent, test::at_seconds(0), 60, confirm, why), SunPresence::Absent);
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(1), 60, confirm, why), SunPresence::Absent);
  EXPECT_NE(why.find("not yet confirmed"), std::string::npos) << why;
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(1.5), 60, confirm, why), SunPresence::Absent);
  EXPECT_EQ(m.decide(SunPresence::Unknown, test::at_seconds(2), 60, confirm, why), SunPresence::Absent);
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(2.5), 60, confirm, why),
            SunPresence::Absent);  // the streak restarted at 2.5 s
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(3), 60, confirm, why), SunPresence::Absent);
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(3.5), 60, confirm, why), SunPresence::Present);
  // Without a decided "no sun" (start-up: unknown) the first sun is published at once.
  PresenceMemory fresh;
  EXPECT_EQ(fresh.decide(SunPresence::Present, test::at_seconds(0), 60, confirm, why), SunPresence::Present);
  // Nor after the "no sun" has expired.
  EXPECT_EQ(m.decide(SunPresence::Absent, test::at_seconds(5), 60, confirm, why), SunPresence::Absent);
  EXPECT_EQ(m.decide(SunPresence::Present, test::at_seconds(70), 60, confirm, why), SunPresence::Present);
}

// The estimator end to end: faint "shadows" (k = 0.1, a walker's own occlusion
// of an overcast sky) are no sun; strong ones are a sun; nothing is unknown.
TEST(SunPresence, EstimatorSaysNoSunForFaintShadowsAndUnknownWithoutEvidence) {
  test::SyntheticLight faint;
  faint.k = {0.1, 0.1, 0.1};
  test::SyntheticOptions o;
  o.noise = 0.01;
  ExposureInput ex;
  ex.level = 1;
  ex.frame_median = {0.2, 0.2, 0.2};
  IlluminationEstimator est;
  const ShadowEvidence seen{true, true};
  Illumination a =
      est.update(test::at_seconds(0), 0, test::make_samples(faint, o), test::sun_input(faint), ex, seen);
  EXPECT_EQ(a.sun_presence, SunPresence::Absent) << a.reason;
  EXPECT_FALSE(a.sun_present);
  EXPECT_EQ(a.model, LightModel::SkyOnly);

  IlluminationEstimator fresh;
  Illumination b = fresh.update(test::at_seconds(0), 0, {}, test::sun_input(faint), ex);
  EXPECT_EQ(b.sun_presence, SunPresence::Unknown) << b.reason;
  Illumination c = fresh.update(test::at_seconds(0.25), 1, {}, test::sun_input(faint), ex, seen);
  EXPECT_EQ(c.sun_presence, SunPresence::Absent) << c.reason;

  test::SyntheticLight clear;  // the default light: a clear sun
  IlluminationEstimator sunny;
  Illumination d =
      sunny.update(test::at_seconds(0), 0, test::make_samples(clear, o), test::sun_input(clear), ex, seen);
  EXPECT_EQ(d.sun_presence, SunPresence::Present) << d.reason;
}

// After frames that decided "no sun", a sun must show in every frame over two
// forgetting times (1 s at the default 0.5 s) before it is published.
TEST(SunPresence, EstimatorPublishesASunAfterANoSunOnlyWhenItPersists) {
  test::SyntheticOptions o;
  o.noise = 0.01;
  ExposureInput ex;
  ex.level = 1;
  ex.frame_median = {0.2, 0.2, 0.2};
  const ShadowEvidence seen{true, true};
  test::SyntheticLight clear;
  IlluminationEstimator est;
  ASSERT_EQ(est.config().forgetting_s, 0.5);
  Illumination a = est.update(test::at_seconds(0), 0, {}, test::sun_input(clear), ex, seen);
  ASSERT_EQ(a.sun_presence, SunPresence::Absent) << a.reason;
  const auto samples = test::make_samples(clear, o);
  for (int i = 1; i <= 4; ++i) {  // 0.25 .. 1.0 s: the streak spans 0 .. 0.75 s
    Illumination b = est.update(test::at_seconds(0.25 * i), i, samples, test::sun_input(clear), ex, seen);
    EXPECT_EQ(b.sun_presence, SunPresence::Absent) << i << ": " << b.reason;
    EXPECT_NE(b.reason.find("not yet confirmed"), std::string::npos) << b.reason;
  }
  Illumination c = est.update(test::at_seconds(1.25), 5, samples, test::sun_input(clear), ex, seen);
  EXPECT_EQ(c.sun_presence, SunPresence::Present) << c.reason;
  EXPECT_TRUE(c.sun_present);
  EXPECT_EQ(c.model, LightModel::SunUniformSky);
}

}  // namespace
}  // namespace probeless
