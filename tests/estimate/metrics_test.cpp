// Metrics of `probeless eval` on hand-made estimates.
#include "probeless/estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

TruthLight truth(double f = 1) {
  TruthLight t;
  t.sun_direction_enu = {0.674732, -0.403592, 0.61794};
  t.sun_irradiance = {620, 582.8, 527};
  t.sky_irradiance = {219, 233.1, 252.9};
  t.exposure_factor = f;
  return t;
}

Illumination estimate_like(const TruthLight& t, double k_scale, double level) {
  Illumination e;
  e.valid = e.sun_present = true;
  e.sun_presence = SunPresence::Present;
  e.sun_direction_enu = t.sun_direction_enu;
  for (int c = 0; c < 3; ++c) {
    e.sky_irradiance[c] = t.sky_irradiance[c] * level;
    e.sun_irradiance[c] = t.sun_irradiance[c] * level * k_scale;
    e.ratio_sun_over_sky[c] = e.sun_irradiance[c] / e.sky_irradiance[c];
  }
  return e;
}

TEST(Metrics, PerfectEstimates) {
  const std::vector<TruthLight> t{truth(1), truth(0.9), truth(0.8)};
  const std::vector<Illumination> e{estimate_like(t[0], 1, 3), estimate_like(t[1], 1, 2.7),
                                    estimate_like(t[2], 1, 2.4)};
  EXPECT_DOUBLE_EQ(sun_present_accuracy(e, t), 1.0);
  for (double v : ratio_rel_err_rgb(e, t)) EXPECT_NEAR(v, 0, 1e-12);
  EXPECT_NEAR(sky_color_err_deg(e, t), 0, 1e-6);
  EXPECT_NEAR(sun_color_err_deg(e, t), 0, 1e-6);
  EXPECT_NEAR(level_tracking_rel_err(e, t), 0, 1e-12);
  EXPECT_NEAR(sun_direction_err_deg(e, t), 0, 1e-6);
}

TEST(Metrics, DetectsErrors) {
  const std::vector<TruthLight> t{truth(1), truth(0.9)};
  std::vector<Illumination> e{estimate_like(t[0], 1.1, 1), estimate_like(t[1], 1.1, 1)};
  for (double v : ratio_rel_err_rgb(e, t)) EXPECT_NEAR(v, 0.1, 1e-9);
  EXPECT_GT(sky_color_err_deg(e, t), 0.1);
  EXPECT_NEAR(level_tracking_rel_err(e, t), 1 / 0.9 - 1, 1e-9);  // level did not follow the gain
  e[1].sun_direction_enu = {0, 0, 1};
  EXPECT_GT(sun_direction_err_deg(e, t), 10);
  e[1].valid = false;
  EXPECT_DOUBLE_EQ(sun_present_accuracy(e, t), 0.5);
  EXPECT_TRUE(std::isnan(sun_present_accuracy({}, {})));
}

TEST(Metrics, UnknownSunPresenceIsNeverRight) {
  TruthLight overcast = truth();
  overcast.sun_present = false;
  const std::vector<TruthLight> t{truth(), overcast, overcast};
  std::vector<Illumination> e{estimate_like(t[0], 1, 1), estimate_like(t[0], 1, 1),
                              estimate_like(t[0], 1, 1)};
  e[1].sun_present = false;
  e[1].sun_presence = SunPresence::Absent;
  e[2].sun_present = false;
  e[2].sun_presence = SunPresence::Unknown;  // not "no sun": undecided
  EXPECT_NEAR(sun_present_accuracy(e, t), 2.0 / 3.0, 1e-12);
}

TEST(Metrics, LevelTrackingComparesFramesOfTheSameModel) {
  // Two SkyOnly frames before the first shadow evidence, at a level of their
  // own, then sun frames that follow a 10 % gain step exactly.
  const std::vector<TruthLight> t{truth(1), truth(1), truth(1), truth(1), truth(0.9), truth(0.9)};
  std::vector<Illumination> e;
  for (int i = 0; i < 2; ++i) {
    Illumination sky = estimate_like(t[static_cast<std::size_t>(i)], 1, 5);
    sky.model = LightModel::SkyOnly;
    e.push_back(sky);
  }
  for (std::size_t i = 2; i < t.size(); ++i) {
    Illumination sun = estimate_like(t[i], 1, 2 * t[i].exposure_factor);
    sun.model = LightModel::SunUniformSky;
    e.push_back(sun);
  }
  EXPECT_NEAR(level_tracking_rel_err(e, t), 0, 1e-12);
  // Sun frames that do not follow the gain are caught: the errors are 0 (the
  // second SkyOnly frame), 0 (frame 3), 1/0.9 - 1 twice; their median is half that.
  e[5] = estimate_like(t[5], 1, 2);
  e[5].model = LightModel::SunUniformSky;
  e[4] = e[5];
  EXPECT_NEAR(level_tracking_rel_err(e, t), 0.5 * (1 / 0.9 - 1), 1e-9);
}

