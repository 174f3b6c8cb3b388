// IlluminationEstimator on synthetic samples: recovery, model selection,
// temporal behaviour, level tracking, interreflection and extreme inputs.
#include "probeless/estimate.hpp"
#include "synthetic_samples.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <random>

namespace probeless {
namespace {

using test::at_seconds;
using test::make_samples;
using test::sun_input;
using test::SyntheticLight;
using test::SyntheticOptions;

ExposureInput exposure(double level = 1.0) {
  ExposureInput e;
  e.level = level;
  e.frame_median = {0.2 * level, 0.2 * level, 0.2 * level};
  return e;
}

void expect_k_near(const Illumination& ill, const Rgb& k, double rel_tol) {
  ASSERT_TRUE(ill.valid) << ill.reason;
  ASSERT_TRUE(ill.sun_present) << ill.reason;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ill.ratio_sun_over_sky[c] / k[c], 1.0, rel_tol) << "channel " << c;
}

void expect_finite(const Illumination& ill) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(std::isfinite(ill.sky_irradiance[c]));
    EXPECT_TRUE(std::isfinite(ill.sun_irradiance[c]));
    EXPECT_TRUE(std::isfinite(ill.ratio_sun_over_sky[c]));
    EXPECT_TRUE(std::isfinite(ill.ratio_uncertainty[c]));
  }
  for (float v : ill.sh_enu) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(ill.confidence));
  EXPECT_GE(ill.confidence, 0.0);
  EXPECT_LE(ill.confidence, 1.0);
  EXPECT_TRUE(std::isfinite(ill.shadow_intensity));
}

TEST(Estimator, RandomisedRecoveryOfK) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> K(0.5, 8.0);
  for (int trial = 0; trial < 8; ++trial) {
    SyntheticLight L;
    L.k = {K(rng), K(rng), K(rng)};
    const double el = 0.2 + 1.2 * std::uniform_real_distribution<double>(0, 1)(rng);
    L.sun = {std::cos(el) * 0.6, std::cos(el) * -0.8, std::sin(el)};
    SyntheticOptions o;
    o.seed = 1000 + trial;
    o.noise = 0.02;
    IlluminationEstimator est;
    const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
    expect_k_near(ill, L.k, 0.03);
    expect_finite(ill);
    EXPECT_GT(ill.confidence, 0.3) << ill.reason;
    for (int c = 0; c < 3; ++c) EXPECT_GT(ill.ratio_uncertainty[c], 0.0);
  }
}

// The ground below the horizon of the SH is the visible ground's mean colour
// when the frame shows some; else the configured albedo under the estimate.
TEST(Estimator, GroundRadianceIsTheVisibleGroundsColour) {
  SyntheticLight L;
  SyntheticOptions o;
  ExposureInput e = exposure();
  e.ground_mean = {0.11, 0.10, 0.08};
  IlluminationEstimator measured;
  const auto a = measured.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), e);
  ASSERT_TRUE(a.valid) << a.reason;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.ground_radiance[c], e.ground_mean[c], 1e-9) << c;

  EstimatorConfig fixed;
  fixed.ground_from_image = false;
  fixed.ground_albedo = 0.3;
  IlluminationEstimator configured(fixed);
  const auto b = configured.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), e);
  const double s_up = b.sun_direction_enu[2];
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(b.ground_radiance[c], 0.3 * (b.sky_irradiance[c] + s_up * b.sun_irradiance[c]) / CV_PI, 1e-9);
}

// Twelve frames at 0.25 s of one light, fresh samples each: the confidence
// settles and stays (no factor decays with time), and the sky-only frame
// before any evidence ranks below every sun estimate.
TEST(Estimator, ConfidenceHoldsOnASteadySceneAndUnknownRanksBelowASun) {
  SyntheticLight L;
  IlluminationEstimator est;
  const auto before = est.update(at_seconds(0), 0, {}, sun_input(L), exposure());
  ASSERT_EQ(before.sun_presence, SunPresence::Unknown) << before.reason;
  std::vector<double> confidence;
  for (int f = 1; f <= 12; ++f) {
    SyntheticOptions o;
    o.seed = 500 + static_cast<unsigned>(f);
    o.noise = 0.02;
    const auto ill = est.update(at_seconds(0.25 * f), f, make_samples(L, o), sun_input(L), exposure());
    ASSERT_TRUE(ill.sun_present) << f << ": " << ill.reason;
    confidence.push_back(ill.confidence);
    EXPECT_GT(ill.confidence, before.confidence) << f;
  }
  const double settled = confidence[3];
  for (std::size_t f = 4; f < confidence.size(); ++f) EXPECT_GE(confidence[f], 0.9 * settled) << f;
}

