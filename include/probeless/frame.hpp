// One captured (or replayed) stereo frame, as every stage downstream sees it.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

namespace probeless {

// Image conventions used throughout probeless:
// - colour images are RGB channel order (channel 0 = red), CV_8UC3 or CV_16UC3
//   as encoded by the camera (not yet linearised);
// - disparity is CV_32FC1 in pixels, NaN where there is no valid disparity.
// What the camera says about how it took the frame, when it says it.
struct ExposureInfo {
  // Live sources give only values that hold for this very frame (a value read
  // back from a camera in auto exposure may be older than the frame).
  std::optional<double> exposure_us;       // exposure time, microseconds
  std::optional<double> gain_db;           // analogue gain, dB
  std::optional<cv::Vec3d> white_balance;  // R, G, B multipliers applied by the camera
  bool any() const { return exposure_us || gain_db || white_balance; }
};

struct Frame {
  std::int64_t index = 0;
  TimePoint t;                                      // acquisition time, UTC
  std::optional<std::int64_t> device_timestamp_ns;  // camera clock, if any
  std::optional<std::uint64_t> device_frame_id;     // the camera's frame counter, if any
  std::optional<TimePoint> host_time;               // when the host received it, UTC (live sources)
  ExposureInfo exposure;
  // The source lost frames or its device before this one (a reconnect, a
  // dropped pair): nothing may be compared across it (no differencing).
  bool after_gap = false;
  cv::Mat left;                   // rectified left, RGB
  cv::Mat right;                  // rectified right, RGB
  cv::Mat disparity;              // empty when not supplied
  std::optional<double> pan_deg;  // encoder angles, if any
  std::optional<double> tilt_deg;
};

// The camera's relative exposure: what a linear pixel value is proportional
// to for a fixed scene, exposure time x analogue gain (exposure_us *
// 10^(gain_db / 20)). nullopt unless the frame carries both. The ratio of two
// frames' values is the auto-exposure gain between them (shadow stage), and
// the value itself is an ExposureInput::level (estimate.hpp) up to a constant.
inline std::optional<double> relative_exposure(const ExposureInfo& e) {
  if (!e.exposure_us || !(*e.exposure_us > 0) || !std::isfinite(*e.exposure_us)) return std::nullopt;
  if (!e.gain_db || !std::isfinite(*e.gain_db)) return std::nullopt;
  return *e.exposure_us * std::pow(10.0, *e.gain_db / 20.0);
}

}  // namespace probeless
