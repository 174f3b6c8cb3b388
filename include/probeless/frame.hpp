// One captured (or replayed) stereo frame, as every stage downstream sees it.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>

namespace probeless {

// Image conventions used throughout probeless:
// - colour images are RGB channel order (channel 0 = red), CV_8UC3 or CV_16UC3
//   as encoded by the camera (not yet linearised);
// - disparity is CV_32FC1 in pixels, NaN where there is no valid disparity.
struct Frame {
  std::int64_t index = 0;
  TimePoint t;                                      // acquisition time, UTC
  std::optional<std::int64_t> device_timestamp_ns;  // camera clock, if any
  cv::Mat left;                                     // rectified left, RGB
  cv::Mat right;                                    // rectified right, RGB
  cv::Mat disparity;                                // empty when not supplied
  std::optional<double> pan_deg;                    // encoder angles, if any
  std::optional<double> tilt_deg;
};

}  // namespace probeless
