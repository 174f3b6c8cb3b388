// `probeless bench`: the speed/accuracy trade of each preset, measured.
//
// Every measurement runs in a child process of its own, so its peak resident
// memory (getrusage ru_maxrss of the child) is that run's alone.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace probeless {

struct BenchRow {
  std::string preset;
  std::string recording;
  std::size_t frames = 0;  // reports timed (every pass)
  int threads = 1;         // frames in flight (PipelineConfig::threads)
  // Frames per wall-clock second over the timed passes (frames overlapped),
  // median over passes, and its inverse.
  double throughput_fps = 0;
  double ms_per_frame = 0;
  // From a frame handed to the pipeline to its report, over every frame of the
  // timed passes (frames preloaded: the pipeline is never starved).
  double latency_p50_ms = 0, latency_p99_ms = 0;
  double cpu_ms_per_frame = 0;   // process CPU ms (all threads) per frame, median over passes
  double bare_disparity_ms = 0;  // the preset's disparity alone, median (NaN: camera-supplied)
  // Process CPU ms per frame of the bare-disparity passes, median over passes:
  // cpu_ms_per_frame minus this is what the pipeline costs beyond its disparity.
  double bare_disparity_cpu_ms = 0;
  // throughput / bare-disparity throughput (1000 / bare_disparity_ms), each
  // pass against a bare pass right after it, median over passes.
  double throughput_ratio = 0;
  // The figures above are of the whole run, start-up included. A daemon runs
  // for hours, so what it delivers is the steady state after its start-up:
  // - start-up: wall ms from the first frame handed over to the first report
  //   whose frame has its static maps (V_sky of the static scene), median
  //   over passes; `startup_frame` is that frame's index in the pass.
  // - steady state: the frames handed over after that report (not those that
  //   waited behind the start-up): throughput over the span from the report
  //   before the first of them to the last report, latency over them, process
  //   CPU over that span, and the throughput's ratio to the bare disparity's
  //   (each pass against its own bare pass, median over passes). NaN when no
  //   frame of a pass follows the start-up.
  double startup_ms = 0;
  std::size_t startup_frame = 0;
  std::size_t steady_frames = 0;  // every pass
  double steady_throughput_fps = 0, steady_ms_per_frame = 0;
  double steady_latency_p50_ms = 0, steady_latency_p99_ms = 0;
  double steady_cpu_ms_per_frame = 0;
  double steady_throughput_ratio = 0;
  double peak_rss_mb = 0;
  std::map<std::string, double> stage_ms;  // median wall ms per stage and frame
  nlohmann::json accuracy;                 // the eval keys (null without truth)
};

// When one report of a pass reached the sink, in ms from the pass's start.
struct BenchReportTime {
  double handed_ms = 0, reported_ms = 0;
  double cpu_ms = 0;  // process CPU ms since the pass's start, at the report
  bool has_static_maps = false;
};
// A pass's reports (in frame order) split into start-up and steady state as
// BenchRow defines them. Without a report with static maps, startup_ms is
// NaN; without steady frames, the steady figures are NaN.
struct StartupSplit {
  double startup_ms = NAN;
  std::size_t startup_frame = 0;
  std::size_t first_steady = 0;           // index of the first steady report
  std::vector<double> steady_latency_ms;  // one per steady report
  double steady_ms_per_frame = NAN, steady_cpu_ms_per_frame = NAN;
};
StartupSplit split_startup(const std::vector<BenchReportTime>& reports);

// Runs one preset over one recording (in a child process): an eval pass for
// the accuracy when the recording has truth, then `repeat` timed passes over
// the preloaded frames, each followed by a bare-disparity pass.
BenchRow bench_preset(const std::filesystem::path& recording, const std::string& preset, int repeat = 1,
                      int threads = 0);

// One preset over all recordings benched: medians of the rows' figures (the
// worst for latency and memory), and the accuracy plotted, the mean RGB ratio
// error (NaN when no recording has truth).
struct BenchSummary {
  std::string preset;
  std::size_t recordings = 0;
  double throughput_fps = 0, min_throughput_fps = 0;
  double throughput_ratio = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0;  // median, worst
  double cpu_ms_per_frame = 0, bare_disparity_ms = 0;
  double cpu_beyond_disparity_ms = 0;  // median over recordings of cpu - bare disparity cpu
  // Start-up and steady state (BenchRow): medians over recordings, the worst
  // for the start-up and the p99 latency.
  double startup_ms = 0, max_startup_ms = 0;
  double steady_throughput_fps = 0, min_steady_throughput_fps = 0;
  double steady_throughput_ratio = 0;
  double steady_latency_p50_ms = 0, steady_latency_p99_ms = 0;
  double steady_cpu_ms_per_frame = 0, steady_cpu_beyond_disparity_ms = 0;
  double peak_rss_mb = 0;                  // worst
  std::map<std::string, double> stage_ms;  // median over recordings
  double ratio_error = 0;                  // mean over recordings with truth
};
std::vector<BenchSummary> summarise(const std::vector<BenchRow>& rows);
// The mean RGB ratio error of a row (the plot's accuracy); NaN without truth.
double ratio_error_of(const BenchRow& row);
// The summaries as a Markdown table, one column per preset.
std::string bench_markdown(const std::vector<BenchSummary>& summaries);

// How cost grows: the preset at several resolutions (resampled frames).
struct ScalingPoint {
  int width = 0, height = 0;
  double ms_per_frame_median = 0;
  double bare_disparity_ms = 0;
};
std::vector<ScalingPoint> bench_resolution_scaling(const std::filesystem::path& recording,
                                                   const std::string& preset,
                                                   const std::vector<double>& scales);
// Exponent b of time = a * pixels^b (least squares on logs).
double scaling_exponent(const std::vector<ScalingPoint>& points);

// The shadow-dependent stages (shadow, samples, estimate) with a given fraction
// of the image newly in shadow, on a frame pair made from the recording's first frame.
struct ShadowLoadPoint {
  double shadow_fraction = 0;
  double shadow_ms = 0, samples_ms = 0, estimate_ms = 0;
  std::int64_t verified = 0;
};
std::vector<ShadowLoadPoint> bench_shadow_load(const std::filesystem::path& recording,
                                               const std::string& preset,
                                               const std::vector<double>& fractions);

std::string bench_csv(const std::vector<BenchRow>& rows);
// Accuracy (mean ratio error over RGB) against throughput: one small point per
// row, one large point per preset (its summary over the recordings), and the
// Pareto front through the presets no other beats on both.
void write_bench_plot(const std::vector<BenchRow>& rows, const std::filesystem::path& png);

}  // namespace probeless
