// The estimator's input samples and its output: one Illumination per frame.
#pragma once

#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace probeless {

using Rgb = std::array<double, 3>;

// One verified shadow pixel with the geometry the estimator needs. All colours
// are linear camera units (the linearised pixel value, 1.0 = full scale).
struct ShadowSample {
  cv::Vec3f lit;            // P_sun, gain-compensated to the current frame
  cv::Vec3f shadow;         // P_shadow
  cv::Vec3f normal_world;   // unit ENU surface normal
  float vsky_shadowed = 1;  // sky view factor in the shadowed frame (moving object included)
  float vsky_lit = 1;       // sky view factor in the lit (reference) frame
  // Indirect irradiance gathered from the image through the depth map, in the
  // same camera units as the pixels: G = integral of P_seen * cos(theta) d(omega)
  // over the hemisphere directions that hit scene surfaces. NaN = not computed.
  cv::Vec3f indirect_shadowed{NAN, NAN, NAN};
  cv::Vec3f indirect_lit{NAN, NAN, NAN};
  // Elevation moment of the visible sky, for sky models whose radiance varies
  // with elevation: M = (1/pi) * integral over visible sky of (n.d) d_z d(omega)
  // (2/3 for an unoccluded horizontal surface). NaN = not computed.
  float sky_moment_shadowed = NAN;
  float sky_moment_lit = NAN;
  // The sky the moving object hides from the pixel in the shadowed frame
  // (cosine-weighted share of the hemisphere, as V_sky), gathered on the
  // moving object's own pixels; NaN = not gathered (V_lit - V_shadow stands in).
  float hidden_sky = NAN;
  int x = 0, y = 0;  // pixel, for debugging and per-pixel outlier maps
};

enum class LightModel {
  None,           // no estimate (yet)
  SkyOnly,        // overcast or sun below the horizon: uniform sky, no sun
  SunUniformSky,  // the paper's model: sun disc + uniform sky dome
  SunGradientSky  // sun disc + a sky whose radiance varies with elevation
};
const char* to_string(LightModel model);
// The models with a sun disc.
inline bool is_sun_model(LightModel m) {
  return m == LightModel::SunUniformSky || m == LightModel::SunGradientSky;
}

// Whether there is a direct sun, as the evidence says it. Unknown until a
// frame has shown evidence either way (no 0.5 s predecessor yet, nothing moving
// through the view, or a fitted sun too uncertain to tell from no sun).
enum class SunPresence { Unknown, Absent, Present };
const char* to_string(SunPresence presence);

// The published illumination. Units: "camera units" are linear pixel values
// (1.0 = full scale) of a white Lambertian surface, so irradiance E renders as
// E / pi on such a surface; the level follows the camera's exposure.
struct Illumination {
  std::int64_t frame_index = -1;
  TimePoint t;
  bool valid = false;  // an estimate exists (possibly stale)
  std::string reason;  // why this model / why no estimate
  LightModel model = LightModel::None;
  SunPresence sun_presence = SunPresence::Unknown;
  bool sun_present = false;  // sun_presence == Present
  bool sun_above_horizon = false;
  cv::Vec3d sun_direction_enu{0, 0, 1};     // unit, towards the sun
  cv::Vec3d sun_direction_camera{0, 0, 1};  // same, left camera frame (OpenCV)
  double sun_azimuth_deg = 0;               // from north, clockwise
  double sun_elevation_deg = 0;             // apparent (refracted)
  Rgb sun_irradiance{};                     // E_sun_perp: on a surface facing the sun
  Rgb sun_radiance{};                       // E_sun_perp / solid angle of a 0.53 deg disc
  Rgb sky_irradiance{};                     // E_sky_up: on an unoccluded horizontal surface
  Rgb sky_radiance{};                       // uniform model: E_sky_up / pi; gradient: zenith radiance
  // SunGradientSky: sky radiance L(d) = L0 * (1 + g * (d_z - 2/3)), L0 = E_sky_up / pi,
  // d_z = sin(elevation); 0 for the other models (docs/estimator.md).
  double sky_gradient = 0;
  Rgb ratio_sun_over_sky{};     // k = E_sun_perp / E_sky_up per channel
  Rgb ratio_uncertainty{};      // 1-sigma of k per channel
  double shadow_intensity = 0;  // E_sun on an up-facing surface / total: the shadow opacity
  // Below the horizon: a Lambertian ground of albedo ground_albedo under the
  // estimated light sends ground_radiance = albedo * (E_sky_up + s_z E_sun_perp) / pi.
  Rgb ground_albedo{};
  Rgb ground_radiance{};
  // L2 SH of radiance, RGB interleaved (sh.hpp). Total: sky, ground and the sun
  // as a delta; ambient: sky and ground only, so total - ambient = E_sun_perp Y_i(s).
  std::array<float, 27> sh_enu{};          // total, ENU frame
  std::array<float, 27> sh_yup{};          // total, y-up frame of WebXR/three.js/glTF: x=E, y=U, z=-N
  std::array<float, 27> sh_ambient_enu{};  // ambient, ENU frame
  double confidence = 0;                   // [0, 1]
  std::int64_t votes = 0;                  // samples that voted
  std::int64_t inliers = 0;                // samples supporting the winner
  bool stale = false;                      // no new evidence this frame
  double age_s = 0;                        // time since the evidence behind this estimate
};

}  // namespace probeless
