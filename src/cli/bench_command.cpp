// probeless bench DIR... [--presets LIST] [--threads N] [--csv FILE] [--plot FILE.png] [--markdown]
//                        [--scaling]
#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "probeless/bench.hpp"
#include "probeless/pipeline_config.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace probeless::cli {
namespace {

struct BenchArgs {
  std::vector<std::string> dirs;
  std::vector<std::string> presets{"fast", "balanced", "accurate"};
  std::string csv;
  std::string plot;
  int repeat = 2;
  int threads = 0;  // 0: the presets' (PipelineConfig::threads)
  bool markdown = false;
  bool scaling = false;
  bool json = false;
};

std::string fmt(double v, const char* f = "%.2f") {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// "throughput 27.4 fps (36.48 ms/frame), throughput / bare 0.24, latency p50 66.03 / p99 122.88 ms,
// CPU 63.53 ms/frame (50.19 beyond the bare disparity's)" for a span of a row.
std::string describe(const RunFigures& f, double bare_cpu_ms) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "throughput %s fps (%s ms/frame), throughput / bare %s, latency p50 %s / p99 %s ms, CPU %s "
                "ms/frame (%s beyond the bare disparity's)",
                fmt(f.throughput_fps, "%.1f").c_str(), fmt(f.ms_per_frame).c_str(),
                fmt(f.throughput_ratio).c_str(), fmt(f.latency_p50_ms).c_str(), fmt(f.latency_p99_ms).c_str(),
                fmt(f.cpu_ms_per_frame).c_str(), fmt(f.cpu_ms_per_frame - bare_cpu_ms).c_str());
  return buf;
}

// The same over recordings: medians, the slowest throughput, the worst p99.
std::string describe(const SummaryFigures& f) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "throughput %s fps (slowest %s), throughput / bare %s, latency p50 %s / p99 %s ms (worst), CPU "
      "%s ms/frame (%s beyond the bare disparity's)",
      fmt(f.throughput_fps, "%.1f").c_str(), fmt(f.min_throughput_fps, "%.1f").c_str(),
      fmt(f.throughput_ratio).c_str(), fmt(f.latency_p50_ms).c_str(), fmt(f.latency_p99_ms).c_str(),
      fmt(f.cpu_ms_per_frame).c_str(), fmt(f.cpu_beyond_disparity_ms).c_str());
  return buf;
}

void print_row(const BenchRow& r) {
  std::printf("\n%s on %s (%zu frames, %d threads)\n", r.preset.c_str(), r.recording.c_str(), r.whole.frames,
              r.threads);
  std::printf("  start-up %s ms (to frame %zu, the first with static maps)\n",
              fmt(r.startup_ms, "%.0f").c_str(), r.startup_frame);
  std::printf("  steady state over %zu frames: %s\n", r.steady.frames,
              describe(r.steady, r.bare_disparity_cpu_ms).c_str());
  std::printf("  whole run over %zu frames: %s\n", r.whole.frames,
              describe(r.whole, r.bare_disparity_cpu_ms).c_str());
  std::printf("  bare disparity %s ms (%s fps, CPU %s ms)  peak RSS %s MB\n",
              fmt(r.bare_disparity_ms).c_str(), fmt(1000.0 / r.bare_disparity_ms, "%.1f").c_str(),
              fmt(r.bare_disparity_cpu_ms).c_str(), fmt(r.peak_rss_mb, "%.0f").c_str());
  std::printf("  stages wall (ms):");
  for (const auto& [k, v] : r.stage_ms)
    if (k != "total") std::printf(" %s %s", k.c_str(), fmt(v).c_str());
  std::printf("\n");
  if (r.accuracy.is_object()) {
    std::printf("  accuracy:");
    for (const auto& [k, v] : r.accuracy.items())
      if (k != "recording" && k != "preset" && k != "frames" && k != "ms_per_frame_median")
        std::printf(" %s=%s", k.c_str(), v.dump().c_str());
    std::printf("\n");
  }
}

void print_summary(const BenchSummary& s) {
  std::printf("\n%s over %zu recordings: start-up %s ms (worst %s); peak RSS %s MB; k error %s %%\n",
              s.preset.c_str(), s.recordings, fmt(s.startup_ms, "%.0f").c_str(),
              fmt(s.max_startup_ms, "%.0f").c_str(), fmt(s.peak_rss_mb, "%.0f").c_str(),
              fmt(s.ratio_error * 100, "%.1f").c_str());
  std::printf("  steady state: %s\n", describe(s.steady).c_str());
  std::printf("  whole run: %s\n", describe(s.whole).c_str());
}

