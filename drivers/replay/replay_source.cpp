#include "replay/replay_source.hpp"

#include <sstream>
#include <stdexcept>

namespace probeless::drivers {

ReplaySource::ReplaySource(const std::filesystem::path& dir, ReplayOptions options,
                           std::shared_ptr<PacingClock> clock, ErrorFn on_error)
    : reader_(dir), options_(options), clock_(std::move(clock)), on_error_(std::move(on_error)) {
  if (!options_.max_rate && !(options_.rate > 0 && options_.rate < 1e6))
    throw std::invalid_argument("replay rate must be > 0 (got " + std::to_string(options_.rate) + ")");
  if (!clock_) clock_ = make_steady_pacing_clock();
  const auto& e = reader_.entries();
  if (e.empty()) throw InputError((dir / "frames.jsonl").string(), 0, "the recording has no frames");
  const auto span = e.back().t - e.front().t;
  const auto interval = e.size() > 1 ? span / static_cast<long>(e.size() - 1)
                                     : std::chrono::nanoseconds(std::chrono::seconds(1));
  period_ = span + interval;
  index_span_ = e.back().index - e.front().index + 1;
}

std::string ReplaySource::describe() const {
  std::string d = "replay " + reader_.dir().string();
  if (options_.max_rate)
    d += " (max rate)";
  else if (options_.rate != 1.0)
    d += " (rate " + std::to_string(options_.rate) + ")";
  if (options_.loop) d += " (loop)";
  return d;
}

void ReplaySource::stop() {
  stopped_ = true;
  clock_->interrupt();
}

std::optional<Frame> ReplaySource::next() {
  const auto& entries = reader_.entries();
  while (!finished_ && !stopped_) {
    if (position_ >= entries.size()) {
      if (!options_.loop || good_in_pass_ == 0) {
        if (options_.loop && on_error_) on_error_("replay: no readable frame in a whole pass; stopping");
        finished_ = true;
        break;
      }
      position_ = 0;
      good_in_pass_ = 0;
      ++pass_;
    }
    const FrameEntry& entry = entries[position_];
    const auto offset = (entry.t - entries.front().t) + static_cast<long>(pass_) * period_;
    if (!options_.max_rate) {
      if (!start_) start_ = clock_->now();
      const auto due = *start_ + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                     static_cast<double>(offset.count()) / options_.rate));
      if (clock_->now() < due && !clock_->sleep_until(due)) break;
      if (stopped_) break;
    }
    const std::size_t i = position_++;
    try {
      Frame frame = reader_.load(i);
      frame.t += static_cast<long>(pass_) * period_;
      frame.index += static_cast<std::int64_t>(pass_) * index_span_;
      ++good_in_pass_;
      ++delivered_;
      return frame;
    } catch (const std::exception& e) {
      ++errors_;
      if (on_error_) on_error_(std::string("replay: skipping frame: ") + e.what());
    }
  }
  if (stopped_) finished_ = true;
  return std::nullopt;
}

}  // namespace probeless::drivers
