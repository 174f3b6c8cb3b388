// The Kalman filter on log k: noise reduction, step response, change test,
// restarts and the calibration of its uncertainty.
#include "estimate/ratio_filter.hpp"

#include "synthetic_samples.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace probeless {
namespace {

using estimate_detail::RatioFilter;
using estimate_detail::RatioFilterOutput;
using estimate_detail::RatioFilterParams;
using test::at_seconds;

constexpr double kDt = 0.25;  // the public recordings' frame interval
const std::array<double, 3> kNoSystematic{};

std::array<double, 3> all(double v) { return {v, v, v}; }

// A measurement stream as the estimator's window produces it: each frame adds
// samples of noise sigma_frame, and the fit is their mean weighted
// exp(-age / tau) over the window, so consecutive fits share most samples.
struct WindowedMeasurements {
  double tau = 0.5, sigma_frame = 0.05;
  std::mt19937 rng{7};
  std::vector<double> frames;  // per-frame sample means of log k
  double next(double truth, double& sigma) {
    frames.push_back(truth + sigma_frame * std::normal_distribution<double>(0, 1)(rng));
    double sw = 0, swz = 0, sw2 = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const double age = (frames.size() - 1 - i) * kDt;
      if (age > 2.0) continue;
      const double w = std::exp(-age / tau);
      sw += w, swz += w * frames[i], sw2 += w * w;
    }
    sigma = sigma_frame * std::sqrt(sw2) / sw;  // the fit's own (correct) uncertainty
    return swz / sw;
  }
};

TEST(RatioFilter, FirstMeasurementIsTakenAsItIs) {
  RatioFilter f;
  const RatioFilterOutput o = f.update(at_seconds(0), {1.0, 2.0, 3.0}, all(0.1), kNoSystematic, {});
  EXPECT_TRUE(o.restarted);
  EXPECT_DOUBLE_EQ(o.log_k[1], 2.0);
  EXPECT_DOUBLE_EQ(o.sigma_log_k[2], 0.1);
}

TEST(RatioFilter, NoiseOfIndependentFramesFalls) {
  // Independent frames of sigma 0.05: the filtered estimate scatters less.
  RatioFilter f;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0, 1);
  double raw2 = 0, filt2 = 0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    const double z = 0.05 * n01(rng);
    const RatioFilterOutput o = f.update(at_seconds(i * kDt), all(z), all(0.05), kNoSystematic, {});
    if (i < 20) continue;
    raw2 += z * z, filt2 += o.log_k[0] * o.log_k[0], ++n;
  }
  EXPECT_LT(std::sqrt(filt2 / n), 0.8 * std::sqrt(raw2 / n));
}

TEST(RatioFilter, UncertaintyCoversTheTruthOfWindowedFits) {
  // The fits share samples across frames; the filter must not count them
  // again: the truth lies within +-2 sigma in about 95 % of the frames.
  for (double sigma_frame : {0.02, 0.05, 0.1}) {
    WindowedMeasurements m;
    m.sigma_frame = sigma_frame;
    RatioFilter f;
    int inside = 0, n = 0;
    double err2 = 0, sigma2 = 0, raw2 = 0;
    for (int i = 0; i < 2000; ++i) {
      double s = 0;
      const double z = m.next(1.5, s);
      const RatioFilterOutput o = f.update(at_seconds(i * kDt), all(z), all(s), kNoSystematic, {});
      if (i < 10) continue;
      const double e = o.log_k[0] - 1.5;
      inside += std::abs(e) <= 2 * o.sigma_log_k[0] ? 1 : 0;
      err2 += e * e, sigma2 += o.sigma_log_k[0] * o.sigma_log_k[0], raw2 += (z - 1.5) * (z - 1.5);
      ++n;
    }
    const double coverage = static_cast<double>(inside) / n;
    EXPECT_GE(coverage, 0.9) << "frame sigma " << sigma_frame;
    // Cautious, but not by more than a factor 2 (the fits' correlation is
    // allowed for by their fresh share only, see ratio_filter.hpp).
    EXPECT_LE(std::sqrt(sigma2 / n), 2 * std::sqrt(err2 / n)) << "frame sigma " << sigma_frame;
    // And the filter is no worse than the window's fit alone.
    EXPECT_LE(err2, raw2) << "frame sigma " << sigma_frame;
    std::printf("frame sigma %.2f: rms err %.4f raw %.4f published sigma %.4f coverage %.3f\n", sigma_frame,
                std::sqrt(err2 / n), std::sqrt(raw2 / n), std::sqrt(sigma2 / n), coverage);
  }
}

