// The measurements behind `probeless bench`.
#include "eval/child_process.hpp"
#include "eval/stats.hpp"
#include "probeless/bench.hpp"
#include "probeless/eval.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_runner.hpp"
#include "probeless/recording.hpp"
#include "probeless/stage_configs.hpp"
#include "probeless/truth.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include <sys/resource.h>

namespace probeless {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double number_or_nan(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : NAN; }

// Median time of the preset's disparity computation alone over the frames.
double bare_disparity_ms(const std::vector<Frame>& frames, const PipelineConfig& config) {
  if (config.disparity_source == "camera" ||
      (config.disparity_source == "auto" && !frames.empty() && !frames.front().disparity.empty()))
    return NAN;  // the camera supplies it: nothing to compute
  const DisparityConfig d = disparity_config(config);
  std::vector<double> ms;
  for (const Frame& f : frames) {
    const auto start = Clock::now();
    const cv::Mat disp = compute_disparity(f.left, f.right, d);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return median_of_finite(ms);
}

std::vector<Frame> load_all(const RecordingReader& reader) {
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < reader.size(); ++i) frames.push_back(reader.load(i));
  return frames;
}

// Frames and rig resampled by `scale` (intrinsics about pixel centres; camera
// disparity scaled with the image).
std::pair<Rig, std::vector<Frame>> resampled(const Rig& rig, const std::vector<Frame>& frames, double scale) {
  Rig r = rig;
  r.camera.width = static_cast<int>(std::lround(rig.camera.width * scale));
  r.camera.height = static_cast<int>(std::lround(rig.camera.height * scale));
  r.camera.fx *= scale;
  r.camera.fy *= scale;
  r.camera.cx = (rig.camera.cx + 0.5) * scale - 0.5;
  r.camera.cy = (rig.camera.cy + 0.5) * scale - 0.5;
  const cv::Size size(r.camera.width, r.camera.height);
  const int interp = scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR;
  std::vector<Frame> out;
  for (const Frame& f : frames) {
    Frame g = f;
    cv::resize(f.left, g.left, size, 0, 0, interp);
    cv::resize(f.right, g.right, size, 0, 0, interp);
    if (!f.disparity.empty()) {
      cv::resize(f.disparity, g.disparity, size, 0, 0, cv::INTER_NEAREST);
      g.disparity *= scale;
    }
    out.push_back(std::move(g));
  }
  return {r, out};
}

}  // namespace