TEST(Metrics, LevelTrackingFollowsTheTrueLightThroughACloud) {
  // The sun drops to 55 % at frame 2 at a constant gain: an estimate whose
  // level drops with the true light is right, one that keeps it is not.
  std::vector<TruthLight> t{truth(1), truth(1), truth(1), truth(1)};
  for (std::size_t i = 2; i < t.size(); ++i)
    for (double& u : t[i].sun_irradiance) u *= 0.55;
  std::vector<Illumination> follows, keeps;
  for (const auto& f : t) follows.push_back(estimate_like(f, 1, 2));
  for (std::size_t i = 0; i < t.size(); ++i) keeps.push_back(estimate_like(t[0], 1, 2));
  EXPECT_NEAR(level_tracking_rel_err(follows, t), 0, 1e-12);
  EXPECT_GT(level_tracking_rel_err(keeps, t), 0.1);
}

}  // namespace
TEST(Metrics, P90IsTheWorstChannelOfTheNinetiethPercentileFrame) {
  std::vector<TruthLight> t;
  std::vector<Illumination> e;
  // Ten frames whose k is off by 1 %, 2 %, ... 10 %: the 90th percentile (nearest
  // rank) is the ninth, 9 %.
  for (int i = 1; i <= 10; ++i) {
    t.push_back(truth());
    e.push_back(estimate_like(t.back(), 1 + 0.01 * i, 1));
  }
  EXPECT_NEAR(ratio_p90_rel_err(e, t), 0.09, 1e-9);
  // One bad channel makes its frame (4 %) the worst (56 %): the ninth of ten is now 10 %.
  e[3].ratio_sun_over_sky[2] *= 1.5;
  EXPECT_NEAR(ratio_p90_rel_err(e, t), 0.10, 1e-9);
}

TEST(Metrics, CoverageCountsFramesWithTheTruthInsideTwoSigmaOnEveryChannel) {
  std::vector<TruthLight> t{truth(), truth(), truth(), truth()};
  std::vector<Illumination> e;
  for (const TruthLight& x : t) e.push_back(estimate_like(x, 1.10, 1));  // k 10 % high
  for (auto& x : e)
    for (int c = 0; c < 3; ++c) x.ratio_uncertainty[c] = 0.06 * x.ratio_sun_over_sky[c];  // 2 sigma = 12 %
  EXPECT_DOUBLE_EQ(ratio_uncertainty_coverage(e, t), 1.0);
  e[0].ratio_uncertainty[1] = 0.01 * e[0].ratio_sun_over_sky[1];  // one channel too confident
  EXPECT_DOUBLE_EQ(ratio_uncertainty_coverage(e, t), 0.75);
  for (auto& x : e) x.sun_present = false;
  EXPECT_TRUE(std::isnan(ratio_uncertainty_coverage(e, t)));
}

TEST(Metrics, ErrorOverSigmaIsTheMedianOverFramesAndChannels) {
  std::vector<TruthLight> t{truth(), truth(), truth()};
  std::vector<Illumination> e;
  for (const TruthLight& x : t) e.push_back(estimate_like(x, 1.10, 1));  // k 10 % high
  // sigma 20 % of k_est in every channel: |err| / sigma = 0.1 k_true / (0.2 * 1.1 k_true).
  for (auto& x : e)
    for (int c = 0; c < 3; ++c) x.ratio_uncertainty[c] = 0.2 * x.ratio_sun_over_sky[c];
  EXPECT_NEAR(ratio_error_over_sigma_median(e, t), 0.1 / 0.22, 1e-9);
  // Two of nine channel-frames far too confident do not move the median...
  e[0].ratio_uncertainty[0] = e[1].ratio_uncertainty[0] = 1e-3;
  EXPECT_NEAR(ratio_error_over_sigma_median(e, t), 0.1 / 0.22, 1e-9);
  // ...five do: the median is now one of them.
  e[0].ratio_uncertainty[1] = e[1].ratio_uncertainty[1] = e[2].ratio_uncertainty[0] = 1e-3;
  EXPECT_GT(ratio_error_over_sigma_median(e, t), 10.0);
  for (auto& x : e) x.sun_present = false;
  EXPECT_TRUE(std::isnan(ratio_error_over_sigma_median(e, t)));
}

TEST(Metrics, ConfidenceErrorCorrelationIsNegativeWhenConfidenceTracksError) {
  std::vector<TruthLight> t;
  std::vector<Illumination> e;
  for (int i = 1; i <= 6; ++i) {
    t.push_back(truth());
    e.push_back(estimate_like(t.back(), 1 + 0.02 * i, 1));  // error grows with i
    e.back().confidence = 1.0 - 0.1 * i;                    // confidence falls with it
  }
  EXPECT_NEAR(confidence_error_correlation(e, t), -1.0, 1e-12);
  for (std::size_t i = 0; i < e.size(); ++i) e[i].confidence = 0.1 * static_cast<double>(i);
  EXPECT_NEAR(confidence_error_correlation(e, t), 1.0, 1e-12);
  EXPECT_NEAR(sun_confidence_min(e, t), 0.0, 1e-12);
  for (auto& x : e) x.confidence = 0.5;  // constant: no correlation to speak of
  EXPECT_TRUE(std::isnan(confidence_error_correlation(e, t)));
}

}  // namespace probeless