// The published sigma as published_sigma.cpp forms it (no systematic terms).
double published(const RatioFilterOutput& o, int c) {
  return std::sqrt(o.sigma_log_k[c] * o.sigma_log_k[c] + o.scatter_var[c]);
}

TEST(RatioFilter, HonestFitsShowNoScatter) {
  // Windowed fits whose sigma is right: the innovations match P + R, so the
  // scatter term adds (almost) nothing.
  WindowedMeasurements m;
  RatioFilter f;
  double sigma2 = 0, scatter = 0;
  for (int i = 0; i < 2000; ++i) {
    double s = 0;
    const double z = m.next(1.5, s);
    const RatioFilterOutput o = f.update(at_seconds(i * kDt), all(z), all(s), kNoSystematic, {});
    if (i < 10) continue;
    sigma2 += o.sigma_log_k[0] * o.sigma_log_k[0], scatter += o.scatter_var[0];
  }
  EXPECT_LT(scatter, 0.25 * sigma2);
}

TEST(RatioFilter, FitsThatSwitchExplanationsAreCoveredByTheirScatter) {
  // Each frame's fit rests on one of three explanations of the window (log k
  // offsets -0.25 / 0 / +0.2, drawn anew in 70 % of the frames), each with a small sigma of its own (0.03):
  // the fits' sigma does not see the switching, their innovations do. (The longer an explanation persists,
  // the less the innovations show of its spread: the estimate assumes the extra scatter is new in each
  // frame.)
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const double offsets[3] = {-0.25, 0.0, 0.2};
  int which = 1, inside = 0, inside_fit_only = 0, n = 0;
  double err2 = 0, sigma2 = 0;
  RatioFilter f;
  for (int i = 0; i < 4000; ++i) {
    if (u(rng) > 0.3) which = static_cast<int>(u(rng) * 3) % 3;
    const double z = 1.5 + offsets[which] + 0.03 * std::normal_distribution<double>(0, 1)(rng);
    const RatioFilterOutput o = f.update(at_seconds(i * kDt), all(z), all(0.03), kNoSystematic, {});
    if (i < 10) continue;
    const double e = o.log_k[0] - 1.5, s = published(o, 0);
    inside += std::abs(e) <= 2 * s ? 1 : 0;
    inside_fit_only += std::abs(e) <= 2 * o.sigma_log_k[0] ? 1 : 0;
    err2 += e * e, sigma2 += s * s, ++n;
  }
  const double coverage = static_cast<double>(inside) / n;
  const double coverage_fit_only = static_cast<double>(inside_fit_only) / n;
  EXPECT_LT(coverage_fit_only, 0.8);  // the case: the filter's sigma alone is far too small
  EXPECT_GE(coverage, 0.9);
  EXPECT_LE(std::sqrt(sigma2 / n), 2.5 * std::sqrt(err2 / n));  // and not uselessly wide
  std::printf("switching fits: rms err %.4f published sigma %.4f coverage %.3f (filter sigma alone %.3f)\n",
              std::sqrt(err2 / n), std::sqrt(sigma2 / n), coverage, coverage_fit_only);
}

