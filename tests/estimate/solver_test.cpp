// The per-sample model's derivatives (double and float paths), the
// Levenberg-Marquardt refinement against a brute-force minimum, and the
// running evidence sums against a re-vote of the window.
#include "estimate/evidence.hpp"
#include "estimate/refine.hpp"
#include "estimate/sample_terms.hpp"
#include "synthetic_samples.hpp"

#include <gtest/gtest.h>

#include <random>

namespace probeless::estimate_detail {
namespace {

std::vector<Sample> prepared(const test::SyntheticLight& L, const test::SyntheticOptions& o,
                             const EstimatorConfig& cfg = {}) {
  std::vector<Sample> out;
  for (const auto& s : test::make_samples(L, o)) {
    Sample p;
    if (prepare_sample(s, L.sun / cv::norm(L.sun), 1.0, cfg, p) == Reject::None) out.push_back(p);
  }
  return out;
}

Sample extreme_sample(double v, double cos_sun, double ratio, double g) {
  Sample s;
  s.v_lit = v;
  s.v_shadow = 0.9 * v;
  s.m_lit = 0.5 * s.v_lit;
  s.m_shadow = 0.6 * s.v_shadow;
  s.cos_sun = cos_sun;
  s.has_indirect = g > 0;
  for (int c = 0; c < 3; ++c) {
    s.log_ratio[c] = std::log(ratio);
    s.g_lit[c] = g;
    s.g_shadow[c] = 0.8 * g;
  }
  return s;
}

TEST(SampleTerms, DerivativesMatchFiniteDifferences) {
  const Sample s = extreme_sample(0.6, 0.7, 0.3, 0.05);
  const double lk = std::log(2.5), ls = std::log(0.7), g = 0.4, h = 1e-6;
  const auto t = channel_terms<double>(s, 1, lk, ls, g);
  ASSERT_TRUE(t.ok);
  const auto e = [&](double a, double b, double c) { return channel_terms<double>(s, 1, a, b, c).e; };
  EXPECT_NEAR(t.d_kappa, (e(lk + h, ls, g) - e(lk - h, ls, g)) / (2 * h), 1e-6);
  EXPECT_NEAR(t.d_sigma, (e(lk, ls + h, g) - e(lk, ls - h, g)) / (2 * h), 1e-6);
  EXPECT_NEAR(t.d_g, (e(lk, ls, g + h) - e(lk, ls, g - h)) / (2 * h), 1e-6);
  // The circumsolar excess of the hidden sky (V_l - V_s = 0.06 here), at h = 0.8.
  const double halo = 0.8;
  const auto th = channel_terms<double>(s, 1, lk, ls, g, true, halo);
  ASSERT_TRUE(th.ok);
  const auto eh = [&](double x) { return channel_terms<double>(s, 1, lk, ls, g, true, x).e; };
  EXPECT_NEAR(th.d_h, (eh(halo + h) - eh(halo - h)) / (2 * h), 1e-6);
  EXPECT_GT(th.d_h, 0.0);  // a brighter hidden sky darkens the predicted shadow
  EXPECT_DOUBLE_EQ(t.d_h, channel_terms<double>(s, 1, lk, ls, g, true, 0.0).d_h);
  // Without G the level cancels.
  const auto no_g = channel_terms<double>(s, 1, lk, ls, g, false);
  EXPECT_DOUBLE_EQ(no_g.d_sigma, 0.0);
  EXPECT_NE(no_g.e, t.e);
}

TEST(SampleTerms, FloatAndDoublePathsAgreeAtTheExtremes) {
  // k over eight decades, tiny sky view, grazing sun, ratios near 0 and 1, strong G.
  int checked = 0;
  for (double log_k : {std::log(1e-4), std::log(0.02), 0.0, std::log(200.0), std::log(1e4)})
    for (double v : {0.02, 0.3, 1.0})
      for (double cs : {0.05, 0.5, 1.0})
        for (double r : {1.001e-3, 0.3, 0.994})
          for (double gi : {0.0, 1e-3, 5.0}) {
            const Sample s = extreme_sample(v, cs, r, gi);
            const auto d = channel_terms<double>(s, 0, log_k, std::log(0.5), 0.3);
            const auto f = channel_terms<float>(s, 0, static_cast<float>(log_k), std::log(0.5f), 0.3f);
            ASSERT_EQ(d.ok, f.ok);
            if (!d.ok) continue;
            ++checked;
            for (auto [a, b] :
                 {std::pair{d.e, f.e}, {d.d_kappa, f.d_kappa}, {d.d_sigma, f.d_sigma}, {d.d_g, f.d_g}}) {
              ASSERT_TRUE(std::isfinite(b));
              EXPECT_NEAR(b, a, 1e-4 * std::max(1.0, std::abs(a)));
            }
          }
  EXPECT_GT(checked, 300);
  // Undefined (non-positive irradiance) is reported, not a NaN residual.
  Sample bad = extreme_sample(0.5, 0.5, 0.5, 0);
  bad.m_shadow = 0;  // Veff_s = V_s (1 - 2g/3) < 0 for g = 3
  EXPECT_FALSE(channel_terms<double>(bad, 0, 0.0, 0.0, 3.0).ok);
  EXPECT_FALSE(channel_terms<float>(bad, 0, 0.0f, 0.0f, 3.0f).ok);
}

// 300 samples of the default light at 5 % noise, and a start 0.2 below its
// log k in every channel: the setup of the refinement tests below.
struct NoisyFit {
  test::SyntheticLight L;
  std::vector<Sample> samples;
  std::vector<const Sample*> ptr;
  ModelParams init;
  NoisyFit() {
    test::SyntheticOptions o;
    o.noise = 0.05;
    o.count = 300;
    samples = prepared(L, o);
    for (auto& x : samples) ptr.push_back(&x);
    for (int c = 0; c < 3; ++c) init.log_k[c] = std::log(L.k[c]) - 0.2;
  }
};

// Without the uncertainty the fit is the same; only the sigmas are left NaN.
TEST(Refine, WithoutUncertaintyTheParametersAreTheSame) {
  NoisyFit fit;
  const auto& ptr = fit.ptr;
  const ModelParams& init = fit.init;
  FitOptions fo;
  const FitResult full = refine_fit(ptr, init, fo);
  fo.uncertainty = false;
  const FitResult bare = refine_fit(ptr, init, fo);
  ASSERT_TRUE(full.ok && bare.ok);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(bare.params.log_k[c], full.params.log_k[c]) << c;
    EXPECT_TRUE(std::isfinite(full.sigma_log_k[c])) << c;
    EXPECT_TRUE(std::isnan(bare.sigma_log_k[c])) << c;
  }
}

// One Gauss-Newton step in h from the uniform sky's solution has the sign of
// the fitted h, a brightening (h = 1) as a darkening (h = -0.5), and is no
// larger than it: the sign test that spares the circumsolar fit.
TEST(Refine, TheCircumsolarStepHasTheFittedSign) {
  for (const double truth : {1.0, -0.5}) {
    test::SyntheticLight L;
    L.circumsolar = truth;
    test::SyntheticOptions o;
    o.noise = 0.01;
    o.moment_lo = o.moment_hi = 0.5;
    const auto s = prepared(L, o);
    std::vector<const Sample*> ptr;
    for (const auto& x : s) ptr.push_back(&x);
    ModelParams init;
    init.indirect = false;
    for (int c = 0; c < 3; ++c) init.log_k[c] = std::log(L.k[c]);
    FitOptions fo;
    const FitResult uni = refine_fit(ptr, init, fo);
    ASSERT_TRUE(uni.ok);
    const CircumsolarStep step = circumsolar_step(ptr, uni.params, fo);
    fo.model = LightModel::SunGradientSky;
    fo.fit_gradient = false;
    fo.fit_circumsolar = true;
    const FitResult with_h = refine_fit(ptr, uni.params, fo);
    ASSERT_TRUE(step.ok && with_h.ok) << truth;
    EXPECT_EQ(step.h > 0, truth > 0) << step.h;
    EXPECT_EQ(with_h.params.h > 0, truth > 0) << with_h.params.h;
    EXPECT_LE(std::abs(step.h), std::abs(with_h.params.h) * 1.05) << step.h << " " << with_h.params.h;
    EXPECT_GT(step.sigma_h, 0);
    EXPECT_LT(step.sigma_h, std::abs(step.h)) << truth;
  }
}

TEST(Refine, MatchesBruteForceMinimumPerChannel) {
  NoisyFit fit;
  const auto& L = fit.L;
  const auto& ptr = fit.ptr;
  const ModelParams& init = fit.init;
  FitOptions fo;
  fo.loss_scale = 0.05;
  const FitResult r = refine_fit(ptr, init, fo);
  ASSERT_TRUE(r.ok);
  for (int c = 0; c < 3; ++c) {
    // Cauchy cost of channel c on a fine grid of log k.
    double best = INFINITY, arg = 0;
    for (double lk = std::log(L.k[c]) - 0.3; lk < std::log(L.k[c]) + 0.3; lk += 1e-4) {
      double cost = 0;
      for (const Sample* x : ptr) {
        const double e = channel_terms<double>(*x, c, lk, 0.0, 0.0).e;
        cost += std::log1p(e * e / (fo.loss_scale * fo.loss_scale));
      }
      if (cost < best) best = cost, arg = lk;
    }
    EXPECT_NEAR(r.params.log_k[c], arg, 2e-4) << c;
  }
}

// The Cauchy cost of channel c at log k (no level, uniform sky).
double channel_cost(const std::vector<const Sample*>& ptr, int c, double lk, double b) {
  double cost = 0;
  for (const Sample* x : ptr) {
    const double e = channel_terms<double>(*x, c, lk, 0.0, 0.0).e;
    cost += std::log1p(e * e / (b * b));
  }
  return cost;
}

// Its minimum: a 1e-3 grid over +-0.3 around `around`, then a 1e-6 grid
// around the best point.
double channel_minimum(const std::vector<const Sample*>& ptr, int c, double around, double b) {
  double best = INFINITY, arg = around;
  for (double lk = around - 0.3; lk < around + 0.3; lk += 1e-3) {
    const double cost = channel_cost(ptr, c, lk, b);
    if (cost < best) best = cost, arg = lk;
  }
  const double coarse = arg;
  for (double lk = coarse - 2e-3; lk < coarse + 2e-3; lk += 1e-6) {
    const double cost = channel_cost(ptr, c, lk, b);
    if (cost < best) best = cost, arg = lk;
  }
  return arg;
}

// A fifth of the samples 0.2 off in log ratio (four loss scales: the
// non-convex part of the Cauchy cost) and 5 % noise: the re-weighted
// iteration converges slowly. Given the steps, it stops at the tolerance,
// at the cost's minimum, and a cap stops it short of the minimum.
TEST(Refine, RunToTheToleranceItStopsAtTheCostsMinimum) {
  NoisyFit fit;
  for (std::size_t i = 0; i < fit.samples.size(); i += 5)
    for (int c = 0; c < 3; ++c) fit.samples[i].log_ratio[c] += 0.2;
  FitOptions fo;
  fo.loss_scale = 0.05;
  fo.max_iterations = 500;
  const FitResult r = refine_fit(fit.ptr, fit.init, fo);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, fo.max_iterations);
  fo.max_iterations = 3;
  const FitResult capped = refine_fit(fit.ptr, fit.init, fo);
  ASSERT_TRUE(capped.ok);
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.iterations, 3);
  for (int c = 0; c < 3; ++c) {
    const double arg = channel_minimum(fit.ptr, c, std::log(fit.L.k[c]), fo.loss_scale);
    // The stop test is a step below 1e-5; the linear remainder after it is a few such steps.
    EXPECT_NEAR(r.params.log_k[c], arg, 5e-5) << c;
    EXPECT_GT(std::abs(capped.params.log_k[c] - arg), 1e-3) << c;
  }
}

