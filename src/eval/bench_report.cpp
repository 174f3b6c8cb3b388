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

// A span's figures over the rows: medians, the slowest throughput, the worst p99.
SummaryFigures summary_figures(const std::vector<const BenchRow*>& rows, RunFigures BenchRow::*span) {
  std::vector<double> fps, ratio, p50, p99, cpu, beyond;
  for (const BenchRow* r : rows) {
    const RunFigures& f = r->*span;
    fps.push_back(f.throughput_fps);
    ratio.push_back(f.throughput_ratio);
    p50.push_back(f.latency_p50_ms);
    p99.push_back(f.latency_p99_ms);
    cpu.push_back(f.cpu_ms_per_frame);
    beyond.push_back(f.cpu_ms_per_frame - r->bare_disparity_cpu_ms);
  }
  SummaryFigures s;
  s.throughput_fps = median_of_finite(fps);
  s.min_throughput_fps = min_of_finite(fps);
  s.throughput_ratio = median_of_finite(ratio);
  s.latency_p50_ms = median_of_finite(p50);
  s.latency_p99_ms = max_of_finite(p99);
  s.cpu_ms_per_frame = median_of_finite(cpu);
  s.cpu_beyond_disparity_ms = median_of_finite(beyond);
  return s;
}

BenchSummary summary_of(const std::string& preset, const std::vector<const BenchRow*>& rows) {
  std::vector<double> bare, rss, err, startup;
  std::map<std::string, std::vector<double>> stages;
  for (const BenchRow* r : rows) {
    bare.push_back(r->bare_disparity_ms);
    rss.push_back(r->peak_rss_mb);
    err.push_back(ratio_error_of(*r));
    startup.push_back(r->startup_ms);
    for (const auto& [k, v] : r->stage_ms) stages[k].push_back(v);
  }
  BenchSummary s;
  s.preset = preset;
  s.recordings = rows.size();
  s.whole = summary_figures(rows, &BenchRow::whole);
  s.steady = summary_figures(rows, &BenchRow::steady);
  s.bare_disparity_ms = median_of_finite(bare);
  s.startup_ms = median_of_finite(startup);
  s.max_startup_ms = max_of_finite(startup);
  s.peak_rss_mb = max_of_finite(rss);
  for (const auto& [k, v] : stages) s.stage_ms[k] = median_of_finite(v);
  s.ratio_error = mean_of_finite(err);
  return s;
}

// The CSV / JSON names of a span's figures, in RunFigures' order, after `prefix`.
std::vector<std::pair<std::string, double>> span_fields(const std::string& prefix, const RunFigures& f) {
  return {
      {prefix + "throughput_fps", f.throughput_fps},     {prefix + "ms_per_frame", f.ms_per_frame},
      {prefix + "latency_p50_ms", f.latency_p50_ms},     {prefix + "latency_p99_ms", f.latency_p99_ms},
      {prefix + "cpu_ms_per_frame", f.cpu_ms_per_frame}, {prefix + "throughput_ratio", f.throughput_ratio}};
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
  const auto span_rows = [&](const std::string& name, SummaryFigures BenchSummary::*span) {
    row(name + ": throughput fps (slowest recording)", [&](const BenchSummary& s) {
      const SummaryFigures& f = s.*span;
      return fixed(f.throughput_fps, "%.1f") + " (" + fixed(f.min_throughput_fps, "%.1f") + ")";
    });
    row(name + ": throughput / bare-disparity throughput",
        [&](const BenchSummary& s) { return fixed((s.*span).throughput_ratio, "%.2f"); });
    row(name + ": latency p50 / p99 (worst) ms", [&](const BenchSummary& s) {
      return fixed((s.*span).latency_p50_ms, "%.1f") + " / " + fixed((s.*span).latency_p99_ms, "%.1f");
    });
    row(name + ": CPU ms per frame (all threads)",
        [&](const BenchSummary& s) { return fixed((s.*span).cpu_ms_per_frame, "%.1f"); });
    row(name + ": CPU ms per frame beyond the bare disparity's",
        [&](const BenchSummary& s) { return fixed((s.*span).cpu_beyond_disparity_ms, "%.1f"); });
  };
  span_rows("steady state", &BenchSummary::steady);
  span_rows("whole run", &BenchSummary::whole);
  row("bare disparity ms", [](const BenchSummary& s) { return fixed(s.bare_disparity_ms, "%.1f"); });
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
  // One row's columns: the whole run's, the bare disparity, the start-up and
  // the steady state's, memory, the stages and the accuracy.
  const auto columns = [](const BenchRow& r) {
    std::vector<std::pair<std::string, std::string>> c = {{"preset", r.preset},
                                                          {"recording", r.recording},
                                                          {"threads", std::to_string(r.threads)},
                                                          {"frames", std::to_string(r.whole.frames)}};
    for (const auto& [k, v] : span_fields("", r.whole)) c.emplace_back(k, num(v));
    c.emplace_back("bare_disparity_ms", num(r.bare_disparity_ms));
    c.emplace_back("bare_disparity_cpu_ms", num(r.bare_disparity_cpu_ms));
    c.emplace_back("startup_ms", num(r.startup_ms));
    c.emplace_back("startup_frame", std::to_string(r.startup_frame));
    c.emplace_back("steady_frames", std::to_string(r.steady.frames));
    for (const auto& [k, v] : span_fields("steady_", r.steady)) c.emplace_back(k, num(v));
    c.emplace_back("peak_rss_mb", num(r.peak_rss_mb));
    for (const char* s : kStages)
      c.emplace_back(std::string("stage_") + s + "_ms", r.stage_ms.count(s) ? num(r.stage_ms.at(s)) : "");
    for (const char* k : kAccuracyKeys)
      c.emplace_back(k, r.accuracy.is_object() && r.accuracy.contains(k) ? cell(r.accuracy[k]) : "");
    return c;
  };
  const auto line = [](const auto& cells, auto&& field) {
    std::string s;
    for (const auto& c : cells) s += (s.empty() ? "" : ",") + field(c);
    return s + "\n";
  };
  std::ostringstream out;
  out << line(columns(BenchRow{}), [](const auto& c) { return c.first; });
  for (const auto& r : rows) out << line(columns(r), [](const auto& c) { return c.second; });
  return out.str();
}

nlohmann::json bench_row_json(const BenchRow& r) {
  nlohmann::json j = {{"preset", r.preset},
                      {"recording", r.recording},
                      {"threads", r.threads},
                      {"frames", r.whole.frames},
                      {"bare_disparity_ms", r.bare_disparity_ms},
                      {"bare_disparity_cpu_ms", r.bare_disparity_cpu_ms},
                      {"startup_ms", r.startup_ms},
                      {"startup_frame", r.startup_frame},
                      {"steady_frames", r.steady.frames},
                      {"peak_rss_mb", r.peak_rss_mb},
                      {"stage_ms", r.stage_ms},
                      {"accuracy", r.accuracy}};
  for (const auto& [k, v] : span_fields("", r.whole)) j[k] = v;
  for (const auto& [k, v] : span_fields("steady_", r.steady)) j[k] = v;
  return j;
}

}  // namespace probeless