// Known truth over randomised lights, eight frames each (balanced defaults,
// without V_sky's shared error, which these exact-V samples do not have): the
// truth within the published +-2 sigma in >= 90 % of the channel-frames, and
// the sigma not inflated (median |error| / sigma >= 0.2; 0.67 if Gaussian).
TEST(Estimator, PublishedUncertaintyIsCalibratedOnSyntheticScenes) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> K(0.7, 6.0), U(0, 1);
  EstimatorConfig cfg;
  cfg.vsky_rel_sigma = 0;
  int inside = 0, total = 0;
  std::vector<double> z;
  for (int trial = 0; trial < 10; ++trial) {
    SyntheticLight L;
    L.k = {K(rng), K(rng), K(rng)};
    const double el = 0.3 + 1.0 * U(rng);
    L.sun = {std::cos(el) * 0.6, std::cos(el) * -0.8, std::sin(el)};
    IlluminationEstimator est(cfg);
    for (int f = 0; f < 8; ++f) {
      SyntheticOptions o;
      o.seed = 7000 + static_cast<unsigned>(100 * trial + f);
      o.noise = 0.03;
      o.count = 400;
      const auto ill = est.update(at_seconds(0.25 * f), f, make_samples(L, o), sun_input(L), exposure());
      if (!ill.sun_present) continue;
      for (int c = 0; c < 3; ++c) {
        const double e = std::abs(ill.ratio_sun_over_sky[c] - L.k[c]);
        inside += e <= 2 * ill.ratio_uncertainty[c] ? 1 : 0;
        ++total;
        z.push_back(e / ill.ratio_uncertainty[c]);
      }
    }
  }
  ASSERT_GT(total, 150);
  std::sort(z.begin(), z.end());
  const double median_z = z[z.size() / 2];
  std::printf("synthetic: coverage %.3f, median |error|/sigma %.3f over %d channel-frames\n",
              static_cast<double>(inside) / total, median_z, total);
  EXPECT_GE(static_cast<double>(inside) / total, 0.9);
  EXPECT_GE(median_z, 0.2);
  EXPECT_LE(median_z, 1.2);
}

TEST(Estimator, UncertaintyGrowsWithNoise) {
  SyntheticLight L;
  SyntheticOptions quiet, noisy;
  quiet.noise = 0.005;
  noisy.noise = 0.04;
  // The measured part: without V_sky's shared error, which no noise changes.
  EstimatorConfig measured;
  measured.vsky_rel_sigma = 0;
  IlluminationEstimator a(measured), b(measured);
  const auto qa = a.update(at_seconds(0), 0, make_samples(L, quiet), sun_input(L), exposure());
  const auto qb = b.update(at_seconds(0), 0, make_samples(L, noisy), sun_input(L), exposure());
  for (int c = 0; c < 3; ++c) EXPECT_GT(qb.ratio_uncertainty[c], 2 * qa.ratio_uncertainty[c]);
  EXPECT_GT(qa.confidence, qb.confidence);
}

TEST(Estimator, PublishedUncertaintyCarriesTheSharedVskyError) {
  // Noise-free samples: the fit alone is exact, but a V_sky error common to
  // every sample would move k as much, so k's relative sigma is at least
  // vsky_rel_sigma; without it the published sigma is the fit's own.
  SyntheticLight L;
  SyntheticOptions quiet;
  quiet.noise = 0.002;
  EstimatorConfig with_v, without_v;
  without_v.vsky_rel_sigma = 0;
  IlluminationEstimator a(with_v), b(without_v);
  const auto ia = a.update(at_seconds(0), 0, make_samples(L, quiet), sun_input(L), exposure());
  const auto ib = b.update(at_seconds(0), 0, make_samples(L, quiet), sun_input(L), exposure());
  ASSERT_TRUE(ia.sun_present && ib.sun_present) << ia.reason;
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(ia.ratio_uncertainty[c] / ia.ratio_sun_over_sky[c], with_v.vsky_rel_sigma - 1e-9) << c;
    EXPECT_LT(ib.ratio_uncertainty[c] / ib.ratio_sun_over_sky[c], 0.5 * with_v.vsky_rel_sigma) << c;
  }
  EXPECT_GT(ib.confidence, ia.confidence);
}

TEST(Estimator, PixelsOfFewCellsAreFewMeasurements) {
  // The same samples, spread over the image or packed into 6 cells of
  // correlation_px: the packed ones share their errors and are 6 measurements
  // (of the 60 that count as enough), so their confidence is lower.
  SyntheticLight L;
  SyntheticOptions o;
  auto spread = make_samples(L, o);
  auto packed = spread;
  for (std::size_t i = 0; i < packed.size(); ++i) {
    packed[i].x = 16 * static_cast<int>(i % 6) + 3;
    packed[i].y = 5;
  }
  IlluminationEstimator a, b;
  const auto ia = a.update(at_seconds(0), 0, spread, sun_input(L), exposure());
  const auto ib = b.update(at_seconds(0), 0, packed, sun_input(L), exposure());
  ASSERT_TRUE(ia.sun_present && ib.sun_present) << ib.reason;
  EXPECT_LT(ib.confidence, 0.2 * ia.confidence);
}

