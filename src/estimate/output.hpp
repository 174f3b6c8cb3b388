// From the estimator's internal state to the published Illumination.
#pragma once

#include "probeless/estimate.hpp"

#include <array>
#include <optional>
#include <string>

namespace probeless::estimate_detail {

// What the estimator holds between frames; levels relative to the exposure
// level of the evidence (multiplied by the current level on output).
struct EstimateState {
  LightModel model = LightModel::None;
  SunPresence presence = SunPresence::Unknown;  // of a SkyOnly state; a sun model is Present
  std::array<double, 3> sky_rel{};              // S / exposure level
  std::array<double, 3> k{};                    // sun / sky ratio (0 for SkyOnly)
  std::array<double, 3> sigma_k{};
  double gradient = 0;
  double confidence = 0;
  std::int64_t votes = 0, inliers = 0;
  std::string reason;
  TimePoint evidence_t;
};

// Solid angle of the 0.53 deg sun disc: 2 pi (1 - cos(0.265 deg)).
double sun_solid_angle_sr();

// Fills the SH (total and ambient) and the ground fields of `out` from its
// sun, sky and sun direction, with a ground of this albedo below the horizon.
void set_environment_sh(Illumination& out, const Rgb& ground_albedo);

// The albedo of a Lambertian ground whose mean linear colour is ground_mean
// under the light of `il` (clamped to <= 1); none when it cannot be told
// (no light, or a non-finite or negative colour).
std::optional<Rgb> measured_ground_albedo(const Illumination& il, const cv::Vec3d& ground_mean);

Illumination make_illumination(const EstimateState& st, const SunInput& sun, const cv::Vec3d& sun_enu,
                               double exposure_level, TimePoint t, std::int64_t frame_index,
                               const EstimatorConfig& config);

}  // namespace probeless::estimate_detail
