// The whole pipeline over the public demo recording (640x480): frames one at
// a time against frames overlapped (run_frames with 1 and 2 threads), and the
// two halves of a frame on their own: prepare (linearise, disparity, depth,
// normals, gather maps) and finish (static depth, V_sky, shadow, samples,
// estimate), and the samples stage alone (skipped when
// ../shared/data/courtyard-demo is not beside the repository); the search
// range's quantile and update, the exposure's medians and the gather maps on
// 640x480 maps.
#include "pipeline/frame_measures.hpp"
#include "pipeline/gather_maps.hpp"
#include "pipeline/sample_builder.hpp"
#include "pipeline/search_range.hpp"
#include "probeless/geometry.hpp"
#include "probeless/mat_pool.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/pipeline_runner.hpp"
#include "probeless/recording.hpp"
#include "probeless/shadow.hpp"
#include "probeless/stage_configs.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <utility>

#include "build_paths.hpp"

namespace {

using namespace probeless;

const std::filesystem::path kDemo =
    probeless::test::source_dir() / ".." / "shared" / "data" / "courtyard-demo";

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

// The samples stage on the demo recording's frames: every frame with a
// reference lag_s before it, its verified shadows (the detector's, over the
// whole search range) gathered in its maps and in the reference's, in turn.
// state.range(0): preset index. Counters: the mean samples per frame and the
// mean map pixels they fall in. The fill colours, computed once per maps, are
// in the first pass only.
struct SamplesInput {
  ShadowFrameResult shadow;
  cv::Mat normals_world;
  GatherMaps now, lit;
};

std::vector<SamplesInput> samples_inputs(const Demo& d, const PipelineConfig& c) {
  const ShadowConfig sc = shadow_config(c);
  std::vector<SamplesInput> out;
  std::vector<GatherMaps> maps;
  std::vector<cv::Mat> normals;
  std::vector<LinearImage> linear;
  std::vector<cv::Mat> disparity;
  for (const Frame& f : d.frames) {
    linear.push_back(linearise(f.left, d.rig.camera.response, response_config(c)));
    disparity.push_back(compute_disparity(f.left, f.right, disparity_config(c)));
    const cv::Mat depth = depth_from_disparity(disparity.back(), d.rig.camera);
    normals.push_back(estimate_normals(depth, d.rig.camera, d.rig.pose, normal_config(c)));
    maps.push_back(make_gather_maps(f.index, f.t, c.gather_scale, d.rig.camera, d.rig.pose, depth,
                                    normals.back(), linear.back().rgb));
  }
  for (std::size_t i = 0; i < d.frames.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      if (std::abs(seconds_between(d.frames[j].t, d.frames[i].t) - sc.lag_s) > sc.lag_tolerance_s) continue;
      ShadowDetector detector(sc);
      detector.process(d.frames[j].t, d.frames[j].index, linear[j], disparity[j], {}, d.frames[j].right);
      ShadowFrameResult r =
          detector.process(d.frames[i].t, d.frames[i].index, linear[i], disparity[i], {}, d.frames[i].right);
      if (!r.observations.empty()) out.push_back({std::move(r), normals[i], maps[i], maps[j]});
      break;
    }
  return out;
}

void BM_BuildSamplesDemo(benchmark::State& state) {
  const Demo* d = demo();
  if (!d) return state.SkipWithError("courtyard-demo not present");
  const PipelineConfig c = preset_config(kPresets[state.range(0)]);
  const std::vector<SamplesInput> inputs = samples_inputs(*d, c);
  if (inputs.empty()) return state.SkipWithError("no frame with verified shadows");
  const SampleBuilderConfig config{c.max_votes, c.indirect_light, gather_config(c)};
  // The map pixels the samples fall in: what the stage gathers (each once).
  double distinct = 0;
  for (const SamplesInput& in : inputs) {
    std::set<std::pair<int, int>> px;
    for (const ShadowSample& s : build_samples(in.shadow, in.normals_world, in.now, &in.lit, config)) {
      const cv::Point m = in.now.to_map(s.x, s.y);
      px.insert({m.y, m.x});
    }
    distinct += static_cast<double>(px.size());
  }
  // state.range(1): 1 = the map buffers kept from call to call (the pipeline's
  // SampleScratch), 0 = made afresh each call.
  SampleScratch scratch;
  SampleScratch* kept = state.range(1) != 0 ? &scratch : nullptr;
  double samples = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    const SamplesInput& in = inputs[n++ % inputs.size()];
    samples += static_cast<double>(
        build_samples(in.shadow, in.normals_world, in.now, &in.lit, config, {}, kept).size());
  }
  state.counters["samples"] = samples / static_cast<double>(n);
  state.counters["frames"] = static_cast<double>(inputs.size());
  state.counters["map_px"] = distinct / static_cast<double>(inputs.size());
}
BENCHMARK(BM_BuildSamplesDemo)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"preset", "scratch"})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// A 640x480 disparity map as stereo gives it: 0-64 px in 1/16 steps, a
// tenth of it without a match (NaN).
cv::Mat disparity_like(unsigned seed) {
  cv::Mat d(480, 640, CV_32F);
  cv::RNG rng(seed);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      d.at<float>(y, x) = rng.uniform(0, 10) == 0 ? NAN : static_cast<float>(rng.uniform(0, 1024)) / 16.0f;
  return d;
}