TEST(Estimator, UniformDataSelectsUniformModel) {
  SyntheticLight L;
  SyntheticOptions o;
  o.noise = 0.02;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(ill.model, LightModel::SunUniformSky) << ill.reason;
  EXPECT_NE(ill.reason.find("BIC"), std::string::npos);
}

TEST(Estimator, StrongGradientSelectsGradientModel) {
  SyntheticLight L;
  L.gradient = 1.2;
  SyntheticOptions o;
  o.noise = 0.01;
  o.moment_lo = 0.3;
  o.moment_hi = 0.75;
  IlluminationEstimator est;
  // A model change must be supported over model_switch_frames frames: the
  // first frame publishes the uniform sky, the second the gradient.
  const auto first = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(first.model, LightModel::SunUniformSky) << first.reason;
  EXPECT_NE(first.reason.find("not yet supported"), std::string::npos) << first.reason;
  o.seed += 1;
  const auto ill = est.update(at_seconds(0.25), 1, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(ill.model, LightModel::SunGradientSky) << ill.reason;
  EXPECT_NEAR(ill.sky_gradient, 1.2, 0.2);
  expect_k_near(ill, L.k, 0.05);
}

TEST(Estimator, SkyModelIsStableOverFrames) {
  // Noisy frames of a uniform sky: the gradient in at most a fifth of them;
  // of a graded sky (brighter at the zenith): in at least half.
  for (double g : {0.0, 1.0}) {
    SyntheticLight L;
    L.gradient = g;
    SyntheticOptions o;
    o.noise = 0.04;
    o.count = 800;
    o.moment_lo = 0.3;
    o.moment_hi = 0.75;
    IlluminationEstimator est;
    int gradient = 0, n = 0;
    for (int i = 0; i < 20; ++i) {
      o.seed = 500 + i;
      const auto ill = est.update(at_seconds(i * 0.25), i, make_samples(L, o), sun_input(L), exposure());
      ASSERT_TRUE(ill.sun_present) << ill.reason;
      gradient += ill.model == LightModel::SunGradientSky ? 1 : 0;
      ++n;
    }
    if (g == 0.0)
      EXPECT_LE(gradient, n / 5);
    else
      EXPECT_GE(gradient, n / 2);
  }
}

TEST(Estimator, UncertaintyCoversTheTruthOverSyntheticScenes) {
  // Lights from a faint to a strong sun, noise from 1 to 5 %: the truth lies
  // within the published +-2 sigma in every channel in >= 90 % of the frames.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> K(0.8, 9.0), noise(0.01, 0.05);
  int inside = 0, n = 0;
  for (int scene = 0; scene < 6; ++scene) {
    SyntheticLight L;
    L.k = {K(rng), K(rng), K(rng)};
    SyntheticOptions o;
    o.noise = noise(rng);
    o.count = 600;
    IlluminationEstimator est;
    for (int i = 0; i < 12; ++i) {
      o.seed = 100 * scene + i;
      const auto ill = est.update(at_seconds(i * 0.25), i, make_samples(L, o), sun_input(L), exposure());
      ASSERT_TRUE(ill.sun_present) << ill.reason;
      bool all_in = true;
      for (int c = 0; c < 3; ++c)
        all_in = all_in && std::abs(ill.ratio_sun_over_sky[c] - L.k[c]) <= 2 * ill.ratio_uncertainty[c];
      inside += all_in ? 1 : 0;
      ++n;
    }
  }
  EXPECT_GE(static_cast<double>(inside) / n, 0.9);
}

TEST(Estimator, CloudStepIsFollowedWithinOneSecond) {
  // The sun drops to 30 % and to 55 % of its strength between two frames
  // 0.25 s apart: within 1 s the published k is within 10 % of the new one.
  for (double factor : {0.3, 0.55}) {
    SyntheticLight before, after;
    for (int c = 0; c < 3; ++c) after.k[c] = before.k[c] * factor;
    IlluminationEstimator est;
    SyntheticOptions o;
    o.count = 400;
    o.noise = 0.02;
    int i = 0;
    for (; i < 12; ++i) {
      o.seed = i;
      est.update(at_seconds(i * 0.25), i, make_samples(before, o), sun_input(before), exposure());
    }
    Illumination ill;
    for (int j = 0; j < 4; ++j, ++i) {
      o.seed = i;
      ill = est.update(at_seconds(i * 0.25), i, make_samples(after, o), sun_input(after), exposure());
    }
    expect_k_near(ill, after.k, 0.10);
  }
}

TEST(Estimator, GradientNotFittedWhenMomentsDoNotVary) {
  SyntheticLight L;
  L.gradient = 1.2;
  SyntheticOptions o;
  o.moment_lo = 0.6;
  o.moment_hi = 0.61;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(ill.model, LightModel::SunUniformSky) << ill.reason;
  EXPECT_NE(ill.reason.find("gradient not fitted"), std::string::npos) << ill.reason;
}

TEST(Estimator, NoSamplesGivesSkyOnly) {
  SyntheticLight L;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, {}, sun_input(L), exposure(0.5));
  EXPECT_TRUE(ill.valid);
  EXPECT_EQ(ill.model, LightModel::SkyOnly);
  EXPECT_FALSE(ill.sun_present);
  EXPECT_NE(ill.reason.find("no shadow samples"), std::string::npos) << ill.reason;
  EXPECT_GT(ill.sky_irradiance[1], 0.0);
  EXPECT_DOUBLE_EQ(ill.shadow_intensity, 0.0);
  expect_finite(ill);
}

