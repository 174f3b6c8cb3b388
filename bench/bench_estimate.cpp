// Estimate stage: one frame of voting + refinement + model selection with a
// few thousand shadow samples (target: <= 2 ms on one core).
#include "probeless/estimate.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/sh.hpp"
#include "probeless/stage_configs.hpp"

#include "../tests/estimate/synthetic_samples.hpp"
#include "estimate/accumulator.hpp"
#include "estimate/refine.hpp"
#include "estimate/residual_cache.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using namespace probeless;

void BM_EstimateFrame(benchmark::State& state) {
  test::SyntheticLight L;
  test::SyntheticOptions o;
  o.count = static_cast<int>(state.range(0));
  o.indirect = state.range(1) != 0;
  o.noise = 0.02;
  const auto samples = test::make_samples(L, o);
  IlluminationEstimator est;
  ExposureInput ex;
  ex.level = 1;
  double t = 0;
  std::int64_t i = 0;
  for (auto _ : state) {
    const auto ill = est.update(test::at_seconds(t), i++, samples, test::sun_input(L), ex);
    benchmark::DoNotOptimize(ill.ratio_sun_over_sky);
    t += 1.0 / 30;
  }
}
BENCHMARK(BM_EstimateFrame)->Args({3000, 0})->Args({3000, 1})->Unit(benchmark::kMillisecond);

// A frame as the recordings give it: the preset's estimator settings, about
// 1000 usable samples per frame (courtyard-demo, fast: 958-1400 votes a
// frame) at 4 frames per second, every sample carrying G, the pixels a
// compact shadow of 40 x 25 px that moves a little from frame to frame (so
// the samples of one 16 px cell share it, as a real shadow's do), and each
// frame new noise: the window then holds 8 frames, the refinement's warm
// start sees a sun that moved by noise, as in a replay.
constexpr const char* kPresets[] = {"fast", "balanced", "accurate"};

std::vector<std::vector<ShadowSample>> recording_like_frames(int frames) {
  test::SyntheticLight L;
  std::vector<std::vector<ShadowSample>> out;
  for (int f = 0; f < frames; ++f) {
    test::SyntheticOptions o;
    o.count = 1000;
    o.indirect = true;
    o.noise = 0.02;
    o.seed = 1234u + static_cast<unsigned>(f);
    auto samples = test::make_samples(L, o);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      samples[i].x = 300 + 3 * f + static_cast<int>(i % 40);
      samples[i].y = 280 + static_cast<int>(i / 40);
    }
    out.push_back(std::move(samples));
  }
  return out;
}

void BM_EstimateRecordingLikeFrame(benchmark::State& state) {
  const auto frames = recording_like_frames(8);
  const test::SyntheticLight L;
  IlluminationEstimator est(estimator_config(preset_config(kPresets[state.range(0)])));
  ExposureInput ex;
  ex.level = 1;
  double t = 0;
  std::int64_t i = 0;
  LightModel last = LightModel::None;
  for (auto _ : state) {
    const auto& samples = frames[static_cast<std::size_t>(i) % frames.size()];
    const auto ill = est.update(test::at_seconds(t), i++, samples, test::sun_input(L), ex);
    benchmark::DoNotOptimize(ill.ratio_sun_over_sky);
    last = ill.model;
    t += 0.25;
  }
  // The label says what the frames were fitted as (a sun model, as on the recordings).
  state.SetLabel(std::string(kPresets[state.range(0)]) + ", " + to_string(last));
}
BENCHMARK(BM_EstimateRecordingLikeFrame)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The estimator's steps one at a time, on the screened samples of one
// recording-like frame (1000 samples with G).
std::vector<estimate_detail::Sample> screened_frame() {
  const test::SyntheticLight L;
  const auto raw = recording_like_frames(1).front();
  const EstimatorConfig cfg = estimator_config(preset_config("fast"));
  const cv::Vec3d s = test::sun_input(L).direction_enu;
  std::vector<estimate_detail::Sample> out;
  for (const ShadowSample& x : raw) {
    estimate_detail::Sample p;
    if (estimate_detail::prepare_sample(x, s, 1.0, cfg, p) == estimate_detail::Reject::None) out.push_back(p);
  }
  return out;
}

