// What shadow detection hands to the estimator: per frame, the pixels that went
// from sunlit to shadowed on a static surface, with their two linear colours.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace probeless {

// One verified dynamic-shadow pixel. Colours are linear RGB (see response.hpp),
// the reference frame's colour already compensated for the global gain change
// between the two frames, so lit/shadow is the illumination ratio alone.
struct ShadowObservation {
  int x = 0, y = 0;    // pixel in the left image
  cv::Vec3f lit;       // P_sun: the pixel in the reference (earlier, sunlit) frame
  cv::Vec3f shadow;    // P_shadow: the pixel now
};

struct ShadowCounts {
  std::int64_t changed = 0;          // darkened beyond noise, any depth state
  std::int64_t moving = 0;           // depth changed: the moving object
  std::int64_t candidates = 0;       // darkened, depth unchanged, usable pixels
  std::int64_t verified = 0;         // candidates consistent with the blue shift
  std::int64_t rejected_grey = 0;    // darkened alike in all channels (e.g. wet)
  std::int64_t rejected_off_direction = 0;  // chromaticity shift off the sky's direction
  std::int64_t rejected_brightened = 0;     // got brighter
  std::int64_t rejected_unusable = 0;       // saturated, too dark, invalid disparity
};

struct ShadowFrameResult {
  bool compared = false;     // false: no reference frame near t - lag
  std::string skip_reason;   // why not compared
  TimePoint reference_t;     // the reference frame's time, when compared
  std::int64_t reference_index = -1;
  cv::Vec3d gain{1, 1, 1};   // estimated current/reference global gain per channel
  cv::Vec2d blue_shift_direction{0, 0};  // unit (dlog(R/G), dlog(B/G)) of the winning vote
  cv::Mat verified;          // CV_8UC1, 255 = verified dynamic shadow
  cv::Mat moving;            // CV_8UC1, 255 = depth changed (moving object)
  cv::Mat candidates;        // CV_8UC1, 255 = shadow candidate before verification
  ShadowCounts counts;
  std::vector<ShadowObservation> observations;  // one per verified pixel
};

}  // namespace probeless