namespace {

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU milliseconds (user + system) of every thread of this process so far: the
// frames' own threads, the static scene's and OpenCV's workers alike.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec / 1e3; };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

// What the timed passes collect over a span of their frames (RunFigures).
struct SpanTimes {
  std::vector<double> latency_ms;                           // every frame
  std::vector<double> wall_ms_per_frame, cpu_ms_per_frame;  // one per pass
  std::vector<double> ratio;                                // one per pass
};

// What the timed passes of one preset over one recording collect.
struct PassTimes {
  std::map<std::string, std::vector<double>> stages;  // wall ms per stage, every frame
  SpanTimes whole, steady;
  std::vector<double> startup_ms, startup_frame;  // one per pass
};

// Adds a pass's start-up and steady state; returns its steady wall ms per frame.
double add_split(const std::vector<BenchReportTime>& reports, PassTimes& times) {
  const StartupSplit split = split_startup(reports);
  times.startup_ms.push_back(split.startup_ms);
  times.startup_frame.push_back(std::isfinite(split.startup_ms) ? static_cast<double>(split.startup_frame)
                                                                : NAN);
  SpanTimes& steady = times.steady;
  steady.latency_ms.insert(steady.latency_ms.end(), split.steady_latency_ms.begin(),
                           split.steady_latency_ms.end());
  if (std::isfinite(split.steady_ms_per_frame)) {
    steady.wall_ms_per_frame.push_back(split.steady_ms_per_frame);
    steady.cpu_ms_per_frame.push_back(split.steady_cpu_ms_per_frame);
  }
  return split.steady_ms_per_frame;
}

nlohmann::json span_json(const SpanTimes& t) {
  return {{"frames", t.latency_ms.size()},
          {"wall_ms", number_or_null(median_of_finite(t.wall_ms_per_frame))},
          {"cpu_ms", number_or_null(median_of_finite(t.cpu_ms_per_frame))},
          {"p50", number_or_null(quantile_of_finite(t.latency_ms, 0.5))},
          {"p99", number_or_null(quantile_of_finite(t.latency_ms, 0.99))},
          {"ratio", number_or_null(median_of_finite(t.ratio))}};
}

RunFigures figures_of(const nlohmann::json& v) {
  RunFigures f;
  f.frames = v["frames"].get<std::size_t>();
  f.ms_per_frame = number_or_nan(v["wall_ms"]);
  f.throughput_fps = f.ms_per_frame > 0 ? 1000.0 / f.ms_per_frame : NAN;
  f.latency_p50_ms = number_or_nan(v["p50"]);
  f.latency_p99_ms = number_or_nan(v["p99"]);
  f.cpu_ms_per_frame = number_or_nan(v["cpu_ms"]);
  f.throughput_ratio = number_or_nan(v["ratio"]);
  return f;
}

// One pass over the preloaded frames with a fresh pipeline; returns the wall
// milliseconds per frame and adds the pass's process CPU ms per frame and its
// start-up and steady state; `steady_ms` gets the steady wall ms per frame.
double timed_pass(const Rig& rig, const PipelineConfig& config, const std::vector<Frame>& frames,
                  PassTimes& times, double* steady_ms = nullptr) {
  Pipeline pipeline(rig, config);
  std::size_t next = 0;
  std::vector<BenchReportTime> reports;
  const double cpu_start = process_cpu_ms();
  const auto start = Clock::now();
  run_frames(
      pipeline,
      [&]() -> std::optional<Frame> {
        return next < frames.size() ? std::optional(frames[next++]) : std::nullopt;
      },
      [&](RunReport run) {
        for (const auto& [k, v] : run.report.timings_ms) times.stages[k].push_back(v);
        times.whole.latency_ms.push_back(run.latency_ms);
        const double at = ms_between(start, Clock::now());
        reports.push_back(
            {at - run.latency_ms, at, process_cpu_ms() - cpu_start, !pipeline.last_geometry().vsky.empty()});
      });
  const double n = static_cast<double>(std::max<std::size_t>(1, frames.size()));
  times.whole.cpu_ms_per_frame.push_back((process_cpu_ms() - cpu_start) / n);
  const double wall = ms_between(start, Clock::now()) / n;
  const double steady = add_split(reports, times);
  if (steady_ms) *steady_ms = steady;
  return wall;
}

nlohmann::json measure_preset(const fs::path& recording, const PipelineConfig& config, int repeat) {
  const RecordingReader reader(recording);
  nlohmann::json accuracy = nullptr;
  if (has_truth(recording)) {
    EvalOptions opt;
    opt.pipeline = config;
    accuracy = evaluate_recording(recording, opt);
  }
  const std::vector<Frame> all = load_all(reader);
  PassTimes times;
  std::vector<double> bare, bare_cpu;
  for (int p = 0; p < std::max(1, repeat); ++p) {
    double steady = NAN;
    const double wall = timed_pass(reader.rig(), config, all, times, &steady);
    // The bare disparity right after, so the machine's load is the same for both.
    const double cpu_before_bare = process_cpu_ms();
    bare.push_back(bare_disparity_ms(all, config));
    bare_cpu.push_back((process_cpu_ms() - cpu_before_bare) /
                       static_cast<double>(std::max<std::size_t>(1, all.size())));
    times.whole.wall_ms_per_frame.push_back(wall);
    times.whole.ratio.push_back(bare.back() / wall);
    if (std::isfinite(steady)) times.steady.ratio.push_back(bare.back() / steady);
  }
  nlohmann::json stage_json = nlohmann::json::object();
  for (const auto& [k, v] : times.stages) stage_json[k] = number_or_null(median_of_finite(v));
  return nlohmann::json{{"stages", stage_json},
                        {"whole", span_json(times.whole)},
                        {"steady", span_json(times.steady)},
                        {"bare", number_or_null(median_of_finite(bare))},
                        {"bare_cpu", number_or_null(median_of_finite(bare_cpu))},
                        {"startup_ms", number_or_null(median_of_finite(times.startup_ms))},
                        {"startup_frame", number_or_null(median_of_finite(times.startup_frame))},
                        {"accuracy", accuracy}};
}

}  // namespace

