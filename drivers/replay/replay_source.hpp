// Replays a recording (recording-v1) as a live source would deliver it.
//
// Pacing: frame k of pass p (p = 0, 1, ... with loop) is due at
//   start + ((t_k - t_0) + p * period) / rate,
// start = the clock at the first next(), period = (t_last - t_0) plus one mean
// frame interval (so a loop does not show two frames at the same instant).
// With max_rate there is no waiting at all: frames come as fast as they are
// asked for (the daemon then blocks instead of dropping, so the replay is
// reproducible).
//
// Looping continues time and numbering: pass p's frames carry
// t + p * period and index + p * (last_index - first_index + 1), so the
// pipeline's differencing and the clients see a monotonic stream.
#pragma once

#include "probeless/frame_source.hpp"
#include "probeless/recording.hpp"
#include "replay/pacing_clock.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace probeless::drivers {

struct ReplayOptions {
  double rate = 1.0;      // > 0; 2 = twice as fast as recorded
  bool max_rate = false;  // ignore t: as fast as the consumer takes frames
  bool loop = false;      // start over after the last frame
};

class ReplaySource : public FrameSource {
 public:
  using ErrorFn = std::function<void(const std::string&)>;

  // Opens and validates the recording's index; throws InputError (naming the
  // file and line) when it is unusable, std::invalid_argument for a bad rate.
  // A frame whose images cannot be read later is reported through on_error and
  // skipped.
  ReplaySource(const std::filesystem::path& dir, ReplayOptions options,
               std::shared_ptr<PacingClock> clock = make_steady_pacing_clock(), ErrorFn on_error = {});

  const Rig& rig() const override { return reader_.rig(); }
  std::optional<Frame> next() override;
  SourceState state() const override { return finished_ ? SourceState::Finished : SourceState::Replay; }
  std::string describe() const override;
  SourceStats stats() const override { return SourceStats{delivered_, 0, errors_, 0}; }
  void stop() override;
  std::uint64_t errors() const { return errors_; }
  std::uint64_t passes_completed() const { return pass_; }

 private:
  RecordingReader reader_;
  ReplayOptions options_;
  std::shared_ptr<PacingClock> clock_;
  ErrorFn on_error_;
  std::chrono::nanoseconds period_{0};
  std::int64_t index_span_ = 0;
  std::optional<std::chrono::nanoseconds> start_;
  std::size_t position_ = 0;
  std::uint64_t pass_ = 0;
  std::size_t good_in_pass_ = 0;
  std::atomic<bool> finished_{false};
  std::atomic<bool> stopped_{false};
  std::atomic<std::uint64_t> errors_{0};
  std::atomic<std::uint64_t> delivered_{0};
};

}  // namespace probeless::drivers