TEST(RatioFilter, ScatterStartsAfreshOnARestart) {
  RatioFilter f;
  for (int i = 0; i < 8; ++i)
    f.update(at_seconds(i * kDt), all(i % 2 ? 1.3 : 1.0), all(0.02), kNoSystematic, {});
  EXPECT_GT(f.update(at_seconds(8 * kDt), all(1.3), all(0.02), kNoSystematic, {}).scatter_var[0], 0.005);
  const RatioFilterOutput o = f.update(at_seconds(1), all(1.0), all(0.02), kNoSystematic, {});
  EXPECT_TRUE(o.restarted);
  EXPECT_EQ(o.scatter_var[0], 0.0);
}

TEST(RatioFilter, CloudStepIsFollowedWithinOneSecond) {
  // The sun drops to 30 % and 55 % of its strength; the measurement moves
  // at once (the estimator's fit lags by its own window, tested there).
  for (double factor : {0.3, 0.55}) {
    RatioFilter f;
    const double before = std::log(4.0), after = std::log(4.0 * factor);
    for (int i = 0; i < 20; ++i) f.update(at_seconds(i * kDt), all(before), all(0.03), kNoSystematic, {});
    double err = INFINITY;
    bool change = false;
    for (int i = 20; i < 24; ++i) {  // 1 s
      const RatioFilterOutput o = f.update(at_seconds(i * kDt), all(after), all(0.03), kNoSystematic, {});
      change = change || o.change;
      err = std::abs(std::exp(o.log_k[1] - after) - 1);
    }
    EXPECT_TRUE(change) << factor;
    EXPECT_LT(err, 0.10) << "factor " << factor;
  }
}

TEST(RatioFilter, JumpWithinTheSystematicSpreadIsNotAChange) {
  // Switching between two sky models moves k by their disagreement, which the
  // systematic variance states: that is not a change of the light.
  RatioFilter f;
  for (int i = 0; i < 20; ++i) f.update(at_seconds(i * kDt), all(1.0), all(0.02), all(0.01), {});
  const RatioFilterOutput o = f.update(at_seconds(20 * kDt), all(1.15), all(0.02), all(0.01), {});
  EXPECT_FALSE(o.change);
  EXPECT_LT(o.log_k[0], 1.1);  // averaged, not followed
  RatioFilter g;
  for (int i = 0; i < 20; ++i) g.update(at_seconds(i * kDt), all(1.0), all(0.02), kNoSystematic, {});
  EXPECT_TRUE(g.update(at_seconds(20 * kDt), all(1.15), all(0.02), kNoSystematic, {}).change);
}

TEST(RatioFilter, TimeRunningBackwardsRestarts) {
  RatioFilter f;
  f.update(at_seconds(10), all(1.0), all(0.02), kNoSystematic, {});
  f.update(at_seconds(10.25), all(1.0), all(0.02), kNoSystematic, {});
  const RatioFilterOutput o = f.update(at_seconds(1), all(2.0), all(0.02), kNoSystematic, {});
  EXPECT_TRUE(o.restarted);
  EXPECT_DOUBLE_EQ(o.log_k[0], 2.0);
}

TEST(RatioFilter, DriftWidensTheStateOverAGap) {
  RatioFilter f;
  RatioFilterParams p;
  for (int i = 0; i < 20; ++i) f.update(at_seconds(i * kDt), all(1.0), all(0.02), kNoSystematic, p);
  const double settled = f.update(at_seconds(20 * kDt), all(1.0), all(0.02), kNoSystematic, p).sigma_log_k[0];
  // 100 s without a fit: the state's sigma has grown by drift sqrt(100 s);
  // the next fit then counts nearly in full.
  const RatioFilterOutput o = f.update(at_seconds(20 * kDt + 100), all(1.05), all(0.02), kNoSystematic, p);
  EXPECT_GT(o.log_k[0], 1.04);
  EXPECT_GE(o.sigma_log_k[0], 0.5 * settled);
}

}  // namespace
}  // namespace probeless