TEST(Refine, FreeLevelAndGradientConverge) {
  test::SyntheticLight L;
  L.gradient = 0.8;
  test::SyntheticOptions o;
  o.indirect = true;
  o.noise = 0.005;
  o.moment_lo = 0.3;
  o.moment_hi = 0.75;
  auto s = prepared(L, o);
  std::vector<const Sample*> ptr;
  for (auto& x : s) ptr.push_back(&x);
  ModelParams init;
  for (int c = 0; c < 3; ++c)
    init.log_k[c] = std::log(L.k[c]) + 0.15, init.log_s[c] = std::log(L.sky[c]) - 0.3;
  FitOptions fo;
  fo.fit_level = true;
  fo.level_prior_sigma = 3;
  fo.log_s_prior = init.log_s;
  fo.model = LightModel::SunGradientSky;
  fo.max_iterations = 60;
  const FitResult r = refine_fit(ptr, init, fo);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.params.g, 0.8, 0.1);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(std::exp(r.params.log_k[c]) / L.k[c], 1, 0.03) << c;
    EXPECT_NEAR(std::exp(r.params.log_s[c]) / L.sky[c], 1, 0.05) << c;
    EXPECT_GT(r.sigma_log_s[c], 0);
  }
  EXPECT_GT(r.sigma_g, 0);
}

