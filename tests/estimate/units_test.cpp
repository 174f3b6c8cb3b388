// The estimator's building blocks: sample screening, the accumulators, the
// refinement, the level and the published output.
#include "estimate/accumulator.hpp"
#include "estimate/level.hpp"
#include "estimate/output.hpp"
#include "estimate/refine.hpp"
#include "synthetic_samples.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace probeless::estimate_detail {
namespace {

std::vector<Sample> prepared(const test::SyntheticLight& L, const test::SyntheticOptions& o) {
  std::vector<Sample> out;
  const EstimatorConfig cfg;
  for (const auto& s : test::make_samples(L, o)) {
    Sample p;
    if (prepare_sample(s, L.sun / cv::norm(L.sun), 1.0, cfg, p) == Reject::None) out.push_back(p);
  }
  return out;
}

TEST(SampleModel, RatioKIsThePaperFormula) {
  ShadowSample s;
  s.lit = {0.5f, 0.5f, 0.5f};
  s.shadow = {0.1f, 0.2f, 0.25f};
  s.normal_world = {0, 0, 1};
  s.vsky_lit = s.vsky_shadowed = 0.8f;
  Sample p;
  ASSERT_EQ(prepare_sample(s, {0, 0, 1}, 1.0, {}, p), Reject::None);
  for (int c = 0; c < 3; ++c) {
    const double r = s.shadow[c] / s.lit[c];
    EXPECT_NEAR(ratio_k(p, c), 0.8 * (1 - r) / r, 1e-6);
  }
}

TEST(SampleModel, ScreensBadInput) {
  ShadowSample s;
  s.lit = {0.5f, 0.5f, 0.5f};
  s.shadow = {0.1f, 0.2f, 0.25f};
  s.normal_world = {0, 0, 1};
  Sample p;
  const EstimatorConfig cfg;
  auto with = [&](auto f) {
    ShadowSample t = s;
    f(t);
    return prepare_sample(t, {0, 0, 1}, 1.0, cfg, p);
  };
  EXPECT_EQ(with([](ShadowSample& t) { t.lit[0] = NAN; }), Reject::NonFinite);
  EXPECT_EQ(with([](ShadowSample& t) { t.normal_world = {0, 0, 0}; }), Reject::BadNormal);
  EXPECT_EQ(with([](ShadowSample& t) { t.normal_world = {1, 0, 0}; }), Reject::Grazing);
  EXPECT_EQ(with([](ShadowSample& t) { t.vsky_shadowed = 0; }), Reject::LowSky);
  EXPECT_EQ(with([](ShadowSample& t) { t.shadow[1] = 0; }), Reject::Dark);
  EXPECT_EQ(with([](ShadowSample& t) { t.lit[2] = 1; }), Reject::Saturated);
  EXPECT_EQ(with([](ShadowSample& t) { t.shadow = t.lit; }), Reject::RatioOutOfRange);
  EXPECT_EQ(with([](ShadowSample& t) { t.indirect_lit = {NAN, 0, 0}; }), Reject::None);
  EXPECT_FALSE(p.has_indirect);
}

TEST(Accumulator, RatioPeakAtTheTruth) {
  test::SyntheticLight L;
  test::SyntheticOptions o;
  o.noise = 0.01;
  const auto s = prepared(L, o);
  const EstimatorConfig cfg;
  const LogAxis axis(cfg.k_min, cfg.k_max, cfg.ratio_bins);
  Histograms h;
  h.clear(cfg.ratio_bins);
  vote_ratio(s, axis, h);
  for (int c = 0; c < 3; ++c) {
    const Peak p = find_peak_1d(h.channel(c), axis);
    ASSERT_TRUE(p.found);
    EXPECT_NEAR(std::log(p.k / L.k[c]), 0, axis.width());
  }
  Histograms empty;
  empty.clear(cfg.ratio_bins);
  EXPECT_FALSE(find_peak_1d(empty.channel(0), axis).found);
}

TEST(Accumulator, LinePeakNearTheTruth) {
  test::SyntheticLight L;
  test::SyntheticOptions o;
  o.indirect = true;
  o.noise = 0.0;
  const auto s = prepared(L, o);
  const EstimatorConfig cfg;
  const LogAxis ka(cfg.k_min, cfg.k_max, cfg.line_k_bins), sa(cfg.s_min, cfg.s_max, cfg.line_s_bins);
  Histograms h;
  h.clear(cfg.line_k_bins * cfg.line_s_bins);
  vote_lines(s, ka, sa, h);
  for (int c = 0; c < 3; ++c) {
    const Peak p = find_peak_2d(h.channel(c), ka, sa);
    ASSERT_TRUE(p.found);
    EXPECT_NEAR(std::log(p.k / L.k[c]), 0, 2 * ka.width());
    EXPECT_NEAR(std::log(p.s / L.sky[c]), 0, 3 * sa.width());
  }
}

TEST(Refine, RecoversKAndBicPrefersTheTrueModel) {
  test::SyntheticLight L;
  test::SyntheticOptions o;
  o.noise = 0.02;
  auto s = prepared(L, o);
  std::vector<const Sample*> ptr;
  for (auto& x : s) ptr.push_back(&x);
  ModelParams init;
  for (int c = 0; c < 3; ++c) init.log_k[c] = std::log(L.k[c]) + 0.1;
  FitOptions fo;
  const FitResult r = refine_fit(ptr, init, fo);
  ASSERT_TRUE(r.ok);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(std::exp(r.params.log_k[c]) / L.k[c], 1, 0.01);
    EXPECT_GT(r.sigma_log_k[c], 0);
    EXPECT_LT(r.sigma_log_k[c], 0.01);
  }
  EXPECT_LT(robust_bic(ptr, r.params, LightModel::SunUniformSky, 3, 0.12),
            robust_bic(ptr, r.params, LightModel::SkyOnly, 0, 0.12));
  EXPECT_FALSE(refine_fit({}, init, fo).ok);
}

