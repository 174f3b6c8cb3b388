// CSV, the Markdown summary and the speed/accuracy plot of `probeless bench`.
#include "eval/stats.hpp"
#include "probeless/bench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace probeless {

namespace {

const char* kAccuracyKeys[] = {
    "disparity_bad2_pct",   "disparity_density", "normal_median_err_deg",   "vsky_mae",
    "shadow_precision",     "shadow_recall",     "wet_false_positive_rate", "sun_present_accuracy",
    "ratio_rel_err_rgb",    "sky_color_err_deg", "sun_color_err_deg",       "level_tracking_rel_err",
    "sun_direction_err_deg"};
// The stages in pipeline order: the frame-local ones, then the stateful ones.
const char* kStages[] = {"linearise", "disparity", "geometry", "sun",     "exposure",
                         "gather",    "vsky",      "shadow",   "samples", "estimate"};

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string fixed(double v, const char* f) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string cell(const nlohmann::json& j) {
  if (j.is_number()) return num(j.get<double>());
  if (j.is_array()) {
    std::string s;
    for (const auto& e : j) s += (s.empty() ? "" : " ") + cell(e);
    return s;
  }
  return "";
}

double max_of_finite(const std::vector<double>& v) {
  double m = NAN;
  for (double x : v)
    if (std::isfinite(x) && !(x <= m)) m = x;
  return m;
}

double min_of_finite(const std::vector<double>& v) {
  double m = NAN;
  for (double x : v)
    if (std::isfinite(x) && !(x >= m)) m = x;
  return m;
}

double mean_of_finite(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n > 0 ? s / n : NAN;
}

BenchSummary summary_of(const std::string& preset, const std::vector<const BenchRow*>& rows) {
  std::vector<double> fps, ratio, p50, p99, cpu, bare, beyond, rss, err;
  std::vector<double> startup, steady_fps, steady_ratio, steady_p50, steady_p99, steady_cpu, steady_beyond;
  std::map<std::string, std::vector<double>> stages;
  for (const BenchRow* r : rows) {
    fps.push_back(r->throughput_fps);
    ratio.push_back(r->throughput_ratio);
    p50.push_back(r->latency_p50_ms);
    p99.push_back(r->latency_p99_ms);
    cpu.push_back(r->cpu_ms_per_frame);
    bare.push_back(r->bare_disparity_ms);
    beyond.push_back(r->cpu_ms_per_frame - r->bare_disparity_cpu_ms);
    rss.push_back(r->peak_rss_mb);
    err.push_back(ratio_error_of(*r));
    startup.push_back(r->startup_ms);
    steady_fps.push_back(r->steady_throughput_fps);
    steady_ratio.push_back(r->steady_throughput_ratio);
    steady_p50.push_back(r->steady_latency_p50_ms);
    steady_p99.push_back(r->steady_latency_p99_ms);
    steady_cpu.push_back(r->steady_cpu_ms_per_frame);
    steady_beyond.push_back(r->steady_cpu_ms_per_frame - r->bare_disparity_cpu_ms);
    for (const auto& [k, v] : r->stage_ms) stages[k].push_back(v);
  }
  BenchSummary s;
  s.preset = preset;
  s.recordings = rows.size();
  s.throughput_fps = median_of_finite(fps);
  s.min_throughput_fps = min_of_finite(fps);
  s.throughput_ratio = median_of_finite(ratio);
  s.latency_p50_ms = median_of_finite(p50);
  s.latency_p99_ms = max_of_finite(p99);
  s.cpu_ms_per_frame = median_of_finite(cpu);
  s.bare_disparity_ms = median_of_finite(bare);
  s.cpu_beyond_disparity_ms = median_of_finite(beyond);
  s.startup_ms = median_of_finite(startup);
  s.max_startup_ms = max_of_finite(startup);
  s.steady_throughput_fps = median_of_finite(steady_fps);
  s.min_steady_throughput_fps = min_of_finite(steady_fps);
  s.steady_throughput_ratio = median_of_finite(steady_ratio);
  s.steady_latency_p50_ms = median_of_finite(steady_p50);
  s.steady_latency_p99_ms = max_of_finite(steady_p99);
  s.steady_cpu_ms_per_frame = median_of_finite(steady_cpu);
  s.steady_cpu_beyond_disparity_ms = median_of_finite(steady_beyond);
  s.peak_rss_mb = max_of_finite(rss);
  for (const auto& [k, v] : stages) s.stage_ms[k] = median_of_finite(v);
  s.ratio_error = mean_of_finite(err);
  return s;
}

}  // namespace

double ratio_error_of(const BenchRow& r) {
  if (!r.accuracy.is_object() || !r.accuracy.contains("ratio_rel_err_rgb")) return NAN;
  const auto& e = r.accuracy["ratio_rel_err_rgb"];
  if (!e.is_array() || e.empty()) return NAN;
  double s = 0;
  for (const auto& c : e) {
    if (!c.is_number()) return NAN;
    s += c.get<double>();
  }
  return s / static_cast<double>(e.size());
}

std::vector<BenchSummary> summarise(const std::vector<BenchRow>& rows) {
  std::vector<std::string> presets;
  for (const auto& r : rows)
    if (std::find(presets.begin(), presets.end(), r.preset) == presets.end()) presets.push_back(r.preset);
  std::vector<BenchSummary> out;
  for (const auto& p : presets) {
    std::vector<const BenchRow*> of;
    for (const auto& r : rows)
      if (r.preset == p) of.push_back(&r);
    out.push_back(summary_of(p, of));
  }
  return out;
}

