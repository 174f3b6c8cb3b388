// Live capture: frames of the courtyard recording served side by side by
// Aravis' in-process fake camera (1280x480 RGB8) and taken through the
// AravisSource, alone and followed by the balanced pipeline: the capture ->
// estimate rate a camera without its own disparity would get.
#if __has_include(<arv.h>)
#include "aravis/aravis_source.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/recording.hpp"

#include "../tests/drivers/aravis/fake_camera.hpp"
#include "../tests/test_support.hpp"

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

namespace {

using namespace probeless;

struct FakeCourtyard {
  RecordingReader reader{test::courtyard_demo()};
  std::unique_ptr<test::FakeCameraFeed> feed;
  std::unique_ptr<drivers::AravisSource> source;

  explicit FakeCourtyard(double frame_rate) {
    std::vector<cv::Mat> frames;
    for (std::size_t i = 0; i < std::min<std::size_t>(reader.size(), 30); ++i) {
      const Frame f = reader.load(i);
      cv::Mat both;
      cv::hconcat(f.left, f.right, both);
      frames.push_back(both);
    }
    feed = std::make_unique<test::FakeCameraFeed>(frames);
    drivers::AravisSettings s;
    s.fake_interface = true;
    drivers::AravisDeviceConfig d;
    d.id = "Fake_1";
    d.pixel_format = "RGB8";
    d.width = frames[0].cols;
    d.height = frames[0].rows;
    d.frame_rate = frame_rate;
    d.on_open = feed->installer();
    s.devices = {d};
    source = std::make_unique<drivers::AravisSource>(s, reader.rig(), SourceLogFn{});
  }
};

void BM_FakeCameraCapture(benchmark::State& state) {
  FakeCourtyard cam(static_cast<double>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cam.source->next());
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["drops"] = static_cast<double>(cam.source->stats().drops);
}
BENCHMARK(BM_FakeCameraCapture)->Arg(25)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FakeCameraToEstimate(benchmark::State& state) {
  FakeCourtyard cam(static_cast<double>(state.range(0)));
  Pipeline pipeline(cam.reader.rig(), preset_config("balanced"));
  for (auto _ : state) {
    const std::optional<Frame> f = cam.source->next();
    if (f) benchmark::DoNotOptimize(pipeline.process(*f));
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["drops"] = static_cast<double>(cam.source->stats().drops);
}
BENCHMARK(BM_FakeCameraToEstimate)->Arg(25)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
#endif