TEST(Estimator, SunBelowHorizonGivesSkyOnly) {
  SyntheticLight L;
  IlluminationEstimator est;
  auto sun = sun_input(L);
  est.update(at_seconds(0), 0, make_samples(L, {}), sun, exposure());
  sun.direction_enu = {0.8, 0, -0.6};
  sun.above_horizon = false;
  const auto ill = est.update(at_seconds(0.1), 1, make_samples(L, {}), sun, exposure());
  EXPECT_EQ(ill.model, LightModel::SkyOnly);
  EXPECT_NE(ill.reason.find("below the horizon"), std::string::npos);
  for (float v : ill.sh_enu) EXPECT_TRUE(std::isfinite(v));
}

TEST(Estimator, NoEvidenceWithoutExposureIsNoEstimate) {
  SyntheticLight L;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, {}, sun_input(L), ExposureInput{});
  EXPECT_FALSE(ill.valid);
  EXPECT_EQ(ill.model, LightModel::None);
  EXPECT_FALSE(ill.reason.empty());
}

TEST(Estimator, HoldsStaleEstimateWithAge) {
  SyntheticLight L;
  IlluminationEstimator est;
  const auto first = est.update(at_seconds(10), 0, make_samples(L, {}), sun_input(L), exposure());
  ASSERT_TRUE(first.sun_present);
  EXPECT_FALSE(first.stale);
  const auto held = est.update(at_seconds(13.5), 1, {}, sun_input(L), exposure());
  EXPECT_TRUE(held.stale);
  EXPECT_NEAR(held.age_s, 3.5, 1e-9);
  EXPECT_EQ(held.model, first.model);
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(held.ratio_sun_over_sky[c], first.ratio_sun_over_sky[c]);
  EXPECT_EQ(held.frame_index, 1);
}

TEST(Estimator, CloudStepShowsWithinTwoSeconds) {
  SyntheticLight before, after;
  after.k = {1.0, 0.9, 0.8};  // a thin cloud: sun much weaker
  IlluminationEstimator est;
  SyntheticOptions o;
  o.count = 300;
  const double dt = 0.1;
  for (int i = 0; i < 30; ++i) {
    o.seed = i;
    est.update(at_seconds(i * dt), i, make_samples(before, o), sun_input(before), exposure());
  }
  Illumination ill;
  double t_switch = -1;
  for (int i = 30; i < 60; ++i) {
    o.seed = i;
    ill = est.update(at_seconds(i * dt), i, make_samples(after, o), sun_input(after), exposure());
    if (t_switch < 0 && std::abs(ill.ratio_sun_over_sky[1] / after.k[1] - 1) < 0.05) t_switch = (i - 30) * dt;
  }
  ASSERT_GE(t_switch, 0.0) << "never followed the step";
  EXPECT_LE(t_switch, 2.0);
  expect_k_near(ill, after.k, 0.03);
}

TEST(Estimator, LevelFollowsExposure) {
  SyntheticLight L;
  SyntheticOptions o;
  IlluminationEstimator est;
  const auto a = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure(1.0));
  o.exposure = 0.9;
  const auto b = est.update(at_seconds(0.1), 1, make_samples(L, o), sun_input(L), exposure(0.9));
  // The same surfaces 0.1 s later, the camera's gain lowered by 10 %.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(b.sky_irradiance[c] / a.sky_irradiance[c], 0.9, 0.01);
  // Also without an exposure level: the lit pixels alone set it.
  IlluminationEstimator est2;
  o.exposure = 1.0;
  const auto c1 = est2.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  IlluminationEstimator est3;
  o.exposure = 0.9;
  const auto c2 = est3.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  EXPECT_NEAR(c2.sky_irradiance[1] / c1.sky_irradiance[1], 0.9, 0.03);
}

