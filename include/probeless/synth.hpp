// The synthetic recording renderer behind `probeless synth` (see docs/synth.md).
//
// It writes a recording-v1 (recording.json, frames.jsonl, left/, right/,
// optionally disparity/) plus truth-v1 (truth.json, truth/) of a small outdoor
// scene: a textured ground plane, a brick wall, a box and a person-like capsule
// walking along a line, lit by a point sun and a sky above the horizon, uniform
// or (sky_horizon, sky_circumsolar) brighter towards the horizon and the sun.
//
// Radiance model: a Lambertian point with albedo a, unit normal n and sun
// direction s receives
//   E = E_sun_perp * max(0, n.s) * lit + pi * L_sky * V_sky + E_ind
// and has radiance L = a * E / pi, E_ind being one bounce of interreflection
// from the static surfaces (SynthConfig::interreflection; off = the paper's
// model exactly), where lit is the sun shadow ray's verdict and
// V_sky the cosine-weighted fraction of the sky (directions above the horizon)
// visible from the point (1 for open horizontal ground, 0.5 for a free vertical
// wall). Pixels encode pixel = round(255 * srgb(clip(K * factor[i] * L)) + noise).
#pragma once

#include "probeless/rig.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace probeless {

// "From frame `frame` on, use `factor`": an exposure step or a cloud.
struct FrameFactor {
  int frame = 0;
  double factor = 1.0;
};

struct SynthConfig {
  std::uint64_t seed = 1;  // texture layout, sky sample patterns and noise
  int width = 640;
  int height = 480;
  int frames = 14;
  double interval_s = 0.25;
  Site site{48.2082, 16.3738, 190.0};  // Vienna, as the courtyard demo
  TimePoint t_first = *parse_iso8601_utc("2024-04-18T08:00:00Z");

  // Sun position: both set = used as given (apparent elevation); otherwise
  // computed from site and t_first with solar_position().
  std::optional<double> sun_azimuth_deg;
  std::optional<double> sun_elevation_deg;
  bool sun = true;                                    // false: overcast, sun_present false
  cv::Vec3d sun_irradiance_rgb{620.0, 582.8, 527.0};  // E_sun_perp per channel
  cv::Vec3d sky_radiance_rgb{69.7, 74.2, 80.5};       // L_sky per channel
  // The sky's shape: L(d) = L_sky (1 + sky_horizon (1 - d_z))
  //   (1 + sky_circumsolar max(0, d.s)^sky_circumsolar_power); 0, 0 = uniform.
  double sky_horizon = 0;
  double sky_circumsolar = 0;
  double sky_circumsolar_power = 6;

  // Camera (left); the right camera is the left one moved by baseline_m along
  // its +x axis. fx = 0 means a 66 deg horizontal field of view.
  double fx = 0;
  double baseline_m = 0.12;
  double camera_height_m = 2.41;
  double pitch_down_deg = 27.0;
  double view_azimuth_deg = 340.9;
  bool with_disparity = false;  // write camera-supplied disparity from the true depth

  // Image formation. exposure_K = 0: the brightest sunlit white surface
  // (facing the sun, open sky) encodes at 90 % of full scale in linear terms,
  // at the largest exposure and sun factor of the recording.
  double exposure_K = 0;
  double noise_sigma_dn = 0;
  std::vector<FrameFactor> exposure_steps;  // auto-exposure changes
  std::vector<FrameFactor> clouds;          // sun strength changes

  // Scene content.
  bool with_wall = true;
  bool with_box = true;
  bool with_occluder = true;
  bool wet_patch = false;       // a grey darkening of the ground from frame frames/2 on
  bool pan_tilt = false;        // the head pans and tilts during the middle third
  bool white_surfaces = false;  // every albedo 1, no texture (for checks of the model)
  // One bounce of interreflection from the static surfaces (as every real
  // scene has; the estimator's G term models it). Off: the paper's model exactly.
  bool interreflection = true;
  int indirect_samples = 32;  // directions of that bounce per pixel (a fixed pattern: static, not flicker)

  // Sky-visibility sampling: cosine-weighted, stratified, a fixed pattern per
  // pixel (the same in every frame). Rounded up to a square number.
  int sky_samples = 256;            // static scene, once per view and pose
  int occluder_sky_samples = 1024;  // per frame, sky hidden by the moving occluder

  // Called after each rendered frame with (frames done, frames total).
  std::function<void(int, int)> progress;
};

// Renders and writes the recording with truth into dir (created; existing
// files of the same names are overwritten). Throws InputError on a bad config.
void write_synthetic_recording(const std::filesystem::path& dir, const SynthConfig& config);

// Checks a config; throws InputError("synth", 0, ...) naming the bad field.
void validate_synth_config(const SynthConfig& config);

// Option parsing shared by the CLI: "FRAME:FACTOR" and "R,G,B". Throw
// InputError naming `option` on malformed text or non-finite numbers.
FrameFactor parse_frame_factor(std::string_view text, const std::string& option);
cv::Vec3d parse_rgb(std::string_view text, const std::string& option);

namespace synth {
// The truth images' encodings (docs/truth.md), also used for debug images:
// 16-bit planar depth in mm (0 = none, clipped at 65535) and 16-bit normals
// (n + 1) / 2 * 65535, RGB order in memory.
cv::Mat encode_depth_mm(const cv::Mat& depth_m);
cv::Mat encode_normals(const cv::Mat& normals);
}  // namespace synth

}  // namespace probeless