int run(const BenchArgs& args) {
  std::vector<BenchRow> rows;
  ProgressBar progress("bench", args.dirs.size() * args.presets.size());
  std::size_t done = 0;
  for (const auto& dir : args.dirs)
    for (const auto& preset : args.presets) {
      rows.push_back(bench_preset(dir, preset, args.repeat, args.threads));
      progress.update(++done);
    }
  progress.finish();
  for (const auto& r : rows) print_row(r);
  const std::vector<BenchSummary> summaries = summarise(rows);
  for (const auto& s : summaries) print_summary(s);
  if (args.markdown) std::printf("\n%s", bench_markdown(summaries).c_str());

  nlohmann::json scaling = nlohmann::json::array();
  if (args.scaling) {
    for (const auto& preset : args.presets) {
      const auto points = bench_resolution_scaling(args.dirs.front(), preset, {0.5, 1.0, 2.0});
      std::printf("\nresolution scaling, %s:", preset.c_str());
      nlohmann::json pj = nlohmann::json::array();
      for (const auto& p : points) {
        std::printf("  %dx%d %s ms/frame (bare disparity %s ms)", p.width, p.height,
                    fmt(p.ms_per_frame_median).c_str(), fmt(p.bare_disparity_ms).c_str());
        pj.push_back({{"width", p.width}, {"height", p.height}, {"ms", p.ms_per_frame_median}});
      }
      const double exponent = scaling_exponent(points);
      std::printf("\n  time ~ pixels^%s\n", fmt(exponent, "%.3f").c_str());
      const auto load = bench_shadow_load(args.dirs.front(), preset, {0.01, 0.10, 0.50});
      std::printf("shadow load, %s:", preset.c_str());
      nlohmann::json lj = nlohmann::json::array();
      for (const auto& l : load) {
        std::printf("  %.0f%%: shadow %s + samples %s + estimate %s ms (%lld verified)",
                    l.shadow_fraction * 100, fmt(l.shadow_ms).c_str(), fmt(l.samples_ms).c_str(),
                    fmt(l.estimate_ms).c_str(), static_cast<long long>(l.verified));
        lj.push_back({{"fraction", l.shadow_fraction},
                      {"shadow_ms", l.shadow_ms},
                      {"samples_ms", l.samples_ms},
                      {"estimate_ms", l.estimate_ms},
                      {"verified", l.verified}});
      }
      std::printf("\n");
      scaling.push_back(
          {{"preset", preset}, {"resolution", pj}, {"exponent", exponent}, {"shadow_load", lj}});
    }
  }
  if (!args.csv.empty()) {
    std::ofstream(args.csv) << bench_csv(rows);
    std::printf("\nwrote %s\n", args.csv.c_str());
  }
  if (!args.plot.empty()) {
    write_bench_plot(rows, args.plot);
    std::printf("wrote %s\n", args.plot.c_str());
  }
  if (args.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) out.push_back(bench_row_json(r));
    std::cout << nlohmann::json{{"rows", out}, {"scaling", scaling}}.dump() << "\n";
  }
  return 0;
}

const Registration reg{
    "bench", [](CLI::App& app) {
      auto args = std::make_shared<BenchArgs>();
      auto* cmd = app.add_subcommand("bench", "measure speed and accuracy of each preset");
      cmd->add_option("dirs", args->dirs, "recordings")->required()->check(CLI::ExistingDirectory);
      cmd->add_option("--presets", args->presets, "presets to run (comma-separated)")
          ->delimiter(',')
          ->check(CLI::IsMember(preset_names()));
      cmd->add_option("--csv", args->csv, "write one CSV row per preset and recording");
      cmd->add_option("--plot", args->plot, "write the presets' speed/accuracy Pareto front as PNG");
      cmd->add_option("--threads", args->threads, "frames in flight (default: the presets', 2)")
          ->check(CLI::Range(1, 64));
      cmd->add_flag("--markdown", args->markdown,
                    "print the summary over all recordings as a Markdown table");
      cmd->add_option("--repeat", args->repeat, "timed passes over each recording (after the accuracy pass)")
          ->check(CLI::Range(1, 100));
      cmd->add_flag("--scaling", args->scaling,
                    "also measure 320x240/640x480/1280x960 and 1/10/50 % shadow on the first recording");
      cmd->add_flag("--json", args->json, "print all results as one JSON line at the end");
      cmd->callback([args] { run_command("bench", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
