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

// Throughput, latency and CPU over a span of the timed passes' frames: the
// whole run, or its steady state (BenchRow). NaN where the span is empty.
struct RunFigures {
  std::size_t frames = 0;  // reports in the span, every pass
  // Frames per wall-clock second (frames overlapped), median over passes, and
  // its inverse.
  double throughput_fps = NAN, ms_per_frame = NAN;
  // From a frame handed to the pipeline to its report, over every frame of the
  // span (frames preloaded: the pipeline is never starved).
  double latency_p50_ms = NAN, latency_p99_ms = NAN;
  double cpu_ms_per_frame = NAN;  // process CPU ms (all threads) per frame, median over passes
  // throughput / bare-disparity throughput (1000 / bare_disparity_ms), each
  // pass against a bare pass right after it, median over passes.
  double throughput_ratio = NAN;
};

struct BenchRow {
  std::string preset;
  std::string recording;
  int threads = 1;  // frames in flight (PipelineConfig::threads)
  // The whole run, start-up included. A daemon runs for hours, so what it
  // delivers is the steady state after its start-up:
  // - start-up: wall ms from the first frame handed over to the first report
  //   whose frame has its static maps (V_sky of the static scene), median
  //   over passes; `startup_frame` is that frame's index in the pass.
  // - steady state: the frames handed over after that report (not those that
  //   waited behind the start-up): throughput over the span from the report
  //   before the first of them to the last report, latency over them, process
  //   CPU over that span, and the throughput's ratio to the bare disparity's
  //   (each pass against its own bare pass, median over passes). NaN when no
  //   frame of a pass follows the start-up.
  RunFigures whole, steady;
  double startup_ms = 0;
  std::size_t startup_frame = 0;
  double bare_disparity_ms = 0;  // the preset's disparity alone, median (NaN: camera-supplied)
  // Process CPU ms per frame of the bare-disparity passes, median over passes:
  // a span's cpu_ms_per_frame minus this is what the pipeline costs beyond its
  // disparity.
  double bare_disparity_cpu_ms = 0;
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

// A span's figures (RunFigures) over the recordings benched: medians, the
// slowest recording's throughput and the worst p99 latency.
struct SummaryFigures {
  double throughput_fps = NAN, min_throughput_fps = NAN;
  double throughput_ratio = NAN;
  double latency_p50_ms = NAN, latency_p99_ms = NAN;  // median, worst
  double cpu_ms_per_frame = NAN;
  double cpu_beyond_disparity_ms = NAN;  // median over recordings of cpu - bare disparity cpu
};

// One preset over all recordings benched: the whole run's and the steady
// state's figures, medians of the rest (the worst for the start-up and
// memory), and the accuracy plotted, the mean RGB ratio error (NaN when no
// recording has truth).
struct BenchSummary {
  std::string preset;
  std::size_t recordings = 0;
  SummaryFigures whole, steady;
  double startup_ms = 0, max_startup_ms = 0;
  double bare_disparity_ms = 0;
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
// A row as `probeless bench --json` prints it (the CSV's names).
nlohmann::json bench_row_json(const BenchRow& row);
// Accuracy (mean ratio error over RGB) against throughput: one small point per
// row, one large point per preset (its summary over the recordings), and the
// Pareto front through the presets no other beats on both.
void write_bench_plot(const std::vector<BenchRow>& rows, const std::filesystem::path& png);

}  // namespace probeless