StartupSplit split_startup(const std::vector<BenchReportTime>& reports) {
  StartupSplit split;
  std::size_t s = 0;
  while (s < reports.size() && !reports[s].has_static_maps) ++s;
  if (s == reports.size()) return split;
  const double end = reports[s].reported_ms;
  split.startup_ms = end;
  split.startup_frame = s;
  std::size_t first = s + 1;  // frames that entered while the start-up ran waited behind it
  while (first < reports.size() && reports[first].handed_ms < end) ++first;
  split.first_steady = first;
  if (first >= reports.size()) return split;
  const BenchReportTime& before = reports[first - 1];
  const double n = static_cast<double>(reports.size() - first);
  for (std::size_t i = first; i < reports.size(); ++i)
    split.steady_latency_ms.push_back(reports[i].reported_ms - reports[i].handed_ms);
  split.steady_ms_per_frame = (reports.back().reported_ms - before.reported_ms) / n;
  split.steady_cpu_ms_per_frame = (reports.back().cpu_ms - before.cpu_ms) / n;
  return split;
}

BenchRow bench_preset(const fs::path& recording, const std::string& preset, int repeat, int threads) {
  PipelineConfig config = preset_config(preset);
  if (threads > 0) config.threads = threads;
  const ChildResult child = run_in_child([&] { return measure_preset(recording, config, repeat); });
  const nlohmann::json& v = child.value;
  BenchRow row;
  row.preset = preset;
  // "DIR/" names the recording by its last non-empty component.
  row.recording = (recording.has_filename() ? recording : recording.parent_path()).filename().string();
  row.threads = config.threads;
  for (const auto& [k, ms] : v["stages"].items()) row.stage_ms[k] = number_or_nan(ms);
  row.whole = figures_of(v["whole"]);
  row.steady = figures_of(v["steady"]);
  row.bare_disparity_ms = number_or_nan(v["bare"]);
  row.bare_disparity_cpu_ms = number_or_nan(v["bare_cpu"]);
  row.startup_ms = number_or_nan(v["startup_ms"]);
  const double startup_frame = number_or_nan(v["startup_frame"]);
  row.startup_frame = std::isfinite(startup_frame) ? static_cast<std::size_t>(startup_frame) : 0;
  row.peak_rss_mb = child.peak_rss_mb;
  row.accuracy = v["accuracy"];
  return row;
}

std::vector<ScalingPoint> bench_resolution_scaling(const fs::path& recording, const std::string& preset,
                                                   const std::vector<double>& scales) {
  std::vector<ScalingPoint> points;
  for (double scale : scales) {
    const ChildResult child = run_in_child([&] {
      const RecordingReader reader(recording);
      auto [rig, frames] = resampled(reader.rig(), load_all(reader), scale);
      PipelineConfig config = preset_config(preset);
      // The disparity search range grows with the image.
      config.num_disparities =
          std::clamp(static_cast<int>(std::lround(config.num_disparities * scale / 16.0)) * 16, 16, 512);
      PassTimes times;
      std::vector<double> wall;
      for (int pass = 0; pass < 2; ++pass) wall.push_back(timed_pass(rig, config, frames, times));
      return nlohmann::json{{"w", rig.camera.width},
                            {"h", rig.camera.height},
                            {"ms", number_or_null(median_of_finite(wall))},
                            {"bare", number_or_null(bare_disparity_ms(frames, config))}};
    });
    points.push_back({child.value["w"].get<int>(), child.value["h"].get<int>(),
                      number_or_nan(child.value["ms"]), number_or_nan(child.value["bare"])});
  }
  return points;
}

