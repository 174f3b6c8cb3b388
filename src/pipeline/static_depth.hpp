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

#include <cstdint>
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
  // disparity_scale: fx * baseline_m (px m); when > 0 the model keeps the
  // static disparity fb / depth beside the depth (disparity()).
  explicit StaticDepthModel(StaticDepthConfig config = {}, double disparity_scale = 0)
      : config_(config), fb_(disparity_scale) {}
  // Feeds one frame's depth (CV_32F metres, NaN = none). Returns the static depth.
  const cv::Mat& update(const cv::Mat& depth, TimePoint t);
  const cv::Mat& depth() const { return static_; }
  // The static depth as disparity (CV_32F px, NaN where the depth is not a
  // positive finite value), the value disparity_from_depth gives, made in
  // the update's pass; empty when the disparity scale is 0 or no frame was fed. A frame's update may write it
  // in place: a caller copies what it keeps beyond the next update.
  const cv::Mat& disparity() const { return disparity_; }
  void reset();

 private:
  void start(const cv::Mat& depth, TimePoint t);
  void follow(float c, float& st, std::uint16_t& far, double& since, double now) const;
  StaticDepthConfig config_;
  double fb_;             // fx * baseline_m; 0: no disparity kept
  cv::Mat static_;        // CV_32F
  cv::Mat disparity_;     // CV_32F, fb_ / static_
  cv::Mat farther_;       // CV_16U consecutive frames farther
  cv::Mat closer_since_;  // CV_64F seconds since start when the pixel first read closer (NaN = not)
  std::optional<TimePoint> start_;
};

}  // namespace probeless