// Sum of the frames' own votes, each weighted exp(-age / tau), re-voted from scratch.
Histograms revote(const std::vector<std::pair<double, std::vector<Sample>>>& frames, double now,
                  const EstimatorConfig& cfg) {
  const LogAxis k(cfg.k_min, cfg.k_max, cfg.ratio_bins);
  Histograms sum;
  sum.clear(cfg.ratio_bins);
  for (const auto& [t, v] : frames) {
    if (seconds_between(test::at_seconds(t), test::at_seconds(now)) > cfg.window_s) continue;
    Histograms h;
    h.clear(cfg.ratio_bins);
    vote_ratio(v, k, h);
    sum.add_scaled(h, static_cast<float>(std::exp(-(now - t) / cfg.forgetting_s)));
  }
  return sum;
}

TEST(EvidenceWindow, RunningSumsEqualARevoteOfTheWindow) {
  EstimatorConfig cfg;
  cfg.window_s = 1.0;
  cfg.forgetting_s = 0.4;
  EvidenceWindow w;
  w.configure(cfg);
  std::vector<std::pair<double, std::vector<Sample>>> frames;
  test::SyntheticOptions o;
  o.count = 200;
  for (int i = 0; i < 40; ++i) {
    test::SyntheticLight L;
    L.k = {1.0 + 0.1 * i, 2.0, 3.0 - 0.05 * i};  // the light drifts
    o.seed = static_cast<unsigned>(i);
    auto v = prepared(L, o);
    const double t = 0.1 * i;
    frames.emplace_back(t, v);
    w.advance(test::at_seconds(t));
    w.add(test::at_seconds(t), v);
    const Histograms ref = revote(frames, t, cfg);
    double mass = 0, diff = 0;
    for (std::size_t b = 0; b < ref.bins.size(); ++b) {
      mass += ref.bins[b];
      diff += std::abs(ref.bins[b] - w.ratio().bins[b]);
    }
    ASSERT_GT(mass, 0);
    EXPECT_LT(diff / mass, 1e-4) << "frame " << i;
  }
  // Only frames within the window are counted and judged.
  std::int64_t in_window = 0;
  for (const auto& [t, v] : frames)
    if (seconds_between(test::at_seconds(t), test::at_seconds(3.9)) <= cfg.window_s)
      in_window += static_cast<std::int64_t>(v.size());
  EXPECT_EQ(w.votes(), in_window);
  std::vector<const Sample*> cand;
  w.candidates(test::at_seconds(3.9), cand);
  EXPECT_LE(static_cast<int>(cand.size()), cfg.max_candidates);
  EXPECT_DOUBLE_EQ(cand.front()->weight, 1.0);  // the newest sample is first, at full weight
  // Time running backwards forgets everything.
  w.advance(test::at_seconds(1.0));
  EXPECT_TRUE(w.empty());
  EXPECT_EQ(w.votes(), 0);
}

}  // namespace
}  // namespace probeless::estimate_detail

