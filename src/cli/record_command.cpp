// probeless record DIR [--config FILE | --replay REC] [--frames N] [--seconds S]:
// writes the configured source's frames to a crash-safe recording (recording-v1)
// with the writer options probelessd --record uses (kRecordModeOptions).
#include "cli/commands.hpp"
#include "probeless/recording.hpp"
#include "probeless/service_config.hpp"
#include "probeless/source_registry.hpp"

#include <chrono>
#include <csignal>
#include <iostream>

namespace probeless::cli {
namespace {

struct RecordArgs {
  std::string dir, config, replay;
  std::size_t frames = 0;  // 0 = until the source ends or SIGINT
  double seconds = 0;
  int png_level = kRecordModeOptions.png_level;
};

volatile std::sig_atomic_t interrupted = 0;

int run(const RecordArgs& args) {
  ServiceConfig config;
  if (!args.config.empty()) config = load_service_config(args.config);
  if (!args.replay.empty()) {
    config.source.replay_instead(args.replay);
    config.source.max_rate = true;
  }
  std::unique_ptr<FrameSource> source = make_source(
      config.source, config.file,
      [](SourceLogLevel, const std::string& m) { std::cerr << "probeless record: " << m << "\n"; });
  RecordingWriteOptions options = kRecordModeOptions;
  options.png_level = args.png_level;
  RecordingWriter writer(args.dir, source->rig(), options);
  std::signal(SIGINT, [](int) { interrupted = 1; });
  const auto start = std::chrono::steady_clock::now();
  auto out_of_time = [&] {
    return args.seconds > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= args.seconds;
  };
  // The writer lists a frame once its images are synced, after write()
  // returns: count the frames handed to it, and flush() lists the last ones.
  std::size_t handed = 0;
  while (!interrupted && !out_of_time() && (args.frames == 0 || handed < args.frames)) {
    std::optional<Frame> f = source->next();
    if (!f) {
      if (source->state() == SourceState::Finished) break;
      continue;
    }
    writer.write(*f);
    ++handed;
  }
  writer.flush();
  const SourceStats s = source->stats();
  std::cerr << "probeless record: " << writer.frames_written() << " frames written to " << args.dir << " ("
            << s.drops << " dropped by the source, " << s.errors << " errors)\n";
  return 0;
}

const Registration reg{
    "record", [](CLI::App& app) {
      auto args = std::make_shared<RecordArgs>();
      auto* cmd = app.add_subcommand("record", "write a source's frames to a crash-safe recording");
      cmd->add_option("dir", args->dir, "the recording directory to write")->required();
      cmd->add_option("--config", args->config, "probelessd's config file: its [source] is recorded");
      cmd->add_option("--replay", args->replay, "record a recording (as fast as it reads) instead")
          ->check(CLI::ExistingDirectory);
      cmd->add_option("--frames", args->frames, "stop after N frames");
      cmd->add_option("--seconds", args->seconds, "stop after S seconds")->check(CLI::NonNegativeNumber);
      cmd->add_option("--png-level", args->png_level,
                      "PNG compression 0..9; 0 (stored, ~1.8 MB a 640x480 frame) is what probelessd --record "
                      "writes and the fastest, higher levels make smaller files more slowly")
          ->capture_default_str()
          ->check(CLI::Range(0, 9));
      cmd->callback([args] { run_command("record", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