TEST(Estimator, WhiteBalancedUpFacingSurfaceIsGrey) {
  SyntheticLight L;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, {}), sun_input(L), exposure());
  const double z = ill.sun_direction_enu[2];
  const double up0 = ill.sky_irradiance[0] + z * ill.sun_irradiance[0];
  for (int c = 1; c < 3; ++c)
    EXPECT_NEAR((ill.sky_irradiance[c] + z * ill.sun_irradiance[c]) / up0, 1.0, 1e-9);
}

TEST(Estimator, AlbedoPriorSetsLevel) {
  // Albedo uniform in [0.2, 0.3] and prior 0.25: the level is recovered (white balance off).
  SyntheticLight L;
  SyntheticOptions o;
  o.albedo_lo = 0.2;
  o.albedo_hi = 0.3;
  EstimatorConfig cfg;
  cfg.white_balance = false;
  IlluminationEstimator est(cfg);
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ill.sky_irradiance[c] / L.sky[c], 1.0, 0.06);
}

TEST(Estimator, IndirectLightRemovesBiasAndFixesLevel) {
  SyntheticLight L;
  SyntheticOptions with, without;
  with.indirect = without.indirect = true;
  with.noise = without.noise = 0.01;
  without.report_indirect = false;
  EstimatorConfig cfg;
  cfg.white_balance = false;
  IlluminationEstimator a(cfg), b(cfg);
  const auto ia = a.update(at_seconds(0), 0, make_samples(L, with), sun_input(L), ExposureInput{});
  const auto ib = b.update(at_seconds(0), 0, make_samples(L, without), sun_input(L), ExposureInput{});
  expect_k_near(ia, L.k, 0.03);
  // Ignoring G biases k low by well over the tolerance.
  for (int c = 0; c < 3; ++c) EXPECT_LT(ib.ratio_sun_over_sky[c] / L.k[c], 0.92);
  // The lines' intersection recovers the absolute level although the albedo
  // (0.1 .. 0.6) is far from the prior.
  EXPECT_NE(ia.reason.find("indirect-light lines"), std::string::npos) << ia.reason;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ia.sky_irradiance[c] / L.sky[c], 1.0, 0.08) << c;
}

// A light whose up-facing irradiance S (1 + s_z k) is grey: what a
// white-balanced camera sees (the estimator's white-balance assumption).
SyntheticLight white_balanced_light() {
  SyntheticLight L;
  const double sz = L.sun[2] / cv::norm(L.sun);
  for (int c = 0; c < 3; ++c) L.sky[c] = 1.5 / (1 + sz * L.k[c]);
  return L;
}

TEST(Estimator, DoubtfulLineLevelKeepsGAtTheAlbedoPriorsLevel) {
  // G is exact, but the plausibility check on the lines' level is made to
  // fail (max_indirect_share tiny). The estimate must not drop G (that biases
  // k low, as `without` shows) but use it at the albedo prior's level, which
  // is right here (every albedo is the prior's).
  const SyntheticLight L = white_balanced_light();
  SyntheticOptions o;
  o.indirect = true;
  o.albedo_lo = o.albedo_hi = 0.25;
  EstimatorConfig cfg;
  cfg.max_indirect_share = 1e-3;
  IlluminationEstimator est(cfg);
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  EXPECT_NE(ill.reason.find("G at the level of albedo 0.25 (the prior)"), std::string::npos) << ill.reason;
  expect_k_near(ill, L.k, 0.03);
  EstimatorConfig no_g = cfg;
  no_g.use_indirect = false;
  IlluminationEstimator without(no_g);
  const auto ib = without.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  for (int c = 0; c < 3; ++c) EXPECT_LT(ib.ratio_sun_over_sky[c] / L.k[c], 0.95) << c;
}

// G at a fixed level on a coloured ground (red albedo 1.4x, blue 0.7x the
// grey prior's): the prior sets only the luminance of the up-facing light,
// whose colour the white balance fixes, so the ground's colour does not move
// G's share of the shadowed light between channels. Per channel, the red S
// comes out 1.4x too high and G's red share too small (k_red low).
TEST(Estimator, FixedLevelGIsNotBiasedByTheGroundsColour) {
  const SyntheticLight L = white_balanced_light();
  SyntheticOptions o;
  o.indirect = true;
  o.indirect_fraction = 0.3;
  o.albedo_lo = o.albedo_hi = 0.25;
  o.albedo_tint = {1.4, 0.912, 0.7};  // luminance 1: the prior is right in luminance
  EstimatorConfig cfg;
  cfg.max_indirect_share = 1e-3;  // the lines' level is doubtful: G at a fixed level
  IlluminationEstimator est(cfg);
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  ASSERT_NE(ill.reason.find("G at the level of albedo 0.25 (the prior)"), std::string::npos) << ill.reason;
  expect_k_near(ill, L.k, 0.04);
  EstimatorConfig per_channel = cfg;
  per_channel.white_balance = false;  // the albedo prior per channel
  per_channel.sun_test_sigmas = 0;    // its blue k is too uncertain for the sun test: publish it anyway
  IlluminationEstimator tinted(per_channel);
  const auto ib = tinted.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  EXPECT_LT(ib.ratio_sun_over_sky[0] / L.k[0], 0.96) << ib.reason;
  EXPECT_GT(ib.ratio_sun_over_sky[2] / L.k[2], 1.02) << ib.reason;
}

