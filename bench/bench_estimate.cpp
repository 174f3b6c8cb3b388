// Estimate stage: one frame of voting + refinement + model selection with a
// few thousand shadow samples (target: <= 2 ms on one core).
#include "probeless/estimate.hpp"
#include "probeless/sh.hpp"

#include "../tests/estimate/synthetic_samples.hpp"

#include <benchmark/benchmark.h>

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

void BM_ShProjection(benchmark::State& state) {
  ShEnvironment env;
  env.sun_irradiance = {620, 582.8, 527};
  env.sun_enu = cv::Vec3d(0.674732, -0.403592, 0.61794);
  env.sky_irradiance = {219, 233.1, 252.9};
  for (auto _ : state) benchmark::DoNotOptimize(rotate_sh(project_environment_enu(env), yup_from_enu()));
}
BENCHMARK(BM_ShProjection);

}  // namespace
