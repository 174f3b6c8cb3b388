#include "replay/replay_kind.hpp"

#include "probeless/config_table.hpp"
#include "replay/replay_source.hpp"

#include <stdexcept>

namespace probeless::drivers {
namespace {

void check_replay(const toml::table& options, const std::string& file) {
  // Replay's keys are [source] path, rate, max_rate and loop; its own table has none.
  ConfigTable(&options, "source.replay", file).unknown_keys_are_errors();
}

std::unique_ptr<FrameSource> make_replay(const SourceSpec& spec, const std::string& /*file*/,
                                         SourceLogFn log) {
  if (spec.path.empty())
    throw std::invalid_argument(
        "[source] path: no recording to replay; set it to a recording directory, or pass --replay DIR");
  ReplayOptions options{spec.rate, spec.max_rate, spec.loop};
  auto on_error = [log](const std::string& m) {
    if (log) log(SourceLogLevel::Error, m);
  };
  return std::make_unique<ReplaySource>(spec.path, options, make_steady_pacing_clock(), on_error);
}

}  // namespace

SourceKind replay_source_kind() {
  return SourceKind{"replay",
                    "a recording (recording-v1) from [source] path, paced as recorded",
                    check_replay,
                    make_replay,
                    [] { return std::vector<std::string>{}; },
                    /*takes_encoders=*/false};
}

}  // namespace probeless::drivers