// A doubtful line level whose albedo prior is wrong (true albedo 0.45, prior
// 0.25): G at the prior's level biases k (-40 %), the lines' own level much
// less (-7..-10 %), and the published uncertainty of the fixed-level fit
// reaches the lines' estimate (the bracket of G's level), where it was a
// few per cent without it.
TEST(Estimator, DoubtfulLineLevelIsInThePublishedUncertainty) {
  const SyntheticLight L = white_balanced_light();
  SyntheticOptions o;
  o.indirect = true;
  o.indirect_fraction = 0.4;
  o.albedo_lo = o.albedo_hi = 0.45;
  EstimatorConfig cfg;
  cfg.max_implied_albedo = 0.3;  // the lines' level (albedo 0.45) is doubtful: G at a fixed level
  IlluminationEstimator est(cfg);
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  ASSERT_NE(ill.reason.find("G at the level of albedo 0.25 (the prior)"), std::string::npos) << ill.reason;
  EstimatorConfig trusted = cfg;  // the same frame with the lines' own level
  trusted.max_implied_albedo = 1;
  IlluminationEstimator lines(trusted);
  const auto t = lines.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  ASSERT_EQ(t.reason.find("line level doubtful"), std::string::npos) << t.reason;
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(ill.ratio_sun_over_sky[c] / L.k[c], 0.8) << c;  // the prior's level biases k
    EXPECT_GT(t.ratio_sun_over_sky[c] / L.k[c], 0.85) << c;   // the lines' much less
    EXPECT_LE(std::abs(ill.ratio_sun_over_sky[c] - t.ratio_sun_over_sky[c]), 2 * ill.ratio_uncertainty[c])
        << c << ": " << ill.ratio_sun_over_sky[c] << " +- " << ill.ratio_uncertainty[c] << " vs "
        << t.ratio_sun_over_sky[c];
  }
}

TEST(Estimator, FixedLevelKCarriesTheAlbedosSpread) {
  // G at the prior's fixed level on a ground whose albedo (0.45) is not the
  // prior (0.25): k is low by G's under-claimed share. The albedo's spread
  // widens only the published sigma (never narrows it: here the lines'
  // bracket is the wider, so it is kept), k is the same as with the albedo
  // known exactly, and the truth is within 2 sigma.
  const SyntheticLight L = white_balanced_light();
  SyntheticOptions o;
  o.indirect = true;
  o.indirect_fraction = 0.4;
  o.albedo_lo = o.albedo_hi = 0.45;
  EstimatorConfig cfg;
  cfg.max_implied_albedo = 0.3;  // the lines' level is doubtful: G at a fixed level
  EstimatorConfig exact = cfg;
  exact.albedo_log_sigma = 0;
  IlluminationEstimator est(cfg), known(exact);
  for (int i = 0; i < 3; ++i) {
    o.seed = 40 + i;
    const auto samples = make_samples(L, o);
    const auto ill = est.update(at_seconds(0.25 * i), i, samples, sun_input(L), ExposureInput{});
    const auto ref = known.update(at_seconds(0.25 * i), i, samples, sun_input(L), ExposureInput{});
    ASSERT_NE(ill.reason.find("G at the level of albedo"), std::string::npos) << ill.reason;
    for (int c = 0; c < 3; ++c) {
      EXPECT_DOUBLE_EQ(ill.ratio_sun_over_sky[c], ref.ratio_sun_over_sky[c]) << c;
      EXPECT_GE(ill.ratio_uncertainty[c], ref.ratio_uncertainty[c]) << c;
      EXPECT_LE(std::abs(ill.ratio_sun_over_sky[c] - L.k[c]), 2 * ill.ratio_uncertainty[c]) << c;
    }
  }
}

