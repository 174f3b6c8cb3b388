// probeless bench DIR... [--presets LIST] [--csv FILE] [--plot FILE.png] [--scaling]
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
  bool scaling = false;
  bool json = false;
};

std::string fmt(double v, const char* f = "%.2f") {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void print_row(const BenchRow& r) {
  std::printf("\n%s on %s (%zu frames)\n", r.preset.c_str(), r.recording.c_str(), r.frames);
  std::printf(
      "  end to end   %8s ms/frame  %6s fps   bare disparity %s ms  (pipeline/bare %s)  peak RSS %s MB\n",
      fmt(r.ms_per_frame_median).c_str(), fmt(r.fps, "%.1f").c_str(), fmt(r.bare_disparity_ms).c_str(),
      fmt(r.ratio_to_bare_disparity).c_str(), fmt(r.peak_rss_mb, "%.0f").c_str());
  std::printf("  stages (ms):");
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

int run(const BenchArgs& args) {
  std::vector<BenchRow> rows;
  ProgressBar progress("bench", args.dirs.size() * args.presets.size());
  std::size_t done = 0;
  for (const auto& dir : args.dirs)
    for (const auto& preset : args.presets) {
      rows.push_back(bench_preset(dir, preset, args.repeat));
      progress.update(++done);
    }
  progress.finish();
  for (const auto& r : rows) print_row(r);

  nlohmann::json scaling = nlohmann::json::array();
  if (args.scaling) {
    for (const auto& preset : args.presets) {
      const auto points = bench_resolution_scaling(args.dirs.front(), preset, {0.5, 1.0, 2.0});
      std::printf("\nresolution scaling, %s:", preset.c_str());
      nlohmann::json pj = nlohmann::json::array();
      for (const auto& p : points) {
        std::printf("  %dx%d %s ms (bare disparity %s ms)", p.width, p.height,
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
    for (const auto& r : rows)
      out.push_back({{"preset", r.preset},
                     {"recording", r.recording},
                     {"ms_per_frame_median", r.ms_per_frame_median},
                     {"fps", r.fps},
                     {"bare_disparity_ms", r.bare_disparity_ms},
                     {"ratio_to_bare_disparity", r.ratio_to_bare_disparity},
                     {"peak_rss_mb", r.peak_rss_mb},
                     {"stage_ms", r.stage_ms},
                     {"accuracy", r.accuracy}});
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
      cmd->add_option("--plot", args->plot, "write accuracy vs speed as PNG");
      cmd->add_option("--repeat", args->repeat, "passes over each recording")->check(CLI::Range(1, 100));
      cmd->add_flag("--scaling", args->scaling,
                    "also measure 320x240/640x480/1280x960 and 1/10/50 % shadow on the first recording");
      cmd->add_flag("--json", args->json, "print all results as one JSON line at the end");
      cmd->callback([args] { run_command("bench", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