TEST(Level, AlbedoPriorAndWhiteBalance) {
  test::SyntheticLight L;
  test::SyntheticOptions o;
  o.albedo_lo = o.albedo_hi = 0.25;
  o.noise = 0;
  auto s = prepared(L, o);
  std::vector<const Sample*> ptr;
  for (auto& x : s) ptr.push_back(&x);
  ModelParams p;
  for (int c = 0; c < 3; ++c) p.log_k[c] = std::log(L.k[c]);
  const auto S = albedo_prior_level(ptr, p, LightModel::SunUniformSky, 0.25);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(S[c] / L.sky[c], 1, 1e-5);
  const auto wb = white_balanced(S, {L.k[0], L.k[1], L.k[2]}, 0.6);
  for (int c = 1; c < 3; ++c) EXPECT_NEAR(wb[c] * (1 + 0.6 * L.k[c]), wb[0] * (1 + 0.6 * L.k[0]), 1e-9);
}

TEST(Output, RadiancesShadowIntensityAndModelNames) {
  EstimateState st;
  st.model = LightModel::SunUniformSky;
  st.sky_rel = {1, 1, 1};
  st.k = {2, 2, 2};
  const cv::Vec3d s(0, 0.6, 0.8);
  SunInput sun;
  sun.direction_enu = s;
  sun.above_horizon = true;
  const auto ill = make_illumination(st, sun, s, 0.5, TimePoint{}, 3, {});
  EXPECT_DOUBLE_EQ(ill.sky_irradiance[0], 0.5);
  EXPECT_DOUBLE_EQ(ill.sun_irradiance[0], 1.0);
  EXPECT_NEAR(ill.sky_radiance[0], 0.5 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(sun_solid_angle_sr(), 6.7195e-5, 1e-8);
  EXPECT_NEAR(ill.sun_radiance[0], 1.0 / sun_solid_angle_sr(), 1e-6);
  EXPECT_NEAR(ill.shadow_intensity, 0.8 / (0.5 + 0.8), 1e-12);
  EXPECT_NEAR(shadow_intensity({1, 1, 1}, {5, 5, 5}, {0.8, 0, -0.6}), 0.0, 1e-12);
  EXPECT_STREQ(to_string(LightModel::SunGradientSky), "sun_gradient_sky");
  EXPECT_STREQ(to_string(LightModel::SkyOnly), "sky_only");
}

}  // namespace
}  // namespace probeless::estimate_detail
