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
  while (frames_.size() >= capacity_) frames_.pop_front();
  // The caller's images are shared, not copied (cv::Mat counts references):
  // a frame is 5-9 MB and copying it was the stage's largest cost after the
  // pixel pass. The caller hands them over (ShadowDetector::process).
  frames_.push_back(StoredFrame{t, index, rgb, flags, disparity, right, exposure});
  return true;
}

void FrameHistory::evict_older_than(TimePoint limit) {
  while (!frames_.empty() && frames_.front().t < limit) frames_.pop_front();
}

void FrameHistory::clear() { frames_.clear(); }

std::optional<TimePoint> FrameHistory::newest_t() const {
  if (frames_.empty()) return std::nullopt;
  return frames_.back().t;
}

cv::Size FrameHistory::frame_size() const { return frames_.empty() ? cv::Size() : frames_.back().rgb.size(); }

}  // namespace probeless::shadow
