#include "probeless/frame_source.hpp"

#include <algorithm>
#include <thread>

namespace probeless {
namespace {

// How long one next() call waits inside the device before it looks at stop()
// and the frame timeout again.
constexpr std::chrono::milliseconds kReadSlice{100};
// Longest sleep while waiting for the next reopen attempt (stop() latency).
constexpr std::chrono::milliseconds kSleepSlice{20};

std::string ms_text(std::chrono::milliseconds ms) { return std::to_string(ms.count()) + " ms"; }

}  // namespace

DeviceSource::DeviceSource(Rig rig, ReconnectPolicy policy, SourceLogFn log)
    : rig_(std::move(rig)), policy_(policy), log_(std::move(log)) {}

SourceStats DeviceSource::stats() const {
  return SourceStats{frames_.load(), drops_.load(), errors_.load(), reconnects_.load()};
}

void DeviceSource::count_drops(std::uint64_t n) { drops_ += n; }
void DeviceSource::count_errors(std::uint64_t n) { errors_ += n; }

void DeviceSource::close_if_open() noexcept {
  if (!open_) return;
  close_device();
  open_ = false;
}

std::optional<Frame> DeviceSource::next() {
  while (!stopped_) {
    if (!open_ && !try_open()) continue;
    std::optional<Frame> frame;
    try {
      frame = read_device(std::min(kReadSlice, policy_.frame_timeout));
    } catch (const DeviceLost& e) {
      lose(e.what());
      continue;
    }
    if (frame) return deliver(std::move(*frame));
    if (Clock::now() - last_frame_at_ > policy_.frame_timeout)
      lose("no frame for " + ms_text(policy_.frame_timeout));
  }
  return std::nullopt;
}

// One reopen attempt when it is due; false (after a short sleep) otherwise.
bool DeviceSource::try_open() {
  const auto now = Clock::now();
  if (now < retry_at_) {
    std::this_thread::sleep_for(std::min<Clock::duration>(retry_at_ - now, kSleepSlice));
    return false;
  }
  state_ = SourceState::Reconnecting;
  try {
    open_device();
  } catch (const DeviceLost& e) {
    // Log a failure once, not at every attempt.
    if (e.what() != last_open_error_) log(SourceLogLevel::Warning, describe() + ": " + e.what());
    last_open_error_ = e.what();
    backoff_ = backoff_.count() == 0 ? policy_.first_retry : std::min(backoff_ * 2, policy_.max_retry);
    retry_at_ = Clock::now() + backoff_;
    return false;
  }
  open_ = true;
  last_frame_at_ = Clock::now();
  backoff_ = std::chrono::milliseconds(0);
  last_open_error_.clear();
  if (ever_streamed_) {
    ++reconnects_;
    log(SourceLogLevel::Info, describe() + ": reconnected");
  }
  ever_streamed_ = true;
  state_ = SourceState::Streaming;
  return true;
}

void DeviceSource::lose(const std::string& why) {
  state_ = SourceState::Disconnected;
  close_device();
  open_ = false;
  gap_ = true;
  log(SourceLogLevel::Warning, describe() + ": device lost (" + why + "), reconnecting");
  backoff_ = std::chrono::milliseconds(0);
  retry_at_ = Clock::now() + policy_.first_retry;
}

std::optional<Frame> DeviceSource::deliver(Frame frame) {
  last_frame_at_ = Clock::now();
  frame.index = next_index_++;
  if (!frame.host_time)
    frame.host_time =
        std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
  if (angles_) {
    const std::optional<AngleSample> a = angles_->at(frame.t);
    frame.pan_deg = a ? a->pan_deg : std::nullopt;
    frame.tilt_deg = a ? a->tilt_deg : std::nullopt;
  }
  frame.after_gap = gap_;
  gap_ = false;
  ++frames_;
  return frame;
}

}  // namespace probeless
