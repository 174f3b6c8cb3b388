// Sun or no sun, uniform or gradient sky, on synthetic skies of known shape.
#include "estimate/sky_fit.hpp"
#include "frame_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

using test::FrameFixture;
using test::SyntheticLight;
using test::SyntheticOptions;

TEST(SkyFit, MomentSpreadIsTheStdOfMOverV) {
  std::vector<Sample> s(4);
  std::vector<const Sample*> v;
  for (int i = 0; i < 4; ++i) {
    s[i].has_moment = true;
    s[i].v_lit = s[i].v_shadow = 0.5;
    s[i].m_lit = s[i].m_shadow = i % 2 ? 0.3 : 0.2;  // M / V = 0.6 or 0.4
    v.push_back(&s[i]);
  }
  EXPECT_NEAR(moment_spread(v), 0.1, 1e-12);  // 8 values: 4 of 0.6, 4 of 0.4
  v.pop_back();
  EXPECT_EQ(moment_spread(v), 0.0);  // 6 values: too few to say
}

TEST(SkyFit, HiddenSkySpreadIsTheStdOfTheOccludedViewFactor) {
  std::vector<Sample> s(8);
  std::vector<const Sample*> v;
  for (int i = 0; i < 8; ++i) {
    s[i].v_lit = 0.9;
    s[i].v_shadow = i % 2 ? 0.8 : 0.86;  // hides 0.1 or 0.04
    v.push_back(&s[i]);
  }
  EXPECT_NEAR(hidden_sky_spread(v), 0.03, 1e-12);
  s[0].v_shadow = 0.95;  // more sky in shadow than lit: nothing hidden (0), not -0.05
  EXPECT_NEAR(hidden_sky(s[0]), 0.0, 1e-15);
  v.pop_back();
  EXPECT_EQ(hidden_sky_spread(v), 0.0);  // 7 samples: too few to say
}

Attempt refined_ratio(const FrameContext& ctx) {
  Attempt a = vote_attempt(ctx, false);
  EXPECT_TRUE(a.ok) << a.why;
  return a;
}

TEST(SkyFit, AUniformSkyStaysUniform) {
  const SyntheticLight light;
  FrameFixture f(light, SyntheticOptions{});
  const FrameContext ctx = f.context();
  const Attempt a = refined_ratio(ctx);
  SkyModelChoice choice;
  for (int frame = 0; frame < 3; ++frame) {
    const SkyFit s = choose_sky(ctx, a, choice);
    ASSERT_TRUE(s.sun) << s.why;
    EXPECT_EQ(s.model, LightModel::SunUniformSky) << s.why;
  }
}

TEST(SkyFit, AGradientSkyIsChosenAfterTheSwitchFrames) {
  SyntheticLight light;
  light.gradient = 1.2;
  SyntheticOptions o;
  o.moment_lo = 0.3;
  o.moment_hi = 0.9;
  FrameFixture f(light, o);
  const FrameContext ctx = f.context();
  const Attempt a = refined_ratio(ctx);
  SkyModelChoice choice;
  const SkyFit first = choose_sky(ctx, a, choice);
  EXPECT_EQ(first.model, LightModel::SunUniformSky);  // one frame is not enough
  EXPECT_NE(first.why.find("not yet supported"), std::string::npos) << first.why;
  const SkyFit second = choose_sky(ctx, a, choice);
  ASSERT_EQ(second.model, LightModel::SunGradientSky) << second.why;
  EXPECT_NEAR(second.best.params.g, light.gradient, 0.15);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(second.best.params.log_k[c]) / light.k[c], 1, 0.03) << c;
}

// A clear sky's aureole: the occluder, between the shadow and the sun, hides
// sky twice as bright as the mean. The ratio model reads the missing light as
// sun (k high); the circumsolar term explains it and wins the BIC.
TEST(SkyFit, ACircumsolarSkyIsChosenAndItsExcessFitted) {
  SyntheticLight light;
  light.circumsolar = 1.0;
  SyntheticOptions o;
  o.moment_lo = o.moment_hi = 0.5;  // no elevation gradient to identify
  FrameFixture f(light, o);
  const FrameContext ctx = f.context();
  const Attempt a = refined_ratio(ctx);
  SkyModelChoice choice;
  const SkyFit first = choose_sky(ctx, a, choice);
  EXPECT_EQ(first.model, LightModel::SunUniformSky);  // one frame is not enough
  const SkyFit second = choose_sky(ctx, a, choice);
  ASSERT_EQ(second.model, LightModel::SunGradientSky) << second.why;
  EXPECT_NEAR(second.best.params.h, light.circumsolar, 0.15) << second.why;
  EXPECT_EQ(second.best.params.g, 0.0);  // the gradient was not identifiable, so not fitted
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(second.best.params.log_k[c]) / light.k[c], 1, 0.03) << c;
  // The uniform fit on the same samples is biased high: the hidden bright sky counts as sun.
  for (int c = 0; c < 3; ++c) EXPECT_GT(std::exp(a.uni.params.log_k[c]) / light.k[c], 1.02) << c;
}

// The same samples under a uniform sky: the circumsolar term is fitted (the
// occluder hides sky) but buys nothing, and the uniform sky stays published.
TEST(SkyFit, TheCircumsolarTermIsOffUnderAUniformSky) {
  SyntheticOptions o;
  o.moment_lo = o.moment_hi = 0.5;
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    o.seed = seed;
    FrameFixture f(SyntheticLight{}, o);
    const FrameContext ctx = f.context();
    const Attempt a = refined_ratio(ctx);
    SkyModelChoice choice;
    for (int frame = 0; frame < 3; ++frame) {
      const SkyFit s = choose_sky(ctx, a, choice);
      EXPECT_EQ(s.model, LightModel::SunUniformSky) << seed << ": " << s.why;
      EXPECT_NE(s.why.find("h = "), std::string::npos) << s.why;  // it was fitted
    }
  }
}

