// Live capture: frames of the courtyard recording served side by side
// (1280x480 RGB8) by Aravis' fake cameras and taken through the AravisSource,
// alone and followed by the balanced pipeline with its frames in flight, as
// probelessd runs them (run_frames): the capture -> estimate rate a camera
// without its own disparity would get.
// - in process (arv_enable_interface("Fake"), device Fake_1), and
// - over the GigE Vision protocol on loopback: an ArvGvFakeCamera in this
//   process on 127.0.0.1 (what arv-fake-gv-camera-0.8 runs), optionally
//   losing a share of its stream packets.
// Each run reports fps, drops and errors, and the CPU of each kind of thread
// (the fake camera's sender, Aravis' stream receiver, the pipeline's threads)
// per delivered frame, from /proc/self/task.
#if __has_include(<arv.h>)
#include "aravis/aravis_source.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/pipeline_runner.hpp"
#include "probeless/recording.hpp"

#include "../tests/drivers/aravis/fake_camera.hpp"
#include "../tests/drivers/aravis/fake_gv_camera.hpp"
#include "../tests/test_support.hpp"

#include <benchmark/benchmark.h>
#include <sys/file.h>

#include <opencv2/core.hpp>

#include <cctype>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace {

using namespace probeless;
using Clock = std::chrono::steady_clock;

std::vector<cv::Mat> courtyard_side_by_side(const RecordingReader& reader) {
  std::vector<cv::Mat> frames;
  for (std::size_t i = 0; i < std::min<std::size_t>(reader.size(), 30); ++i) {
    const Frame f = reader.load(i);
    cv::Mat both;
    cv::hconcat(f.left, f.right, both);
    frames.push_back(both);
  }
  return frames;
}

// CPU seconds (user + system) of this process's threads, summed by thread name.
std::map<std::string, double> thread_cpu_seconds() {
  std::map<std::string, double> out;
  const double tick = static_cast<double>(::sysconf(_SC_CLK_TCK));
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream stat(task.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const auto open = text.find('('), close = text.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::string name = text.substr(open + 1, close - open - 1);
    // Numbered workers (TBB's, the pipeline's) count as one kind.
    while (!name.empty() && std::isdigit(static_cast<unsigned char>(name.back()))) name.pop_back();
    std::istringstream fields(text.substr(close + 2));
    std::string field;
    double ticks = 0;
    for (int i = 3; i <= 15 && fields >> field; ++i)
      if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
    out[name] += ticks / tick;
  }
  return out;
}

// Reports each thread kind's CPU milliseconds per frame as counters.
void report_cpu(benchmark::State& state, const std::map<std::string, double>& before, std::size_t frames) {
  double total = 0;
  for (const auto& [name, seconds] : thread_cpu_seconds()) {
    const auto b = before.find(name);
    const double used = seconds - (b == before.end() ? 0.0 : b->second);
    total += used;
    if (used * 1000 / static_cast<double>(frames) >= 0.1)
      state.counters["cpu_ms:" + name] = used * 1000 / static_cast<double>(std::max<std::size_t>(frames, 1));
  }
  state.counters["cpu_ms_per_frame"] = total * 1000 / static_cast<double>(std::max<std::size_t>(frames, 1));
}

drivers::AravisDeviceConfig courtyard_device(const std::vector<cv::Mat>& frames, double frame_rate) {
  drivers::AravisDeviceConfig d;
  d.pixel_format = "RGB8";
  d.width = frames[0].cols;
  d.height = frames[0].rows;
  d.frame_rate = frame_rate;
  d.buffers = 16;
  return d;
}

struct FakeCourtyard {
  RecordingReader reader{test::courtyard_demo()};
  std::unique_ptr<test::FakeCameraFeed> feed;
  std::unique_ptr<drivers::AravisSource> source;

  explicit FakeCourtyard(double frame_rate) {
    const std::vector<cv::Mat> frames = courtyard_side_by_side(reader);
    feed = std::make_unique<test::FakeCameraFeed>(frames);
    drivers::AravisSettings s;
    s.fake_interface = true;
    drivers::AravisDeviceConfig d = courtyard_device(frames, frame_rate);
    d.id = "Fake_1";
    d.on_open = feed->installer();
    s.devices = {d};
    source = std::make_unique<drivers::AravisSource>(s, reader.rig(), SourceLogFn{});
  }
};

// The same frames from an ArvGvFakeCamera on 127.0.0.1, one at a time with
// the fake camera tests (they share the GigE Vision port).
struct GigECourtyard {
  RecordingReader reader{test::courtyard_demo()};
  std::unique_ptr<test::FakeCameraFeed> feed;
  int lock = ::open("/tmp/probeless-fake-gv-camera.lock", O_CREAT | O_RDWR, 0666);
  ArvGvFakeCamera* camera = nullptr;
  std::unique_ptr<drivers::AravisSource> source;