namespace probeless::estimate_detail {
namespace {

// Samples whose errors are shared within image cells: each cell's samples
// carry one common offset of log r (as a V_sky error over a block would).
std::vector<Sample> cells_with_shared_error(int cells, int per_cell, double cell_sigma, unsigned seed) {
  test::SyntheticLight L;
  test::SyntheticOptions o;
  o.noise = 0.002;
  o.count = cells * per_cell;
  o.seed = seed;
  std::vector<Sample> out = prepared(L, o);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  for (int cell = 0; cell * per_cell < static_cast<int>(out.size()); ++cell) {
    const double offset = cell_sigma * n01(rng);
    for (int i = cell * per_cell; i < std::min<int>((cell + 1) * per_cell, static_cast<int>(out.size()));
         ++i) {
      out[static_cast<std::size_t>(i)].cell = cell;
      for (double& lr : out[static_cast<std::size_t>(i)].log_ratio) lr += offset;
    }
  }
  return out;
}

FitResult fit_uniform(const std::vector<Sample>& samples) {
  std::vector<const Sample*> ptr;
  for (const Sample& s : samples) ptr.push_back(&s);
  ModelParams init;
  init.indirect = false;
  for (int c = 0; c < 3; ++c) init.log_k[c] = std::log(test::SyntheticLight{}.k[c]);
  FitOptions fo;
  fo.loss_scale = 0.05;
  return refine_fit(ptr, init, fo);
}

TEST(Refine, SharedErrorsWithinCellsWidenTheUncertainty) {
  // 20 cells of 25 samples: the data hold 20 independent measurements, not
  // 500; the cluster-robust sigma is several times the independent one and
  // covers the scatter of k over repeated draws.
  std::vector<double> log_k;
  double sigma_sum = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    const FitResult r = fit_uniform(cells_with_shared_error(20, 25, 0.03, seed));
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.clusters, 20);
    EXPECT_GT(r.sigma_log_k[1], 2.5 * r.sigma_log_k_iid[1]);
    log_k.push_back(r.params.log_k[1]);
    sigma_sum += r.sigma_log_k[1];
  }
  double mean = 0, var = 0;
  for (double v : log_k) mean += v / log_k.size();
  for (double v : log_k) var += (v - mean) * (v - mean) / (log_k.size() - 1);
  const double sigma_mean = sigma_sum / log_k.size();
  EXPECT_GT(sigma_mean, 0.7 * std::sqrt(var));
  EXPECT_LT(sigma_mean, 1.5 * std::sqrt(var));
}