// The shadow loses less light than the occlusion says (h = -0.5: the occluder
// hides half the sky its V_lit - V_shadow claims, as the public scenes fit):
// the BIC would take h, but a sky darker around the sun is no sky, and the
// uniform sky stays published.
TEST(SkyFit, ANegativeCircumsolarExcessIsNoSky) {
  SyntheticLight light;
  light.circumsolar = -0.5;
  SyntheticOptions o;
  o.moment_lo = o.moment_hi = 0.5;
  FrameFixture f(light, o);
  const FrameContext ctx = f.context();
  const Attempt a = refined_ratio(ctx);
  SkyModelChoice choice;
  for (int frame = 0; frame < 3; ++frame) {
    const SkyFit s = choose_sky(ctx, a, choice);
    EXPECT_EQ(s.model, LightModel::SunUniformSky) << s.why;
    EXPECT_NE(s.why.find("is no brightening"), std::string::npos) << s.why;
    // Judged by one Gauss-Newton step from the uniform sky: h is not fitted.
    EXPECT_NE(s.why.find("not fitted) is no brightening"), std::string::npos) << s.why;
  }
}

// Under a uniform sky h is 0 up to noise: where one Gauss-Newton step from
// the uniform solution does not brighten, h is not fitted (and the uniform sky
// stays); where it does, h is fitted. Over the seeds both happen.
TEST(SkyFit, AUniformSkySkipsTheCircumsolarFitWhereItsStepDoesNotBrighten) {
  SyntheticOptions o;
  o.moment_lo = o.moment_hi = 0.5;
  int skipped = 0, fitted = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    o.seed = seed;
    FrameFixture f(SyntheticLight{}, o);
    const FrameContext ctx = f.context();
    const Attempt a = refined_ratio(ctx);
    SkyModelChoice choice;
    const SkyFit s = choose_sky(ctx, a, choice);
    EXPECT_EQ(s.model, LightModel::SunUniformSky) << seed << ": " << s.why;
    // choose_sky's own fit_set: the chosen attempt's inliers, strided.
    const FitOptions fo = fit_options(ctx, a.inliers, a.uni.params, a.lines, a.fixed_level);
    const CircumsolarStep step = circumsolar_step(ctx.buffers.fit_set, a.uni.params, fo);
    ASSERT_TRUE(step.ok) << seed;
    const bool skip = s.why.find("not fitted) is no brightening") != std::string::npos;
    EXPECT_EQ(skip, !(step.h > 0)) << seed << ": step " << step.h << "; " << s.why;
    (skip ? skipped : fitted) += 1;
  }
  EXPECT_GT(skipped, 0);
  EXPECT_GT(fitted, 0);
}

TEST(SkyFit, ConstantMomentsSkipTheGradient) {
  SyntheticOptions o;
  o.moment_lo = o.moment_hi = 0.5;
  FrameFixture f(SyntheticLight{}, o);
  const FrameContext ctx = f.context();
  SkyModelChoice choice;
  const SkyFit s = choose_sky(ctx, refined_ratio(ctx), choice);
  EXPECT_EQ(s.model, LightModel::SunUniformSky);
  EXPECT_NE(s.why.find("gradient not fitted"), std::string::npos) << s.why;
  EXPECT_EQ(s.best.params.g, 0.0);
}

TEST(SkyFit, NoHiddenSkyAndConstantMomentsFitNoNonUniformSky) {
  SyntheticOptions o;
  o.moment_lo = o.moment_hi = 0.5;
  o.hidden_fraction = 0;  // an occluder that hides no sky
  FrameFixture f(SyntheticLight{}, o);
  const FrameContext ctx = f.context();
  SkyModelChoice choice;
  const SkyFit s = choose_sky(ctx, refined_ratio(ctx), choice);
  EXPECT_EQ(s.model, LightModel::SunUniformSky);
  EXPECT_NE(s.why.find("circumsolar term not fitted"), std::string::npos) << s.why;
  for (double v : s.model_var) EXPECT_EQ(v, 0.0);
}

TEST(SkyFit, NoSunWhenTheSunExplainsNothingBeyondNoise) {
  // k = 0.0005: the "shadow" is within the 1 % noise of the lit pixel, so the
  // sky-only model fits as well and its three fewer parameters win.
  SyntheticLight light;
  light.k = {0.0005, 0.0005, 0.0005};
  FrameFixture f(light, SyntheticOptions{});
  ASSERT_GT(f.candidates.size(), 100u);
  const FrameContext ctx = f.context();
  Attempt a;
  a.ok = true;
  a.tol = f.cfg.max_inlier_log_tol;
  a.inliers = f.candidates;
  a.uni.params.indirect = false;
  for (int c = 0; c < 3; ++c) a.uni.params.log_k[c] = std::log(light.k[c]);
  SkyModelChoice choice;
  const SkyFit s = choose_sky(ctx, a, choice);
  EXPECT_FALSE(s.sun) << s.why;
  EXPECT_NE(s.why.find("BIC prefers no sun"), std::string::npos);
  // The same samples with a clear sun: the sun model wins.
  SyntheticLight sunny;
  FrameFixture g(sunny, SyntheticOptions{});
  const FrameContext sunny_ctx = g.context();
  EXPECT_TRUE(choose_sky(sunny_ctx, vote_attempt(sunny_ctx, false), choice).sun);
}

}  // namespace
}  // namespace probeless::estimate_detail
