// run_jobs keeps order and overlaps jobs; run_frames gives exactly the reports
// of one frame at a time, on a synthetic recording with a pan-tilt move, a
// source gap and a bad frame mid-stream, and on the public demo recording.
#include "probeless/pipeline_runner.hpp"

#include "probeless/pipeline_config.hpp"
#include "probeless/publish.hpp"
#include "probeless/recording.hpp"
#include "probeless/synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <thread>

using namespace probeless;

namespace {

struct Job {
  int id = 0;
  int prepared = -1;
};

// Jobs 0..n-1; finish records the order it saw them in.
std::vector<int> run_counted(int threads, int n, const std::function<void(Job&)>& prepare) {
  int next = 0;
  std::vector<int> finished;
  run_jobs<Job>(
      threads, [&]() -> std::optional<Job> { return next < n ? std::optional(Job{next++}) : std::nullopt; },
      prepare,
      [&](Job& j) {
        EXPECT_EQ(j.prepared, j.id) << "job " << j.id << " finished before it was prepared";
        finished.push_back(j.id);
      });
  return finished;
}

std::vector<int> iota(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

}  // namespace

TEST(RunJobs, FinishesInOrderWhenPreparationsCompleteOutOfOrder) {
  for (int threads : {1, 2, 4}) {
    // Even jobs take longer to prepare than odd ones, so later jobs are ready first.
    const auto finished = run_counted(threads, 24, [](Job& j) {
      if (j.id % 2 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
      j.prepared = j.id;
    });
    EXPECT_EQ(finished, iota(24)) << threads << " threads";
  }
}

TEST(RunJobs, PreparesTheNextJobWhileOneFinishes) {
  // Job 0's finish waits until job 1's preparation has begun: that happens
  // only if the two overlap (it would otherwise wait out the 10 s guard).
  std::mutex m;
  std::condition_variable cv;
  bool second_started = false;
  bool overlapped = false;
  int next = 0;
  run_jobs<Job>(
      2, [&]() -> std::optional<Job> { return next < 3 ? std::optional(Job{next++}) : std::nullopt; },
      [&](Job& j) {
        if (j.id == 1) {
          std::lock_guard lock(m);
          second_started = true;
          cv.notify_all();
        }
        j.prepared = j.id;
      },
      [&](Job& j) {
        if (j.id != 0) return;
        std::unique_lock lock(m);
        overlapped = cv.wait_for(lock, std::chrono::seconds(10), [&] { return second_started; });
      });
  EXPECT_TRUE(overlapped);
}

TEST(RunJobs, OneThreadFinishesEachJobBeforeTheNextIsRead) {
  int next = 0, in_flight = 0, most = 0;
  run_jobs<Job>(
      1,
      [&]() -> std::optional<Job> {
        if (next >= 5) return std::nullopt;
        most = std::max(most, ++in_flight);
        return Job{next++};
      },
      [](Job& j) { j.prepared = j.id; }, [&](Job&) { --in_flight; });
  EXPECT_EQ(most, 1);
  EXPECT_EQ(next, 5);
}

TEST(RunJobs, AnExceptionStopsTheRunAndReachesTheCaller) {
  for (int threads : {1, 2}) {
    EXPECT_THROW(run_counted(threads, 10,
                             [](Job& j) {
                               if (j.id == 4) throw std::runtime_error("job 4 refused");
                               j.prepared = j.id;
                             }),
                 std::runtime_error);
  }
}

namespace {

// A report as `probeless replay --json` prints it, without its timings (the
// host clock, latency and stage times differ from run to run).
std::string replay_line(FrameReport report) {
  report.timings_ms.clear();
  publish::PublishedReport pub;
  pub.report = std::move(report);
  return publish::to_line(publish::illum_message(pub, publish::VectorFrame::Enu)) + pub.report.warning;
}

// The static V_sky the pipeline reports after a frame, as its bytes: it is
// updated beside the frames, and must not depend on how fast that ran.
std::string static_vsky_of(const Pipeline& pipeline) {
  const cv::Mat& v = pipeline.last_geometry().vsky;
  if (v.empty()) return " no V_sky";
  const cv::Mat c = v.isContinuous() ? v : v.clone();
  return " V_sky " + std::to_string(std::hash<std::string_view>{}(
                         std::string_view(reinterpret_cast<const char*>(c.data), c.total() * c.elemSize())));
}

std::vector<std::string> run_with(const Rig& rig, PipelineConfig config, const std::vector<Frame>& frames,
                                  int threads) {
  config.threads = threads;
  Pipeline pipeline(rig, config);
  std::size_t next = 0;
  std::vector<std::string> lines;
  run_frames(
      pipeline,
      [&]() -> std::optional<Frame> {
        return next < frames.size() ? std::optional(frames[next++]) : std::nullopt;
      },
      [&](RunReport run) {
        EXPECT_EQ(run.report.illumination.frame_index, run.frame.index);
        if (run.report.warning.empty()) {
          EXPECT_TRUE(run.report.timings_ms.count("total"));
        }
        EXPECT_GE(run.latency_ms, 0.0);
        lines.push_back(replay_line(run.report) + static_vsky_of(pipeline));
      });
  return lines;
}

std::vector<std::string> one_at_a_time(const Rig& rig, const PipelineConfig& config,
                                       const std::vector<Frame>& frames) {
  Pipeline pipeline(rig, config);
  std::vector<std::string> lines;
  for (const Frame& f : frames) {
    const std::string report = replay_line(pipeline.process(f));
    lines.push_back(report + static_vsky_of(pipeline));
  }
  return lines;
}

void expect_same_lines(const std::vector<std::string>& a, const std::vector<std::string>& b,
                       const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << what << ", report " << i;
}

}  // namespace

TEST(RunFrames, OverlappedFramesGiveTheReportsOfOneFrameAtATime) {
  test::TempDir tmp;
  SynthConfig scene;
  scene.width = 240;
  scene.height = 180;
  scene.frames = 10;
  scene.sky_samples = 36;
  scene.occluder_sky_samples = 16;
  write_synthetic_recording(tmp.path(), scene);
  const RecordingReader reader(tmp.path());
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < reader.size(); ++i) {
    Frame f = reader.load(i);
    f.pan_deg = i < 4 ? 0.0 : 12.0;  // the head turns before frame 4
    f.tilt_deg = 0.0;
    f.after_gap = i == 7;  // and the camera is lost and reopened before frame 7
    if (i == 5) f.left = cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(9));  // a frame the pipeline refuses
    frames.push_back(std::move(f));
  }
  const PipelineConfig config = preset_config("fast");
  const auto reference = one_at_a_time(reader.rig(), config, frames);
  EXPECT_NE(reference[5].find("size"), std::string::npos) << reference[5];
  expect_same_lines(reference, run_with(reader.rig(), config, frames, 1), "1 thread");
  expect_same_lines(reference, run_with(reader.rig(), config, frames, 2), "2 threads");
  expect_same_lines(reference, run_with(reader.rig(), config, frames, 3), "3 threads");
}

TEST(RunFrames, OverlappedFramesGiveTheSameReportsOnTheDemoRecording) {
  PROBELESS_REQUIRE_DEMO(demo);
  const RecordingReader reader(demo);
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < reader.size(); ++i) frames.push_back(reader.load(i));
  const PipelineConfig config = preset_config("fast");
  expect_same_lines(run_with(reader.rig(), config, frames, 1), run_with(reader.rig(), config, frames, 2),
                    "courtyard-demo");
}