TEST(Estimator, NoAlbedoSpreadWithoutAFixedLevel) {
  // No interreflection gathered (the ratio model) or G not borne out by the
  // pixels: k rests on no albedo, and its sigma is the same with or without
  // the albedo's spread.
  SyntheticLight L;
  for (const bool phantom : {false, true}) {
    SyntheticOptions o;
    o.phantom_indirect = phantom;
    o.indirect_fraction = 0.3;
    EstimatorConfig exact;
    exact.albedo_log_sigma = 0;
    IlluminationEstimator est, known(exact);
    const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
    const auto ref = known.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
    EXPECT_EQ(ill.reason.find("albedo's spread"), std::string::npos) << ill.reason;
    for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(ill.ratio_uncertainty[c], ref.ratio_uncertainty[c]) << c;
  }
}

TEST(Estimator, IndirectLightMustEarnItsPlace) {
  // The samples carry a gathered G, but the scene has no interreflection (as
  // `probeless synth` renders): the model with G fits worse, BIC drops it and
  // the ratio model's k is exact.
  SyntheticLight L;
  SyntheticOptions o;
  o.phantom_indirect = true;
  o.indirect_fraction = 0.3;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), ExposureInput{});
  EXPECT_NE(ill.reason.find("G not supported by the evidence"), std::string::npos) << ill.reason;
  expect_k_near(ill, L.k, 0.03);
}

TEST(Estimator, HalfTheVotesAdversarial) {
  SyntheticLight L, wrong;
  wrong.k = {0.3, 0.3, 0.3};
  SyntheticOptions o;
  o.count = 1000;
  auto good = make_samples(L, o);
  std::mt19937 rng(5);
  std::vector<ShadowSample> bad;
  for (int i = 0; i < 900; ++i) {  // scattered wrong ratios, no common peak
    o.seed = 100 + i;
    o.count = 1;
    SyntheticLight w = wrong;
    const double f = std::exp(std::uniform_real_distribution<double>(-2, 2)(rng));
    w.k = {L.k[0] * f, L.k[1] * f * 1.3, L.k[2] * f * 0.7};
    auto s = make_samples(w, o);
    bad.push_back(s[0]);
  }
  good.insert(good.end(), bad.begin(), bad.end());
  std::shuffle(good.begin(), good.end(), rng);
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, good, sun_input(L), exposure());
  expect_k_near(ill, L.k, 0.03);
  EXPECT_LT(ill.inliers, ill.votes);
}

TEST(Estimator, SingleAndIdenticalVotes) {
  SyntheticLight L;
  SyntheticOptions o;
  o.count = 1;
  o.noise = 0;
  IlluminationEstimator one;
  const auto a = one.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(a.model, LightModel::SkyOnly) << "a single vote is not consistent evidence";
  expect_finite(a);
  const auto s = make_samples(L, o);
  std::vector<ShadowSample> same(200, s[0]);
  IlluminationEstimator many;
  const auto b = many.update(at_seconds(0), 0, same, sun_input(L), exposure());
  expect_k_near(b, L.k, 0.01);
  expect_finite(b);
}

TEST(Estimator, NonFiniteAndExtremeInputs) {
  SyntheticLight L;
  auto samples = make_samples(L, {});
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<ShadowSample> junk;
  for (int i = 0; i < 50; ++i) {
    ShadowSample s = samples[i];
    switch (i % 10) {
      case 0:
        s.lit[1] = nan;
        break;
      case 1:
        s.shadow[2] = inf;
        break;
      case 2:
        s.normal_world = {0, 0, 0};
        break;
      case 3:
        s.vsky_lit = nan;
        break;
      case 4:
        s.vsky_shadowed = 0;
        break;
      case 5:
        s.lit = {1, 1, 1};
        break;  // saturated
      case 6:
        s.shadow = {0, 0, 0};
        break;  // black: r -> 0
      case 7:
        s.shadow = s.lit;
        break;  // r -> 1
      case 8:
        s.normal_world = {0.4036f, 0.6747f, 0};
        break;  // grazing: n.s = 0
      case 9:
        s.indirect_lit = {nan, 1, 1};
        s.sky_moment_lit = inf;
        break;
    }
    junk.push_back(s);
  }
  IlluminationEstimator only_junk;
  std::vector<ShadowSample> unusable;
  for (int i = 0; i < 50; ++i)
    if (i % 10 != 9) unusable.push_back(junk[i]);  // case 9 is usable: optional fields are ignored
  const auto a = only_junk.update(at_seconds(0), 0, unusable, sun_input(L), exposure());
  expect_finite(a);
  EXPECT_FALSE(a.sun_present);
  EXPECT_NE(a.reason.find("none usable"), std::string::npos) << a.reason;
  samples.insert(samples.end(), junk.begin(), junk.end());
  IlluminationEstimator mixed;
  const auto b = mixed.update(at_seconds(0), 0, samples, sun_input(L), exposure());
  expect_k_near(b, L.k, 0.03);
  expect_finite(b);
  // A non-finite sun direction or exposure.
  SunInput bad_sun = sun_input(L);
  bad_sun.direction_enu = {NAN, 0, 1};
  const auto c = mixed.update(at_seconds(0.1), 1, samples, bad_sun, exposure(NAN));
  EXPECT_FALSE(c.valid);
  EXPECT_NE(c.reason.find("sun direction"), std::string::npos);
}

