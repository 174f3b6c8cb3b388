// The whole pipeline over the public demo recording (640x480): frames one at
// a time against frames overlapped (run_frames with 1 and 2 threads), and the
// two halves of a frame on their own: prepare (linearise, disparity, depth,
// normals, gather maps) and finish (static depth, V_sky, shadow, samples,
// estimate). Skipped when ../shared/data/courtyard-demo is not beside the
// repository.
#include "probeless/pipeline_config.hpp"
#include "probeless/pipeline_runner.hpp"
#include "probeless/recording.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

namespace {

using namespace probeless;

const std::filesystem::path kDemo =
    std::filesystem::path(PROBELESS_SOURCE_DIR) / ".." / "shared" / "data" / "courtyard-demo";

struct Demo {
  Rig rig;
  std::vector<Frame> frames;
};

const Demo* demo() {
  static const Demo* loaded = []() -> const Demo* {
    if (!std::filesystem::exists(kDemo / "recording.json")) return nullptr;
    const RecordingReader reader(kDemo);
    auto* d = new Demo{reader.rig(), {}};
    for (std::size_t i = 0; i < reader.size(); ++i) d->frames.push_back(reader.load(i));
    return d;
  }();
  return loaded;
}

const char* kPresets[] = {"fast", "balanced", "accurate"};

// state.range(0): preset index, range(1): threads. Items are frames.
void BM_RunFrames(benchmark::State& state) {
  const Demo* d = demo();
  if (!d) return state.SkipWithError("courtyard-demo not present");
  PipelineConfig config = preset_config(kPresets[state.range(0)]);
  config.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    Pipeline pipeline(d->rig, config);
    std::size_t next = 0;
    run_frames(
        pipeline,
        [&]() -> std::optional<Frame> {
          return next < d->frames.size() ? std::optional(d->frames[next++]) : std::nullopt;
        },
        [](RunReport run) { benchmark::DoNotOptimize(run.report.illumination.confidence); });
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(d->frames.size()));
}
BENCHMARK(BM_RunFrames)
    ->ArgsProduct({{0, 1, 2}, {1, 2}})
    ->ArgNames({"preset", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One frame's prepare, the frame-local half, over the whole search range
// (state.range(0): preset index).
void BM_Prepare(benchmark::State& state) {
  const Demo* d = demo();
  if (!d) return state.SkipWithError("courtyard-demo not present");
  const Pipeline pipeline(d->rig, preset_config(kPresets[state.range(0)]));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pipeline.prepare(d->frames[i++ % d->frames.size()], 0));
}
BENCHMARK(BM_Prepare)->DenseRange(0, 2)->ArgName("preset")->Unit(benchmark::kMillisecond);

// One frame's finish, the stateful half, on frames prepared beforehand (over
// the whole search range).
void BM_Finish(benchmark::State& state) {
  const Demo* d = demo();
  if (!d) return state.SkipWithError("courtyard-demo not present");
  const PipelineConfig config = preset_config(kPresets[state.range(0)]);
  std::unique_ptr<Pipeline> pipeline;
  std::vector<std::shared_ptr<PreparedFrame>> prepared;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i % d->frames.size() == 0) {
      // A new pass: a fresh pipeline, so frame times keep increasing.
      state.PauseTiming();
      pipeline = std::make_unique<Pipeline>(d->rig, config);
      prepared.clear();
      for (const Frame& f : d->frames) prepared.push_back(pipeline->prepare(f, 0));
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(pipeline->finish(*prepared[i++ % d->frames.size()]));
  }
}
BENCHMARK(BM_Finish)->DenseRange(0, 2)->ArgName("preset")->Unit(benchmark::kMillisecond);

}  // namespace
