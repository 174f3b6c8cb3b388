// `probeless bench`: the speed/accuracy trade of each preset, measured.
//
// Every measurement runs in a child process of its own, so its peak resident
// memory (getrusage ru_maxrss of the child) is that run's alone.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace probeless {

struct BenchRow {
  std::string preset;
  std::string recording;
  std::size_t frames = 0;
  double ms_per_frame_median = 0;  // pipeline end to end (Pipeline::process), median over frames
  double fps = 0;                  // 1000 / ms_per_frame_median
  double bare_disparity_ms = 0;    // the preset's disparity computation alone, median (NaN: camera-supplied)
  double ratio_to_bare_disparity = 0;
  double peak_rss_mb = 0;
  std::map<std::string, double> stage_ms;  // median per stage
  nlohmann::json accuracy;                 // the eval keys (null without truth)
};

// Runs one preset over one recording (in a child process). `repeat` passes over
// the recording are timed, so short recordings give enough samples.
BenchRow bench_preset(const std::filesystem::path& recording, const std::string& preset, int repeat = 1);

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
// Accuracy (mean ratio error over RGB, or 0 without truth) against ms/frame, one
// point per row, the Pareto front drawn through the non-dominated ones.
void write_bench_plot(const std::vector<BenchRow>& rows, const std::filesystem::path& png);

}  // namespace probeless