TEST(Refine, IndependentSamplesKeepTheirUncertainty) {
  // One sample per cell: the cluster-robust sigma is the independent one
  // (within the sandwich's own scatter).
  const FitResult r = fit_uniform(cells_with_shared_error(400, 1, 0.0, 5));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.clusters, 400);
  for (int c = 0; c < 3; ++c) EXPECT_LT(r.sigma_log_k[c], 1.3 * r.sigma_log_k_iid[c]);
}

TEST(Refine, FewCellsCountOneSampleEach) {
  // Three cells cannot measure their scatter: each counts as one sample.
  const auto samples = cells_with_shared_error(3, 100, 0.0, 9);
  const FitResult r = fit_uniform(samples);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.clusters, 3);
  EXPECT_NEAR(r.sigma_log_k[0] / r.sigma_log_k_iid[0], std::sqrt(samples.size() / 3.0), 1e-6);
}

TEST(Refine, EffectiveCountScalesTheBicEvidence) {
  // 20 cells of 25 samples: cell_fraction is 1/25, and the log-likelihood
  // part of a BIC difference shrinks by that factor.
  const auto samples = cells_with_shared_error(20, 25, 0.03, 3);
  std::vector<const Sample*> ptr;
  for (const Sample& x : samples) ptr.push_back(&x);
  EXPECT_NEAR(cell_fraction(ptr), 20.0 / samples.size(), 1e-12);
  const FitResult r = fit_uniform(samples);
  const double full = robust_bic(ptr, r.params, LightModel::SkyOnly, 0, 0.12) -
                      robust_bic(ptr, r.params, LightModel::SunUniformSky, 3, 0.12);
  const double f = cell_fraction(ptr);
  const double eff = robust_bic(ptr, r.params, LightModel::SkyOnly, 0, 0.12, f) -
                     robust_bic(ptr, r.params, LightModel::SunUniformSky, 3, 0.12, f);
  EXPECT_GT(eff, 0.0);  // the sun still wins
  const double n = 3.0 * samples.size();
  EXPECT_NEAR(eff + 3 * std::log(f * n), f * (full + 3 * std::log(n)), 1e-6 * std::abs(full));
}

TEST(Refine, ResidualOnlyPathIsTheTermsResidual) {
  // The passes that judge a model compute e alone; it must be the fit's e to the bit.
  const test::SyntheticLight L;
  test::SyntheticOptions o;
  o.indirect = true;
  o.count = 200;
  for (const Sample& s : prepared(L, o))
    for (int c = 0; c < 3; ++c) {
      const auto t = channel_terms_at<double>(s, c, 1.7, 0.8, 0.3, true, 0.2);
      double e = NAN;
      ASSERT_EQ(channel_residual_at<double>(s, c, 1.7, 0.8, 0.3, true, 0.2, e), t.ok);
      if (t.ok) {
        EXPECT_EQ(e, t.e);
      }
    }
  Sample bad = extreme_sample(0.5, 0.5, 0.5, 0);
  bad.m_shadow = 0;  // Veff_s = V_s (1 - 2g/3) < 0 for g = 3
  double e = 0;
  EXPECT_FALSE(channel_residual_at<double>(bad, 0, 1.0, 1.0, 3.0, true, 0.0, e));
}