// The line vote's peak: a 96 x 96 histogram per channel, 1-2-1 smoothed in both axes.
void BM_EstimateLinePeak(benchmark::State& state) {
  using namespace estimate_detail;
  const EstimatorConfig cfg = estimator_config(preset_config("fast"));
  const LogAxis k_axis(cfg.k_min, cfg.k_max, cfg.line_k_bins), s_axis(cfg.s_min, cfg.s_max, cfg.line_s_bins);
  auto samples = screened_frame();
  samples.resize(std::min<std::size_t>(samples.size(), static_cast<std::size_t>(cfg.max_line_votes)));
  Histograms h;
  h.clear(cfg.line_k_bins * cfg.line_s_bins);
  vote_lines(samples, k_axis, s_axis, h);
  for (auto _ : state)
    for (int c = 0; c < 3; ++c) benchmark::DoNotOptimize(find_peak_2d(h.channel(c), k_axis, s_axis).k);
}
BENCHMARK(BM_EstimateLinePeak)->Unit(benchmark::kMicrosecond);

// One robust refinement over 250 inliers, by layout: 0 log k only (the ratio
// vote and G at a fixed level), 1 with a free level (the lines), 2 with the
// sky gradient g, 3 with the circumsolar excess h.
void BM_EstimateRefineFit(benchmark::State& state) {
  using namespace estimate_detail;
  const test::SyntheticLight L;
  const auto samples = screened_frame();
  std::vector<const Sample*> fit_set;
  for (std::size_t i = 0; i < samples.size() && fit_set.size() < 250; ++i) fit_set.push_back(&samples[i]);
  FitOptions fo;
  fo.fit_level = state.range(0) == 1;
  fo.model = state.range(0) >= 2 ? LightModel::SunGradientSky : LightModel::SunUniformSky;
  fo.fit_gradient = state.range(0) == 2;
  fo.fit_circumsolar = state.range(0) == 3;
  ModelParams init;
  for (int c = 0; c < 3; ++c) init.log_k[c] = std::log(0.8 * L.k[c]);
  for (auto _ : state) {
    const FitResult r = refine_fit(fit_set, init, fo);
    benchmark::DoNotOptimize(r.params.log_k[0]);
  }
  state.SetLabel(std::to_string(fit_set.size()) + " samples");
}
BENCHMARK(BM_EstimateRefineFit)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// The judging pass: every candidate's three residuals under one fit (the
// residual cache's miss), over the screened samples of one recording-like
// frame (the window's candidates are at most max_candidates = 2000 of them).
void BM_EstimateCandidateResiduals(benchmark::State& state) {
  using namespace estimate_detail;
  const test::SyntheticLight L;
  const auto samples = screened_frame();
  std::vector<const Sample*> candidates;
  for (const Sample& s : samples) candidates.push_back(&s);
  ModelParams p;
  for (int c = 0; c < 3; ++c) p.log_k[c] = std::log(L.k[c]);
  ResidualCache cache;
  for (auto _ : state) {
    cache.clear();
    benchmark::DoNotOptimize(cache.of(candidates, p, LightModel::SunUniformSky).worst.data());
  }
  state.SetLabel(std::to_string(candidates.size()) + " candidates");
}
BENCHMARK(BM_EstimateCandidateResiduals)->Unit(benchmark::kMicrosecond);

void BM_ShProjection(benchmark::State& state) {
  ShEnvironment env;
  env.sun_irradiance = {620, 582.8, 527};
  env.sun_enu = cv::Vec3d(0.674732, -0.403592, 0.61794);
  env.sky_irradiance = {219, 233.1, 252.9};
  for (auto _ : state) benchmark::DoNotOptimize(rotate_sh(project_environment_enu(env), yup_from_enu()));
}
BENCHMARK(BM_ShProjection);

}  // namespace