// The search range's quantile: the 0.999 one it takes twice a frame.
void BM_FiniteQuantile(benchmark::State& state) {
  const cv::Mat d = disparity_like(3);
  const double q = static_cast<double>(state.range(0)) / 1000.0;
  double sum = 0;
  for (auto _ : state) sum += finite_quantile(d, q);
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_FiniteQuantile)->Arg(999)->Arg(500)->ArgName("q_permille")->Unit(benchmark::kMicrosecond);

// The range stage of a frame: SearchRange::update on 640x480 maps.
void BM_SearchRangeUpdate(benchmark::State& state) {
  const cv::Mat now = disparity_like(4), static_d = disparity_like(5);
  SearchRange range(96);
  for (auto _ : state) {
    range.update(now, 64, static_d);
    benchmark::DoNotOptimize(range.range_px());
  }
}
BENCHMARK(BM_SearchRangeUpdate)->Unit(benchmark::kMicrosecond);

// The exposure stage's medians: exposure_of on a 640x480 linear image.
void BM_ExposureOf(benchmark::State& state) {
  LinearImage img;
  img.rgb.create(480, 640, CV_32FC3);
  cv::randu(img.rgb, cv::Scalar::all(0.0), cv::Scalar::all(1.0));
  img.flags = cv::Mat::zeros(480, 640, CV_8UC1);
  double sum = 0;
  for (auto _ : state) sum += exposure_of(img).level;
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_ExposureOf)->Unit(benchmark::kMicrosecond);

// The gather stage: make_gather_maps of a 640x480 frame at the presets'
// scale 0.5, into maps from a pool as in the pipeline (state.range(0) = 1)
// or fresh ones (0).
void BM_MakeGatherMaps(benchmark::State& state) {
  cv::Mat depth(480, 640, CV_32F), normals(480, 640, CV_32FC3), rgb(480, 640, CV_32FC3);
  cv::randu(depth, 1.0, 50.0);
  cv::randu(normals, -1.0, 1.0);
  cv::randu(rgb, 0.0, 1.0);
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500;
  camera.cx = 319.5;
  camera.cy = 239.5;
  MatPool pool(16);
  std::int64_t index = 0;
  for (auto _ : state) {
    const GatherMaps m = make_gather_maps(index++, TimePoint{}, 0.5, camera, Pose{}, depth, normals, rgb,
                                          state.range(0) != 0 ? &pool : nullptr);
    benchmark::DoNotOptimize(m.depth.data);
  }
}
BENCHMARK(BM_MakeGatherMaps)->Arg(0)->Arg(1)->ArgName("pooled")->Unit(benchmark::kMicrosecond);

}  // namespace
