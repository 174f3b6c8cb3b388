// Ground truth of a recording (truth-v1: truth.json and truth/ beside
// recording.json), for `probeless eval`, the tests and the benchmarks.
#pragma once

#include "probeless/illumination.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <vector>

namespace probeless {

struct TruthFrameLight {
  Rgb E_sun_perp{};
  Rgb ratio_sun_over_sky{};
};

struct Truth {
  std::filesystem::path dir;
  bool sun_present = true;
  double sun_azimuth_deg = 0, sun_elevation_deg = 0, sun_elevation_geometric_deg = 0;
  cv::Vec3d sun_direction_enu{0, 0, 1};
  Rgb E_sun_perp{}, L_sky{}, E_sky_horizontal{}, ratio_sun_over_sky{};
  double exposure_K = 1;
  std::vector<double> exposure_factor;  // per frame; empty = all 1
  double noise_sigma_dn = 0;
  int diff_lag_frames = 2;
  std::vector<TruthFrameLight> per_frame;                  // empty unless the light changes
  std::vector<cv::Matx33d> R_world_from_camera_per_frame;  // empty unless pan/tilt
  bool has_wet = false;                                    // truth/wet exists

  // The light of frame i (per-frame values when present).
  TruthFrameLight light(std::size_t i) const;
  double exposure(std::size_t i) const { return i < exposure_factor.size() ? exposure_factor[i] : 1.0; }
};

// True when dir has a truth.json.
bool has_truth(const std::filesystem::path& dir);
// Reads truth.json. Throws InputError naming the file and key.
Truth read_truth(const std::filesystem::path& dir);

// Per-frame truth images; an empty Mat when the file does not exist.
cv::Mat truth_depth_m(const Truth& truth, std::size_t i);  // CV_32F metres, NaN = none
cv::Mat truth_normals(const Truth& truth, std::size_t i);  // CV_32FC3 ENU, NaN = none
cv::Mat truth_mask(const Truth& truth, const char* name,
                   std::size_t i);       // CV_8U 0/255 (dynamic_shadow, occluder, wet, sun_shadow)
cv::Mat truth_vsky(const Truth& truth);  // CV_32F, NaN where there is no surface

}  // namespace probeless
