// Internal: a per-pixel model of the static scene's depth, so that the sky view
// factor (expensive, cached) is computed for the scene without the people
// walking through it, and recomputed only when the static scene changes.
//
// Rule per pixel, with relative tolerance tol:
// - no static value yet: take the current depth;
// - current within tol of static: static follows slowly (running mean);
// - current FARTHER than static for `reveal_frames` frames in a row: the
//   background was revealed (an object moved away): take it at once;
// - current CLOSER than static for `settle_s` seconds: something new stands
//   there for good (a parked car): take it. Shorter visits are moving objects
//   and leave the static depth alone.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <optional>

namespace probeless {

struct StaticDepthConfig {
  float tolerance_rel = 0.03f;
  float follow_rate = 0.1f;
  int reveal_frames = 2;
  double settle_s = 30.0;
};

class StaticDepthModel {
 public:
  explicit StaticDepthModel(StaticDepthConfig config = {}) : config_(config) {}
  // Feeds one frame's depth (CV_32F metres, NaN = none). Returns the static depth.
  const cv::Mat& update(const cv::Mat& depth, TimePoint t);
  const cv::Mat& depth() const { return static_; }
  void reset();

 private:
  StaticDepthConfig config_;
  cv::Mat static_;        // CV_32F
  cv::Mat farther_;       // CV_16U consecutive frames farther
  cv::Mat closer_since_;  // CV_64F seconds since start when the pixel first read closer (NaN = not)
  std::optional<TimePoint> start_;
};

}  // namespace probeless