double scaling_exponent(const std::vector<ScalingPoint>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& p : points) {
    if (!(p.ms_per_frame_median > 0)) continue;
    const double x = std::log(static_cast<double>(p.width) * p.height), y = std::log(p.ms_per_frame_median);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
    ++n;
  }
  if (n < 2) return NAN;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

std::vector<ShadowLoadPoint> bench_shadow_load(const fs::path& recording, const std::string& preset,
                                               const std::vector<double>& fractions) {
  std::vector<ShadowLoadPoint> points;
  for (double fraction : fractions) {
    const ChildResult child = run_in_child([&] {
      const RecordingReader reader(recording);
      const Rig& rig = reader.rig();
      PipelineConfig config = preset_config(preset);
      Frame base = reader.load(0);
      // One disparity for both frames, supplied as the camera's: the static
      // scene, so only the shadow-dependent stages differ between fractions.
      if (base.disparity.empty())
        base.disparity = compute_disparity(base.left, base.right, disparity_config(config));
      config.disparity_source = "camera";
      // The shadow: random 16x16 blocks darkened with a bluish ratio, until the
      // fraction of the image is covered.
      cv::Mat mask = cv::Mat::zeros(base.left.size(), CV_8U);
      std::mt19937 rng(1234);
      const int block = 16;
      const double target = fraction * mask.total();
      while (cv::countNonZero(mask) < target) {
        const int x = static_cast<int>(rng() % static_cast<unsigned>(std::max(1, mask.cols - block)));
        const int y = static_cast<int>(rng() % static_cast<unsigned>(std::max(1, mask.rows - block)));
        mask(cv::Rect(x, y, block, block)).setTo(255);
      }
      Pipeline pipeline(rig, config);
      std::vector<double> shadow_ms, samples_ms, estimate_ms;
      std::int64_t verified = 0;
      const double interval = config.shadow_lag_s;
      for (int pair = 0; pair < 6; ++pair) {
        // Lit, then shadowed one lag later; pairs far enough apart to start afresh.
        for (int k = 0; k < 2; ++k) {
          Frame f = base;
          f.index = pair * 2 + k;
          f.t = base.t + std::chrono::milliseconds(static_cast<long long>((pair * 10 + k) * interval * 1000));
          if (k == 1) {
            // RGB in memory: red darkens most, blue least (the sky's blue shift).
            cv::Mat dark = base.left.clone(), scaled;
            cv::multiply(base.left, cv::Scalar(0.45, 0.5, 0.6), scaled);
            scaled.copyTo(dark, mask);
            f.left = dark;
          }
          const FrameReport r = pipeline.process(f);
          if (k == 1) {
            shadow_ms.push_back(r.timings_ms.at("shadow"));
            samples_ms.push_back(r.timings_ms.at("samples"));
            estimate_ms.push_back(r.timings_ms.at("estimate"));
            verified += pipeline.last_shadows().counts.verified;
          }
        }
      }
      return nlohmann::json{{"shadow", median_of_finite(shadow_ms)},
                            {"samples", median_of_finite(samples_ms)},
                            {"estimate", median_of_finite(estimate_ms)},
                            {"verified", verified / 6}};
    });
    points.push_back({fraction, number_or_nan(child.value["shadow"]), number_or_nan(child.value["samples"]),
                      number_or_nan(child.value["estimate"]), child.value["verified"].get<std::int64_t>()});
  }
  return points;
}

}  // namespace probeless
