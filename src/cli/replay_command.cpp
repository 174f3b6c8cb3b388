// probeless replay DIR [--json]: the pipeline over a recording, one object per frame.
#include "cli/commands.hpp"
#include "cli/debug_output.hpp"
#include "cli/pipeline_options.hpp"
#include "cli/progress.hpp"
#include "probeless/exit_codes.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_runner.hpp"
#include "probeless/publish.hpp"
#include "probeless/recording.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace probeless::cli {
namespace {

struct ReplayArgs {
  std::string dir;
  bool json = false;
  std::string frame = "enu";
  std::string debug_dir;
  PipelineOptions pipeline;
};

void print_text(const FrameReport& r) {
  const Illumination& il = r.illumination;
  std::printf(
      "frame %lld %s  %-16s sun %s  k = %.3f %.3f %.3f  shadow %.2f  conf %.2f  votes %lld%s  %.1f ms\n",
      static_cast<long long>(il.frame_index), format_iso8601_utc(il.t).c_str(), to_string(il.model),
      il.sun_present                           ? "yes"
      : il.sun_presence == SunPresence::Absent ? "no "
                                               : "?  ",
      il.ratio_sun_over_sky[0], il.ratio_sun_over_sky[1], il.ratio_sun_over_sky[2], il.shadow_intensity,
      il.confidence, static_cast<long long>(il.votes), il.stale ? "  (stale)" : "",
      r.timings_ms.count("total") ? r.timings_ms.at("total") : 0.0);
}

int run(const ReplayArgs& args) {
  const RecordingReader reader(args.dir);
  Pipeline pipeline(reader.rig(), args.pipeline.resolve());
  const auto frame = publish::parse_vector_frame(args.frame).value_or(publish::VectorFrame::Enu);
  ProgressBar progress("replay", reader.size());
  std::size_t processed = 0;
  std::atomic<std::size_t> next{0};  // read by the sink's progress bar while frames load
  auto read_next = [&]() -> std::optional<Frame> {
    while (next < reader.size()) {
      const std::size_t i = next++;
      try {
        return reader.load(i);
      } catch (const InputError& e) {
        std::cerr << "probeless replay: " << e.what() << " (frame skipped)\n";
      }
    }
    return std::nullopt;
  };
  run_frames(pipeline, read_next, [&](RunReport run) {
    ++processed;
    publish::PublishedReport pub;
    pub.report = std::move(run.report);
    pub.host_time = std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
    pub.processing_ms = pub.report.timings_ms.count("total") ? pub.report.timings_ms.at("total") : 0.0;
    pub.latency_ms = run.latency_ms;
    if (!args.debug_dir.empty()) write_frame_debug(pipeline, run.frame.index, args.debug_dir);
    if (!pub.report.warning.empty()) std::cerr << "probeless replay: " << pub.report.warning << "\n";
    if (args.json)
      std::cout << publish::to_line(publish::illum_message(pub, frame)) << std::flush;
    else
      print_text(pub.report);
    progress.update(next);
  });
  if (processed == 0) {
    std::cerr << "probeless replay: no usable frame in " << args.dir << " (" << reader.size()
              << " could not be read)\n";
    return kExitNoInput;
  }
  return kExitOk;
}

const Registration reg{
    "replay", [](CLI::App& app) {
      auto args = std::make_shared<ReplayArgs>();
      auto* cmd = app.add_subcommand("replay", "run the pipeline over a recording, one object per frame");
      cmd->add_option("dir", args->dir, "recording directory")->required()->check(CLI::ExistingDirectory);
      cmd->add_flag("--json", args->json, "one ILLUM JSON line per frame (as probelessd publishes)");
      cmd->add_option("--frame", args->frame, "vector/SH frame of the JSON: enu, yup, camera")
          ->check(CLI::IsMember({"enu", "yup", "camera"}));
      cmd->add_option("--debug-dir", args->debug_dir,
                      "write per-frame debug images (shadow classes, disparity, V_sky) here");
      args->pipeline.add_to(*cmd);
      cmd->callback([args] { run_command("replay", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
