// Shadow detection on a 640x480 frame pair: the whole process() call (noise
// estimation on the subsample, the pass over the pixels, the vote, cleaning),
// on a synthetic pair and on the frames of the public demo recording as the
// pipeline hands them over (linearised, with their stereo disparity); and
// the selection its noise model's medians take (probeless/select.hpp).
#include "probeless/geometry.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/recording.hpp"
#include "probeless/response.hpp"
#include "probeless/select.hpp"
#include "probeless/shadow.hpp"
#include "probeless/stage_configs.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "build_paths.hpp"

namespace {

using namespace probeless;

struct Pair {
  LinearImage ref, now;
  cv::Mat disparity;
};

// Textured ground; in `now` a 120x80 shadow (bluish ratio) and a 60x200 object.
Pair make_pair() {
  const cv::Size size(640, 480);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> albedo(0.1f, 0.6f);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  Pair p{{cv::Mat(size, CV_32FC3), cv::Mat::zeros(size, CV_8UC1)},
         {cv::Mat(size, CV_32FC3), cv::Mat::zeros(size, CV_8UC1)},
         cv::Mat(size, CV_32F)};
  const cv::Vec3f r(0.30f, 0.33f, 0.38f);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const float a = albedo(rng);
      const cv::Vec3f lit(a, 0.9f * a, 0.8f * a);
      const bool shadow = x >= 300 && x < 420 && y >= 300 && y < 380;
      p.ref.rgb.at<cv::Vec3f>(y, x) = lit * (1 + noise(rng));
      cv::Vec3f now = lit * (1 + noise(rng));
      if (shadow) now = cv::Vec3f(now[0] * r[0], now[1] * r[1], now[2] * r[2]);
      p.now.rgb.at<cv::Vec3f>(y, x) = now;
      p.disparity.at<float>(y, x) = 10.0f + 0.02f * y;
    }
  return p;
}

// The left image seen from the right camera: right(x - round(d)) = left(x),
// as a diffuse scene would look.
cv::Mat right_view_of(const cv::Mat& left, const cv::Mat& disparity) {
  cv::Mat right(left.size(), CV_32FC3, cv::Scalar::all(0.2));
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) {
      const int xr = x - static_cast<int>(std::lround(disparity.at<float>(y, x)));
      if (xr >= 0) right.at<cv::Vec3f>(y, xr) = left.at<cv::Vec3f>(y, x);
    }
  return right;
}

// One compared frame: the detector holds the reference 0.5 s earlier; the
// timed call estimates noise and gain, classifies every pixel, votes, cleans and
// buffers the new frame (its images shared, not copied). With `stereo`, the right views
// are passed as the pipeline passes them, and the diffuse-surface test runs
// on every candidate.
void time_compared_frame(benchmark::State& state, bool stereo) {
  const Pair p = make_pair();
  cv::Mat disp_now = p.disparity.clone();
  disp_now(cv::Rect(200, 100, 60, 200)).setTo(30.0f);
  const cv::Mat right_ref = stereo ? right_view_of(p.ref.rgb, p.disparity) : cv::Mat();
  const cv::Mat right_now = stereo ? right_view_of(p.now.rgb, disp_now) : cv::Mat();
  ShadowDetector detector;
  TimePoint t{};
  std::int64_t verified = 0;
  for (auto _ : state) {
    state.PauseTiming();
    detector.reset();
    detector.process(t, 0, p.ref, p.disparity, {}, right_ref);
    state.ResumeTiming();
    auto r = detector.process(t + std::chrono::milliseconds(500), 1, p.now, disp_now, {}, right_now);
    verified = r.counts.verified;
    benchmark::DoNotOptimize(verified);
    t += std::chrono::seconds(2);
  }
  state.counters["verified"] = static_cast<double>(verified);
}

void BM_ShadowDetect640x480(benchmark::State& state) { time_compared_frame(state, false); }
BENCHMARK(BM_ShadowDetect640x480)->Unit(benchmark::kMillisecond);

void BM_ShadowDetect640x480Stereo(benchmark::State& state) { time_compared_frame(state, true); }
BENCHMARK(BM_ShadowDetect640x480Stereo)->Unit(benchmark::kMillisecond);

// The demo recording's frames as the shadow stage receives them in the fast
// preset: linear left image, disparity over the whole search range, right
// view as encoded. Null when ../shared/data/courtyard-demo is not beside the
// repository.
struct DemoFrame {
  TimePoint t;
  std::int64_t index = 0;
  LinearImage linear;
  cv::Mat disparity, right;
};

