// The published sigma of log k: the fit's (or the filter's) plus the systematic terms.
#include "estimate/published_sigma.hpp"
#include "frame_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

using test::FrameFixture;
using test::SyntheticLight;
using test::SyntheticOptions;

FitResult fit_with(std::array<double, 3> log_k, std::array<double, 3> sigma) {
  FitResult r;
  r.ok = true;
  r.params.log_k = log_k;
  r.sigma_log_k = sigma;
  return r;
}

TEST(PublishedSigma, WithoutTheFilterTheTermsAddInQuadrature) {
  EstimatorConfig cfg;
  cfg.filter_ratio = false;
  cfg.vsky_rel_sigma = 0.08;
  FrameFixture f(SyntheticLight{}, SyntheticOptions{}, cfg);
  RatioFilter filter;
  FitResult best = fit_with({1, 0.9, 0.7}, {0.03, 0.04, NAN});
  std::string why;
  const auto sigma = filter_ratio(f.context(), filter, best, {0.0009, 0, 0.0016}, why);
  EXPECT_NEAR(sigma[0], std::sqrt(0.0009 + 0.0009 + 0.0064), 1e-12);
  EXPECT_NEAR(sigma[1], std::sqrt(0.0016 + 0.0064), 1e-12);
  // No fit sigma: one vote bin.
  const double bin = f.window.k_axis().width();
  EXPECT_NEAR(sigma[2], std::sqrt(bin * bin + 0.0016 + 0.0064), 1e-12);
  EXPECT_EQ(best.params.log_k[0], 1.0);  // unfiltered
  EXPECT_TRUE(why.empty());
  EXPECT_FALSE(filter.active());
}

TEST(PublishedSigma, TheFilterAveragesSteadyFramesAndFollowsAStep) {
  EstimatorConfig cfg;
  cfg.vsky_rel_sigma = 0;
  FrameFixture f(SyntheticLight{}, SyntheticOptions{}, cfg);
  RatioFilter filter;
  std::string why;
  std::array<double, 3> first{};
  for (int frame = 0; frame < 20; ++frame) {
    f.t = TimePoint{} + std::chrono::milliseconds(100 * frame);
    FitResult best = fit_with({1, 1, 1}, {0.05, 0.05, 0.05});
    const auto sigma = filter_ratio(f.context(), filter, best, {}, why);
    if (frame == 0) first = sigma;
    EXPECT_NEAR(best.params.log_k[0], 1.0, 1e-9);
  }
  FitResult steady = fit_with({1, 1, 1}, {0.05, 0.05, 0.05});
  f.t += std::chrono::milliseconds(100);
  const auto sigma = filter_ratio(f.context(), filter, steady, {}, why);
  EXPECT_LT(sigma[0], first[0]);  // frames combined: narrower than one frame's fit
  EXPECT_TRUE(why.empty());
  // A cloud: log k falls by 0.7 (k to 50 %), far beyond the spread.
  FitResult step = fit_with({0.3, 0.3, 0.3}, {0.05, 0.05, 0.05});
  f.t += std::chrono::milliseconds(100);
  filter_ratio(f.context(), filter, step, {}, why);
  EXPECT_NEAR(step.params.log_k[0], 0.3, 0.05);
  EXPECT_NE(why.find("k changed"), std::string::npos);
}

TEST(PublishedSigma, AlternatingFitsWidenItUnlessTheSystematicTermsAlreadyDo) {
  // Fits that alternate by 0.3 in log k with a sigma of 0.02 each: the
  // innovations show the alternation, the fits' own sigma does not.
  EstimatorConfig cfg;
  cfg.vsky_rel_sigma = 0;
  FrameFixture f(SyntheticLight{}, SyntheticOptions{}, cfg);
  const auto last_sigma = [&](double systematic_var, double jump) {
    RatioFilter filter;
    std::string why;
    std::array<double, 3> sigma{};
    for (int frame = 0; frame < 12; ++frame) {
      f.t = TimePoint{} + std::chrono::milliseconds(250 * frame);
      const double z = frame % 2 ? 1 + jump : 1;
      FitResult best = fit_with({z, z, z}, {0.02, 0.02, 0.02});
      sigma = filter_ratio(f.context(), filter, best, {systematic_var, systematic_var, systematic_var}, why);
    }
    return sigma[1];
  };
  EXPECT_GT(last_sigma(0, 0.3), 3 * last_sigma(0, 0));
  EXPECT_GT(last_sigma(0, 0.3), 0.1);
  // Systematic terms that state the alternation's spread beforehand: kept as they are.
  EXPECT_NEAR(last_sigma(0.09, 0.3), last_sigma(0.09, 0), 0.02);
}

}  // namespace
}  // namespace probeless::estimate_detail
