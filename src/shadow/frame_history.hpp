// Bounded, time-ordered buffer of recent frames: the reference for differencing.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <optional>

namespace probeless::shadow {

struct StoredFrame {
  TimePoint t;
  std::int64_t index = 0;
  cv::Mat rgb;        // CV_32FC3 linear
  cv::Mat flags;      // CV_8UC1 PixelFlag bits
  cv::Mat disparity;  // CV_32F px, NaN = invalid
  cv::Mat right;      // the right view as given (encoded or linear); empty when none
  // The camera's relative exposure (ShadowDetector::process), if it said.
  std::optional<double> exposure;
};

class FrameHistory {
 public:
  // window_s: frames older than newest - window_s are dropped; capacity: at most
  // that many frames; min_interval_s: a frame closer than this to the newest
  // stored one is not stored.
  FrameHistory(double window_s, int capacity, double min_interval_s);

  // The stored frame whose time is nearest target, if within tolerance_s.
  const StoredFrame* nearest(TimePoint target, double tolerance_s) const;
  // Keeps the frame: its images are shared with the caller, not copied, so
  // the caller must not write into them afterwards (give each frame its own
  // buffers, as linearise() and the stereo matcher do). Returns false when it
  // was not stored (too close to the newest one).
  bool store(TimePoint t, std::int64_t index, const cv::Mat& rgb, const cv::Mat& flags,
             const cv::Mat& disparity, const cv::Mat& right = {},
             std::optional<double> exposure = std::nullopt);
  void clear();
  std::size_t size() const { return frames_.size(); }
  std::optional<TimePoint> newest_t() const;
  cv::Size frame_size() const;  // of the stored frames; empty when none

 private:
  void evict_older_than(TimePoint limit);
  double window_s_;
  std::size_t capacity_;
  double min_interval_s_;
  std::deque<StoredFrame> frames_;
};

}  // namespace probeless::shadow