TEST(Estimator, SunAtTheHorizonAndLowSky) {
  SyntheticLight L;
  L.sun = {0.999, 0, 0.045};  // 2.6 deg elevation
  SyntheticOptions o;
  auto samples = make_samples(L, o);
  for (auto& s : samples) s.vsky_lit = s.vsky_shadowed = 0.05f;  // deep courtyard
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, samples, sun_input(L), exposure());
  expect_finite(ill);
  // V_sky is wrong for the generated pixels, so k is not the truth; only finiteness matters here.
  EXPECT_TRUE(ill.valid);
}

TEST(Estimator, SunDirectionInCameraFrame) {
  SyntheticLight L;
  SunInput sun = sun_input(L);
  sun.R_world_from_camera = cv::Matx33d(0.944867611, 0.14834857, -0.29192102, 0.32745257, -0.428061277,
                                        0.842340946, 0.0, -0.891490996, -0.453038365);
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, {}), sun, exposure());
  const cv::Vec3d back = sun.R_world_from_camera * ill.sun_direction_camera;
  EXPECT_LT(cv::norm(back - sun.direction_enu), 1e-6);  // R is given to 9 digits
}

TEST(Estimator, RobustRefinementOffStillEstimates) {
  SyntheticLight L;
  EstimatorConfig cfg;
  cfg.robust_refinement = false;
  IlluminationEstimator est(cfg);
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, {}), sun_input(L), exposure());
  expect_k_near(ill, L.k, 0.03);  // the vote alone: within a bin
}

TEST(Estimator, BroadPeakOfANoisySunIsStillASun) {
  // 15 % pixel noise: per channel the log ratio scatters by ~0.2, so a fixed
  // 0.12 tolerance on all three channels keeps under a tenth of the samples.
  SyntheticLight L;
  SyntheticOptions o;
  o.noise = 0.15;
  o.count = 3000;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  expect_k_near(ill, L.k, 0.1);
  EXPECT_NE(ill.reason.find("widened"), std::string::npos) << ill.reason;
  // Narrow noise keeps the configured tolerance.
  o.noise = 0.01;
  IlluminationEstimator quiet;
  const auto q = quiet.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(q.reason.find("widened"), std::string::npos) << q.reason;
}

// Open issue (docs/estimator.md): a G too large by a constant factor is absorbed
// by a larger fitted level S, so the plausibility checks do not catch it yet and
// k over-corrects (+35 % here), as on courtyard-demo with the current G.
TEST(Estimator, DISABLED_ImplausibleIndirectLightFallsBackToTheRatioVote) {
  SyntheticLight L;
  SyntheticOptions o;
  o.indirect = true;
  o.noise = 0.01;
  auto samples = make_samples(L, o);
  // The gathered G is wrong by a factor 8 (far larger than the sky term).
  for (auto& s : samples) s.indirect_lit *= 8.0f, s.indirect_shadowed *= 8.0f;
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, samples, sun_input(L), exposure());
  ASSERT_TRUE(ill.sun_present) << ill.reason;
  EXPECT_NE(ill.reason.find("indirect light unreliable"), std::string::npos) << ill.reason;
  // The ratio vote ignores G: biased low by the interreflection, but not wild.
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(ill.ratio_sun_over_sky[c], L.k[c]) << c;
    EXPECT_GT(ill.ratio_sun_over_sky[c], 0.6 * L.k[c]) << c;
  }
  // The right G is used (no fallback) and removes the bias.
  IlluminationEstimator good;
  const auto g = good.update(at_seconds(0), 0, make_samples(L, o), sun_input(L), exposure());
  EXPECT_EQ(g.reason.find("unreliable"), std::string::npos) << g.reason;
  expect_k_near(g, L.k, 0.03);
}

// Open issue: samples without G share the level parameters' fit with those
// with G; a third of them missing G still biases k beyond 4 %.
TEST(Estimator, DISABLED_MissingIndirectLightOnSomeSamples) {
  SyntheticLight L;
  SyntheticOptions o;
  o.indirect = true;
  auto samples = make_samples(L, o);
  for (std::size_t i = 0; i < samples.size(); i += 3) samples[i].indirect_lit[1] = NAN;  // a third without G
  IlluminationEstimator est;
  const auto ill = est.update(at_seconds(0), 0, samples, sun_input(L), exposure());
  expect_k_near(ill, L.k, 0.04);
  expect_finite(ill);
}

}  // namespace
}  // namespace probeless
