// bench_preset on a small synthetic recording: the figures a bench row reports
// are measured, finite and consistent with each other (no timing thresholds:
// speed itself is measured only by the bench).
#include "probeless/bench.hpp"
#include "probeless/synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>

namespace probeless {
namespace {

SynthConfig small_scene() {
  SynthConfig c;
  c.width = 160;
  c.height = 120;
  c.frames = 6;
  c.sky_samples = 16;
  c.occluder_sky_samples = 8;
  return c;
}

TEST(BenchRun, ARowReportsMeasuredTimesCpuAndMemory) {
  test::TempDir dir;
  write_synthetic_recording(dir.path(), small_scene());
  const BenchRow row = bench_preset(dir.path(), "fast", 2, 2);
  EXPECT_EQ(row.preset, "fast");
  EXPECT_EQ(row.threads, 2);
  EXPECT_EQ(row.whole.frames, 12u);  // every frame of both passes
  EXPECT_GT(row.whole.ms_per_frame, 0);
  EXPECT_NEAR(row.whole.throughput_fps * row.whole.ms_per_frame, 1000.0, 1e-6);
  // CPU of the whole process over the timed passes (getrusage), not a sum of
  // stage wall times: positive, and at most what every core could have spent
  // (2 frames in flight plus the static scene's thread and OpenCV's workers
  // cannot exceed the machine's cores times the wall time).
  ASSERT_TRUE(std::isfinite(row.whole.cpu_ms_per_frame));
  EXPECT_GT(row.whole.cpu_ms_per_frame, 0);
  const double cores = std::max(1u, std::thread::hardware_concurrency());
  EXPECT_LE(row.whole.cpu_ms_per_frame, row.whole.ms_per_frame * cores * 1.05 + 1.0);
  EXPECT_TRUE(std::isfinite(row.bare_disparity_ms));
  ASSERT_TRUE(std::isfinite(row.bare_disparity_cpu_ms));  // the bare passes' own process CPU
  EXPECT_GT(row.bare_disparity_cpu_ms, 0);
  EXPECT_GT(row.peak_rss_mb, 1);
  ASSERT_TRUE(row.stage_ms.count("disparity"));
  EXPECT_GT(row.stage_ms.at("disparity"), 0);
  EXPECT_TRUE(row.accuracy.is_object());  // synthetic recordings carry truth
}

// The start-up ends with the first frame's report (it waits for its own static
// maps); with two frames in flight the second frame entered while it ran and
// waited behind it, so the steady state is frames 2..5 of each pass.
TEST(BenchRun, StartUpEndsWithTheFirstFrameAndTheSteadyStateFollowsIt) {
  test::TempDir dir;
  write_synthetic_recording(dir.path(), small_scene());
  const BenchRow row = bench_preset(dir.path(), "fast", 2, 2);
  EXPECT_EQ(row.startup_frame, 0u);
  // 4 of each pass; 5 in a pass where the second frame was handed over only
  // after the first one's report (a thread started late on a loaded machine).
  EXPECT_GE(row.steady.frames, 8u);
  EXPECT_LE(row.steady.frames, 10u);
  ASSERT_TRUE(std::isfinite(row.startup_ms));
  EXPECT_GT(row.startup_ms, 0);
  EXPECT_LT(row.startup_ms, row.whole.ms_per_frame * 6);  // within the pass
  ASSERT_TRUE(std::isfinite(row.steady.ms_per_frame));
  EXPECT_NEAR(row.steady.throughput_fps * row.steady.ms_per_frame, 1000.0, 1e-6);
  EXPECT_GT(row.steady.latency_p50_ms, 0);
  EXPECT_LE(row.steady.latency_p50_ms, row.steady.latency_p99_ms);
  EXPECT_GT(row.steady.cpu_ms_per_frame, 0);
  EXPECT_TRUE(std::isfinite(row.steady.throughput_ratio));
  EXPECT_GT(row.steady.throughput_ratio, 0);
}

// One frame at a time: the second frame enters only after the first one's
// report, so every frame after the first is steady.
TEST(BenchRun, OneFrameInFlightMakesEveryLaterFrameSteady) {
  test::TempDir dir;
  write_synthetic_recording(dir.path(), small_scene());
  const BenchRow row = bench_preset(dir.path(), "fast", 1, 1);
  EXPECT_EQ(row.startup_frame, 0u);
  EXPECT_EQ(row.steady.frames, 5u);
}

// The split itself, on made-up report times: frame 0 has no static maps
// (a bad frame), frame 1 ends the start-up at 1000 ms; frame 2 entered at
// 10 ms and waited behind it; frames 3..5 entered after it.
TEST(SplitStartup, TheStartUpEndsAtTheFirstReportWithStaticMaps) {
  const std::vector<BenchReportTime> reports = {{0, 5, 4, false},         {1, 1000, 900, true},
                                                {10, 1100, 1000, true},   {1000, 1200, 1100, true},
                                                {1100, 1300, 1160, true}, {1200, 1500, 1300, true}};
  const StartupSplit split = split_startup(reports);
  EXPECT_DOUBLE_EQ(split.startup_ms, 1000);
  EXPECT_EQ(split.startup_frame, 1u);
  EXPECT_EQ(split.first_steady, 3u);
  ASSERT_EQ(split.steady_latency_ms.size(), 3u);
  EXPECT_DOUBLE_EQ(split.steady_latency_ms[0], 200);
  EXPECT_DOUBLE_EQ(split.steady_latency_ms[2], 300);
  EXPECT_DOUBLE_EQ(split.steady_ms_per_frame, (1500.0 - 1100.0) / 3);  // from frame 2's report on
  EXPECT_DOUBLE_EQ(split.steady_cpu_ms_per_frame, (1300.0 - 1000.0) / 3);
}

TEST(SplitStartup, NoStaticMapsOrNothingAfterTheStartUp) {
  const StartupSplit none = split_startup({{0, 5, 4, false}, {1, 9, 8, false}});
  EXPECT_TRUE(std::isnan(none.startup_ms));
  EXPECT_TRUE(none.steady_latency_ms.empty());
  EXPECT_TRUE(std::isnan(none.steady_ms_per_frame));
  const StartupSplit only = split_startup({{0, 500, 400, true}, {1, 600, 500, true}});
  EXPECT_DOUBLE_EQ(only.startup_ms, 500);
  EXPECT_TRUE(only.steady_latency_ms.empty());  // frame 1 entered during the start-up
  EXPECT_TRUE(std::isnan(only.steady_ms_per_frame));
}

}  // namespace
}  // namespace probeless