TEST(Refine, PredictorsThreeChannelsAreItsChannelResidualsToTheBit) {
  // The judging passes take a sample's three residuals at once (its sky
  // pieces shared by the channels); each must be residual(s, c) exactly, in
  // every model, with and without G, and NaN where the model is undefined.
  const test::SyntheticLight L;
  test::SyntheticOptions o;
  o.indirect = true;
  o.count = 200;
  std::vector<Sample> samples = prepared(L, o);
  Sample bad = extreme_sample(0.5, 0.5, 0.5, 0);
  bad.m_shadow = 0;  // Veff_s < 0 at g = 3
  samples.push_back(bad);
  samples[0].hidden = NAN;  // H from V_lit - V_shadow
  samples[1].hidden = 0.3;
  int compared = 0, undefined = 0;
  for (const LightModel m : {LightModel::SkyOnly, LightModel::SunUniformSky, LightModel::SunGradientSky})
    for (const bool indirect : {true, false}) {
      ModelParams p;
      p.indirect = indirect;
      p.g = 3.0, p.h = 0.4;
      for (int c = 0; c < 3; ++c) p.log_k[c] = std::log(1.5 + c), p.log_s[c] = std::log(0.6);
      const Predictor pred(p, m);
      for (const Sample& s : samples) {
        Residual3 r{};
        pred.residuals(s, r);
        for (int c = 0; c < 3; ++c) {
          const double one = pred.residual(s, c);
          if (std::isnan(one)) {
            EXPECT_TRUE(std::isnan(r[static_cast<std::size_t>(c)]));
            ++undefined;
          } else {
            EXPECT_EQ(r[static_cast<std::size_t>(c)], one);
            ++compared;
          }
        }
      }
    }
  EXPECT_GT(compared, 3000);
  EXPECT_GT(undefined, 0);
}

TEST(Refine, OnlyTheWantedDerivativesAreComputedAndTheyAreTheFullOnes) {
  // A fit without a free level, g or h reads only e and de/dkappa: those
  // must be the full terms' to the bit, and the others are left 0.
  const test::SyntheticLight L;
  test::SyntheticOptions o;
  o.indirect = true;
  o.count = 200;
  int checked = 0;
  for (const Sample& s : prepared(L, o))
    for (int c = 0; c < 3; ++c) {
      const auto full = channel_terms_at<double>(s, c, 1.7, 0.8, 0.3, true, 0.2);
      const auto lean =
          channel_terms_at<double>(s, c, 1.7, 0.8, 0.3, true, 0.2, WantedTerms{false, false, false});
      const auto level =
          channel_terms_at<double>(s, c, 1.7, 0.8, 0.3, true, 0.2, WantedTerms{true, false, true});
      ASSERT_EQ(lean.ok, full.ok);
      if (!full.ok) continue;
      ++checked;
      EXPECT_EQ(lean.e, full.e);
      EXPECT_EQ(lean.d_kappa, full.d_kappa);
      EXPECT_EQ(lean.d_sigma, 0.0);
      EXPECT_EQ(lean.d_g, 0.0);
      EXPECT_EQ(lean.d_h, 0.0);
      EXPECT_EQ(level.d_sigma, full.d_sigma);
      EXPECT_EQ(level.d_g, 0.0);
      EXPECT_EQ(level.d_h, full.d_h);
    }
  EXPECT_GT(checked, 500);
}

TEST(Refine, BicFromResidualsEqualsTheBicOfTheParameters) {
  const test::SyntheticLight L;
  test::SyntheticOptions o;
  o.count = 300;
  const auto samples = prepared(L, o);
  std::vector<const Sample*> ptr;
  for (const Sample& x : samples) ptr.push_back(&x);
  ModelParams p;
  p.indirect = false;
  for (int c = 0; c < 3; ++c) p.log_k[c] = std::log(1.1 * L.k[c]);
  std::vector<Residual3> res(ptr.size());
  const Predictor pred(p, LightModel::SunUniformSky);
  for (std::size_t i = 0; i < ptr.size(); ++i)
    for (int c = 0; c < 3; ++c) res[i][static_cast<std::size_t>(c)] = pred.residual(*ptr[i], c);
  res[0][1] = NAN;  // undefined costs the cap in both
  const double direct = robust_bic(ptr, p, LightModel::SunUniformSky, 3, 0.08, 0.4);
  const double cached = robust_bic(ptr, res, 3, 0.08, 0.4);
  EXPECT_NE(direct, cached);  // the NaN changed one term
  res[0][1] = pred.residual(*ptr[0], 1);
  EXPECT_EQ(robust_bic(ptr, res, 3, 0.08, 0.4), direct);
  res.pop_back();
  EXPECT_THROW(robust_bic(ptr, res, 3, 0.08, 0.4), std::invalid_argument);
}

}  // namespace
}  // namespace probeless::estimate_detail