const std::vector<DemoFrame>* demo_frames() {
  static const std::vector<DemoFrame>* loaded = []() -> const std::vector<DemoFrame>* {
    const auto dir = probeless::test::source_dir() / ".." / "shared" / "data" / "courtyard-demo";
    if (!std::filesystem::exists(dir / "recording.json")) return nullptr;
    const RecordingReader reader(dir);
    const PipelineConfig config = preset_config("fast");
    auto* frames = new std::vector<DemoFrame>;
    for (std::size_t i = 0; i < reader.size(); ++i) {
      const Frame f = reader.load(i);
      frames->push_back({f.t, f.index,
                         linearise(f.left, reader.rig().camera.response, response_config(config)),
                         compute_disparity(f.left, f.right, disparity_config(config)), f.right});
    }
    return frames;
  }();
  return loaded;
}

// Every frame of the demo recording that has a reference lag_s before it,
// in turn: the reference is processed untimed, then the frame timed. The
// walker and its shadow, the stereo noise and the lighting are those the
// pipeline sees; counters are the means over the frames.
void BM_ShadowDetectDemo(benchmark::State& state) {
  const std::vector<DemoFrame>* frames = demo_frames();
  if (frames == nullptr) return state.SkipWithError("courtyard-demo not present");
  const ShadowConfig config = shadow_config(preset_config("fast"));
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (reference, frame)
  for (std::size_t i = 0; i < frames->size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (std::abs(seconds_between((*frames)[j].t, (*frames)[i].t) - config.lag_s) <=
          config.lag_tolerance_s) {
        pairs.emplace_back(j, i);
        break;
      }
  if (pairs.empty()) return state.SkipWithError("no frame pair lag_s apart");
  ShadowDetector detector(config);
  double candidates = 0, verified = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    const auto [j, i] = pairs[n++ % pairs.size()];
    const DemoFrame& ref = (*frames)[j];
    const DemoFrame& now = (*frames)[i];
    state.PauseTiming();
    detector.reset();
    detector.process(ref.t, ref.index, ref.linear, ref.disparity, {}, ref.right);
    state.ResumeTiming();
    const ShadowFrameResult r = detector.process(now.t, now.index, now.linear, now.disparity, {}, now.right);
    candidates += static_cast<double>(r.counts.candidates);
    verified += static_cast<double>(r.counts.verified);
  }
  state.counters["candidates"] = candidates / static_cast<double>(n);
  state.counters["verified"] = verified / static_cast<double>(n);
  state.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_ShadowDetectDemo)->Unit(benchmark::kMillisecond);

// The demo recording's frames in their order on one detector, as the
// pipeline runs it: the history is kept (frames age out of it), and the
// detector's own maps from the frame before are reused, so what is timed
// includes zeroing them again (at the cost of the pixels the frame before
// marked) and the eviction of the frames that leave the history. The frames
// without a reference 0.5 s earlier (the first two of each pass) only join
// the history; `compared` is the share of timed frames that were compared.
void BM_ShadowDetectDemoSequence(benchmark::State& state) {
  const std::vector<DemoFrame>* frames = demo_frames();
  if (frames == nullptr) return state.SkipWithError("courtyard-demo not present");
  ShadowDetector detector(shadow_config(preset_config("fast")));
  double compared = 0, verified = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    const std::size_t i = n++ % frames->size();
    if (i == 0) {
      state.PauseTiming();
      detector.reset();  // a new pass starts with an empty history
      state.ResumeTiming();
    }
    const DemoFrame& f = (*frames)[i];
    const ShadowFrameResult r = detector.process(f.t, f.index, f.linear, f.disparity, {}, f.right);
    compared += r.compared ? 1.0 : 0.0;
    verified += static_cast<double>(r.counts.verified);
  }
  state.counters["compared"] = compared / static_cast<double>(n);
  state.counters["verified"] = verified / static_cast<double>(n);
}
BENCHMARK(BM_ShadowDetectDemoSequence)->Unit(benchmark::kMillisecond);

// The noise model's and the exposure's selection: the median of n values
// with a stereo-like spread and ties (in 1/64 steps), from the same copy each
// time.
void BM_KthSmallest(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<float> values(n), work;
  cv::RNG rng(11);
  for (float& v : values) v = static_cast<float>(rng.uniform(0, 4096)) / 64.0f;
  double sum = 0;
  for (auto _ : state) {
    work = values;
    sum += probeless::median_inplace(work);
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_KthSmallest)->Arg(5000)->Arg(19200)->ArgName("n")->Unit(benchmark::kMicrosecond);

}  // namespace
