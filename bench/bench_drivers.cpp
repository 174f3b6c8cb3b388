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

// Record mode's writer alone: courtyard frames (640x480, both views) written
// as a crash-safe recording (synced) or not, at PNG levels 0, 1 and 3, on 1
// to 3 image threads, into a directory under /tmp (the build machine's disk).
#include "probeless/recording.hpp"

#include "../tests/test_support.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace probeless;

void BM_RecordingWriter(benchmark::State& state) {
  const RecordingReader reader(test::courtyard_demo());
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < std::min<std::size_t>(reader.size(), 8); ++i) frames.push_back(reader.load(i));
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("probeless-bench-writer-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  RecordingWriteOptions options;
  options.png_level = static_cast<int>(state.range(0));
  options.synced = state.range(1) != 0;
  options.threads = static_cast<int>(state.range(2));
  std::size_t n = 0;
  const auto start = std::chrono::steady_clock::now();
  {
    RecordingWriter writer(dir, reader.rig(), options);
    for (auto _ : state) {
      Frame f = frames[n % frames.size()];
      f.t = frames.front().t + std::chrono::milliseconds(40 * static_cast<std::int64_t>(n));
      f.index = static_cast<std::int64_t>(n++);
      writer.write(f);
    }
    writer.flush();  // the frames still queued count too
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state.counters["fps"] = static_cast<double>(n) / seconds;
  std::uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += e.file_size();
  state.counters["MB_per_frame"] =
      static_cast<double>(bytes) / 1e6 / static_cast<double>(std::max<std::size_t>(n, 1));
  std::filesystem::remove_all(dir);
}
// Arguments: PNG level, synced, encoding threads.
BENCHMARK(BM_RecordingWriter)
    ->Args({0, 1, 1})
    ->Args({1, 1, 1})
    ->Args({3, 1, 1})
    ->Args({1, 0, 1})
    ->Args({0, 1, 2})
    ->Args({1, 1, 2})
    ->Args({1, 1, 3})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
