#include "frame_history.hpp"

#include <cmath>
#include <limits>

namespace probeless::shadow {

FrameHistory::FrameHistory(double window_s, int capacity, double min_interval_s)
    : window_s_(window_s),
      capacity_(static_cast<std::size_t>(capacity < 1 ? 1 : capacity)),
      min_interval_s_(min_interval_s) {}

const StoredFrame* FrameHistory::nearest(TimePoint target, double tolerance_s) const {
  const StoredFrame* best = nullptr;
  double best_err = std::numeric_limits<double>::infinity();
  for (const StoredFrame& f : frames_) {
    const double err = std::abs(seconds_between(f.t, target));
    if (err < best_err) {
      best_err = err;
      best = &f;
    }
  }
  return best_err <= tolerance_s ? best : nullptr;
}

bool FrameHistory::store(TimePoint t, std::int64_t index, const cv::Mat& rgb, const cv::Mat& flags,
                         const cv::Mat& disparity, const cv::Mat& right, std::optional<double> exposure) {
  if (!frames_.empty() && seconds_between(frames_.back().t, t) < min_interval_s_) return false;
  evict_older_than(
      t - std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(window_s_)));
  while (frames_.size() >= capacity_) {
    spare_.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
  StoredFrame slot;
  if (!spare_.empty()) {
    slot = std::move(spare_.back());
    spare_.pop_back();
  }
  slot.t = t;
  slot.index = index;
  slot.exposure = exposure;
  rgb.copyTo(slot.rgb);  // copyTo reuses the slot's buffer when the size matches
  flags.copyTo(slot.flags);
  disparity.copyTo(slot.disparity);
  if (right.empty())
    slot.right.release();
  else
    right.copyTo(slot.right);
  frames_.push_back(std::move(slot));
  // Keep at most one spare: bounded memory is capacity + 1 frames.
  while (spare_.size() > 1) spare_.pop_front();
  return true;
}

void FrameHistory::evict_older_than(TimePoint limit) {
  while (!frames_.empty() && frames_.front().t < limit) {
    spare_.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
}

void FrameHistory::clear() {
  while (!frames_.empty()) {
    spare_.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
  while (spare_.size() > 1) spare_.pop_front();
}

std::optional<TimePoint> FrameHistory::newest_t() const {
  if (frames_.empty()) return std::nullopt;
  return frames_.back().t;
}

cv::Size FrameHistory::frame_size() const { return frames_.empty() ? cv::Size() : frames_.back().rgb.size(); }

}  // namespace probeless::shadow