std::string bench_markdown(const std::vector<BenchSummary>& summaries) {
  std::ostringstream out;
  out << "|";
  for (const auto& s : summaries) out << " | " << s.preset;
  out << " |\n|---";
  for (std::size_t i = 0; i < summaries.size(); ++i) out << "|---";
  out << "|\n";
  auto row = [&](const std::string& label, auto&& text) {
    out << "| " << label;
    for (const auto& s : summaries) out << " | " << text(s);
    out << " |\n";
  };
  row("start-up ms, to the first report with static maps (worst)", [](const BenchSummary& s) {
    return fixed(s.startup_ms, "%.0f") + " (" + fixed(s.max_startup_ms, "%.0f") + ")";
  });
  row("steady state: throughput fps (slowest recording)", [](const BenchSummary& s) {
    return fixed(s.steady_throughput_fps, "%.1f") + " (" + fixed(s.min_steady_throughput_fps, "%.1f") + ")";
  });
  row("steady state: throughput / bare-disparity throughput",
      [](const BenchSummary& s) { return fixed(s.steady_throughput_ratio, "%.2f"); });
  row("steady state: latency p50 / p99 (worst) ms", [](const BenchSummary& s) {
    return fixed(s.steady_latency_p50_ms, "%.1f") + " / " + fixed(s.steady_latency_p99_ms, "%.1f");
  });
  row("steady state: CPU ms per frame (all threads)",
      [](const BenchSummary& s) { return fixed(s.steady_cpu_ms_per_frame, "%.1f"); });
  row("steady state: CPU ms per frame beyond the bare disparity's",
      [](const BenchSummary& s) { return fixed(s.steady_cpu_beyond_disparity_ms, "%.1f"); });
  row("whole run: throughput fps (slowest recording)", [](const BenchSummary& s) {
    return fixed(s.throughput_fps, "%.1f") + " (" + fixed(s.min_throughput_fps, "%.1f") + ")";
  });
  row("whole run: throughput / bare-disparity throughput",
      [](const BenchSummary& s) { return fixed(s.throughput_ratio, "%.2f"); });
  row("bare disparity ms", [](const BenchSummary& s) { return fixed(s.bare_disparity_ms, "%.1f"); });
  row("whole run: latency p50 / p99 (worst) ms", [](const BenchSummary& s) {
    return fixed(s.latency_p50_ms, "%.1f") + " / " + fixed(s.latency_p99_ms, "%.1f");
  });
  row("whole run: CPU ms per frame (all threads)",
      [](const BenchSummary& s) { return fixed(s.cpu_ms_per_frame, "%.1f"); });
  row("whole run: CPU ms per frame beyond the bare disparity's",
      [](const BenchSummary& s) { return fixed(s.cpu_beyond_disparity_ms, "%.1f"); });
  row("stages wall ms: disparity, geometry, gather, vsky, shadow, samples, estimate",
      [](const BenchSummary& s) {
        std::string t;
        for (const char* k : {"disparity", "geometry", "gather", "vsky", "shadow", "samples", "estimate"})
          t += (t.empty() ? "" : ", ") + fixed(s.stage_ms.count(k) ? s.stage_ms.at(k) : NAN, "%.1f");
        return t;
      });
  row("peak RSS (worst)", [](const BenchSummary& s) { return fixed(s.peak_rss_mb, "%.0f") + " MB"; });
  row("k error, mean RGB", [](const BenchSummary& s) { return fixed(s.ratio_error * 100, "%.1f") + " %"; });
  return out.str();
}

std::string bench_csv(const std::vector<BenchRow>& rows) {
  std::ostringstream out;
  out << "preset,recording,threads,frames,throughput_fps,ms_per_frame,latency_p50_ms,latency_p99_ms,"
         "cpu_ms_per_frame,bare_disparity_ms,bare_disparity_cpu_ms,throughput_ratio,startup_ms,startup_frame,"
         "steady_frames,steady_throughput_fps,steady_ms_per_frame,steady_latency_p50_ms,steady_latency_p99_"
         "ms,"
         "steady_cpu_ms_per_frame,steady_throughput_ratio,peak_rss_mb";
  for (const char* s : kStages) out << ",stage_" << s << "_ms";
  for (const char* k : kAccuracyKeys) out << "," << k;
  out << "\n";
  for (const auto& r : rows) {
    out << r.preset << "," << r.recording << "," << r.threads << "," << r.frames << ","
        << num(r.throughput_fps) << "," << num(r.ms_per_frame) << "," << num(r.latency_p50_ms) << ","
        << num(r.latency_p99_ms) << "," << num(r.cpu_ms_per_frame) << "," << num(r.bare_disparity_ms) << ","
        << num(r.bare_disparity_cpu_ms) << "," << num(r.throughput_ratio) << "," << num(r.startup_ms) << ","
        << r.startup_frame << "," << r.steady_frames << "," << num(r.steady_throughput_fps) << ","
        << num(r.steady_ms_per_frame) << "," << num(r.steady_latency_p50_ms) << ","
        << num(r.steady_latency_p99_ms) << "," << num(r.steady_cpu_ms_per_frame) << ","
        << num(r.steady_throughput_ratio) << "," << num(r.peak_rss_mb);
    for (const char* s : kStages) out << "," << (r.stage_ms.count(s) ? num(r.stage_ms.at(s)) : "");
    for (const char* k : kAccuracyKeys)
      out << "," << (r.accuracy.is_object() && r.accuracy.contains(k) ? cell(r.accuracy[k]) : "");
    out << "\n";
  }
  return out.str();
}

}  // namespace probeless
