// What shadow detection hands to the estimator: per frame, the pixels that went
// from sunlit to shadowed on a static surface, with their two linear colours.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace probeless {

// One verified dynamic-shadow pixel. Colours are linear RGB (see response.hpp),
// the reference frame's colour already compensated for the global gain change
// between the two frames, so lit/shadow is the illumination ratio alone.
struct ShadowObservation {
  int x = 0, y = 0;  // pixel in the left image
  cv::Vec3f lit;     // P_sun: the pixel in the reference (earlier, sunlit) frame
  cv::Vec3f shadow;  // P_shadow: the pixel now
};

// Pixel counts of one compared frame. Every candidate ends in exactly one of
// verified, rejected_non_lambertian, rejected_grey, rejected_off_direction,
// rejected_off_ratio, rejected_brightened, rejected_penumbra,
// rejected_isolated, rejected_no_umbra, so these nine sum to `candidates`.
struct ShadowCounts {
  std::int64_t changed = 0;                 // darkened beyond noise, any depth state
  std::int64_t moving = 0;                  // depth changed: the moving object
  std::int64_t candidates = 0;              // darkened, depth unchanged, usable (or saturated) pixels
  std::int64_t verified = 0;                // candidates consistent with the blue shift
  std::int64_t rejected_grey = 0;           // darkened alike in all channels (e.g. wet)
  std::int64_t rejected_off_direction = 0;  // chromaticity shift off the sky's direction
  std::int64_t rejected_off_ratio = 0;      // along it, but not the frame's sun/sky colour ratio
  std::int64_t rejected_penumbra = 0;       // darkened less than the full shadow around it
  std::int64_t rejected_brightened = 0;     // some channel got brighter (ratio >= 1)
  std::int64_t rejected_unusable = 0;       // darkened, but saturated, too dark, invalid disparity
  std::int64_t rejected_isolated = 0;       // consistent, but removed by the mask cleaning
  std::int64_t rejected_no_umbra = 0;       // the frame's darkening is graded, not a sun's umbra
  // Not a diffuse surface: saturated (a highlight or clipped), or darkened
  // differently in the right view (a glossy surface's reflection).
  std::int64_t rejected_non_lambertian = 0;
  std::int64_t brightened = 0;  // brightened beyond noise, depth unchanged (a shadow leaving); not candidates
};

// Per-pixel class of a compared frame (ShadowFrameResult::classification).
enum class ShadowPixelClass : std::uint8_t {
  kUnchanged = 0,
  kMoving = 1,          // depth changed
  kUnusable = 2,        // darkened, but flags or disparity make it unusable
  kBrightened = 3,      // brightened (not a candidate) or a channel ratio >= 1
  kGrey = 4,            // candidate, chromaticity shift below noise
  kOffDirection = 5,    // candidate, shift not along the winning blue direction
  kIsolated = 6,        // consistent, removed by cleaning
  kVerified = 7,        // verified dynamic shadow
  kOffRatio = 8,        // candidate along the direction, sun/sky colour ratio off the mode
  kPenumbra = 9,        // consistent, but darkened less than the full shadow around it
  kNoUmbra = 10,        // consistent, but the frame's darkening is not a sun's umbra (overcast)
  kNonLambertian = 11,  // candidate, but saturated or darkened unlike in the right view
};
inline constexpr std::size_t kShadowPixelClassCount = 12;
// The class's name as eval and the debug output write it ("off_ratio", ...).
const char* to_string(ShadowPixelClass c);

struct ShadowFrameResult {
  bool compared = false;    // false: no reference frame near t - lag
  std::string skip_reason;  // why not compared
  TimePoint t;              // the current frame's time
  std::int64_t index = -1;  // the current frame's index
  TimePoint reference_t;    // the reference frame's time, when compared
  std::int64_t reference_index = -1;
  cv::Vec3d gain{1, 1, 1};               // estimated current/reference global gain per channel
  cv::Vec2d blue_shift_direction{0, 0};  // unit (dlog(R/G), dlog(B/G)) of the winning vote
  // The sun/sky colour-ratio vote's mode (log(y_R/y_G), log(y_B/y_G)), see
  // ShadowConfig::ratio_tolerance; ratio_found false when it did not run or
  // had too few votes.
  cv::Vec2d sun_sky_ratio{0, 0};
  bool ratio_found = false;
  bool direction_found = false;  // false: too few votes, nothing verified
  // Share of the verified pixels darkened by at least umbra_relative_depth of
  // their umbra_quantile (the umbra test); NaN when it did not run.
  double umbra_share = NAN;
  double intensity_noise_rel = 0;     // median relative noise of R+G+B between the frames
  double disparity_threshold_px = 0;  // |d_now - d_ref| above this is a depth change
  double chroma_noise = 0;            // robust sigma of the static log-chromaticity change
  cv::Mat verified;                   // CV_8UC1, 255 = verified dynamic shadow
  cv::Mat moving;                     // CV_8UC1, 255 = depth changed (moving object)
  cv::Mat candidates;                 // CV_8UC1, 255 = shadow candidate before verification
  cv::Mat classification;             // CV_8UC1, ShadowPixelClass per pixel
  ShadowCounts counts;
  std::vector<ShadowObservation> observations;  // one per verified pixel
};

}  // namespace probeless