  GigECourtyard(double frame_rate, double lost_ratio, int packet_size) {
    if (lock >= 0) ::flock(lock, LOCK_EX);
    const std::vector<cv::Mat> frames = courtyard_side_by_side(reader);
    feed = std::make_unique<test::FakeCameraFeed>(frames);
    camera = arv_gv_fake_camera_new(test::kFakeGvAddress, "GV01");
    g_object_set(camera, "gvsp-lost-ratio", lost_ratio, nullptr);
    feed->install(arv_gv_fake_camera_get_fake_camera(camera));
    drivers::AravisSettings s;
    drivers::AravisDeviceConfig d = courtyard_device(frames, frame_rate);
    d.id = test::kFakeGvAddress;
    d.packet_size = packet_size;
    s.devices = {d};
    source = std::make_unique<drivers::AravisSource>(s, reader.rig(), SourceLogFn{});
  }
  ~GigECourtyard() {
    source.reset();
    if (camera) g_object_unref(camera);
    if (lock >= 0) ::close(lock);
  }
};

// `frames` frames from `source`, through the balanced pipeline (frames in
// flight) when `estimate`; fps over them, from the first frame on.
template <class Camera>
void run_capture(benchmark::State& state, Camera& cam, bool estimate, std::size_t frames) {
  Pipeline pipeline(cam.reader.rig(), preset_config("balanced"));
  // A lossy stream may complete few frames, and next() waits for one: the
  // source is stopped after a minute.
  std::mutex mutex;
  std::condition_variable done_cv;
  bool done = false;
  std::thread watchdog([&] {
    std::unique_lock lock(mutex);
    if (!done_cv.wait_for(lock, std::chrono::seconds(60), [&] { return done; })) cam.source->stop();
  });
  cam.source->next();  // the camera is streaming
  const SourceStats at_start = cam.source->stats();
  const auto cpu_before = thread_cpu_seconds();
  std::size_t delivered = 0;
  const auto start = Clock::now();
  for (auto _ : state) {
    auto next = [&]() -> std::optional<Frame> {
      while (delivered < frames) {
        std::optional<Frame> f = cam.source->next();
        if (!f) break;  // stopped
        ++delivered;
        return f;
      }
      return std::nullopt;
    };
    if (estimate)
      run_frames(pipeline, next, [](RunReport r) { benchmark::DoNotOptimize(r.report.illumination); });
    else
      while (std::optional<Frame> f = next()) benchmark::DoNotOptimize(f->left.data);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  {
    std::lock_guard lock(mutex);
    done = true;
  }
  done_cv.notify_all();
  watchdog.join();
  const SourceStats s = cam.source->stats();
  state.counters["fps"] = static_cast<double>(delivered) / seconds;
  state.counters["drops"] = static_cast<double>(s.drops - at_start.drops);
  state.counters["errors"] = static_cast<double>(s.errors - at_start.errors);
  state.counters["frames"] = static_cast<double>(delivered);
  state.counters["seconds"] = seconds;
  report_cpu(state, cpu_before, delivered);
}

// Arguments: camera rate (Hz), estimate (0 = capture only).
void BM_FakeCamera(benchmark::State& state) {
  FakeCourtyard cam(static_cast<double>(state.range(0)));
  run_capture(state, cam, state.range(1) != 0, 125);
}
BENCHMARK(BM_FakeCamera)
    ->ArgNames({"hz", "estimate"})
    ->Args({25, 0})
    ->Args({200, 0})
    ->Args({25, 1})
    ->Args({200, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Arguments: camera rate (Hz), estimate, stream packets lost per thousand,
// packet size (bytes; 0 = negotiated).
void BM_GigEFakeCamera(benchmark::State& state) {
  GigECourtyard cam(static_cast<double>(state.range(0)), static_cast<double>(state.range(2)) / 1000.0,
                    static_cast<int>(state.range(3)));
  run_capture(state, cam, state.range(1) != 0, 125);
  state.counters["packet_size"] = static_cast<double>(cam.source->packet_size());
}
BENCHMARK(BM_GigEFakeCamera)
    ->ArgNames({"hz", "estimate", "lost_permille", "packet"})
    ->Args({25, 0, 0, 0})
    ->Args({25, 0, 0, 8192})
    ->Args({200, 0, 0, 0})
    ->Args({200, 0, 0, 8192})
    ->Args({25, 1, 0, 0})
    ->Args({25, 1, 0, 8192})
    ->Args({25, 0, 10, 0})
    ->Args({25, 0, 10, 8192})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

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
