// The published Illumination: irradiances, radiances, shadow intensity, SH.
#include "output.hpp"

#include "probeless/sh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace probeless {

const char* to_string(LightModel model) {
  switch (model) {
    case LightModel::None:
      return "none";
    case LightModel::SkyOnly:
      return "sky_only";
    case LightModel::SunUniformSky:
      return "sun_uniform_sky";
    case LightModel::SunGradientSky:
      return "sun_gradient_sky";
  }
  return "unknown";
}

const char* to_string(SunPresence presence) {
  switch (presence) {
    case SunPresence::Unknown:
      return "unknown";
    case SunPresence::Absent:
      return "absent";
    case SunPresence::Present:
      return "present";
  }
  return "unknown";
}

double shadow_intensity(const Rgb& sky, const Rgb& sun, const cv::Vec3d& s) {
  const double z = std::isfinite(s[2]) ? std::max(0.0, s[2]) : 0.0;
  const auto Y = [](double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; };
  const double direct = z * Y(sun[0], sun[1], sun[2]);
  const double total = Y(sky[0], sky[1], sky[2]) + direct;
  if (!(total > 0) || !std::isfinite(total)) return 0.0;
  return std::clamp(direct / total, 0.0, 1.0);
}

namespace estimate_detail {

double sun_solid_angle_sr() { return 2 * std::numbers::pi * (1 - std::cos(0.265 * std::numbers::pi / 180)); }

void set_environment_sh(Illumination& out, const Rgb& ground_albedo) {
  const cv::Vec3d s = out.sun_direction_enu;
  const double s_up = std::isfinite(s[2]) ? std::max(0.0, s[2]) : 0.0;
  ShEnvironment env;
  env.sun_irradiance = out.sun_irradiance;
  env.sun_enu = s;
  env.sky_irradiance = out.sky_irradiance;
  env.sky_gradient = out.sky_gradient;
  for (int c = 0; c < 3; ++c) {
    out.ground_albedo[c] = ground_albedo[c];
    // A Lambertian ground under the whole estimated light (sun and open sky).
    env.ground_radiance[c] =
        ground_albedo[c] * (out.sky_irradiance[c] + s_up * out.sun_irradiance[c]) / std::numbers::pi;
    out.ground_radiance[c] = env.ground_radiance[c];
  }
  const ShCoefficients total = project_environment_enu(env);
  ShEnvironment ambient = env;
  ambient.sun_irradiance = {0, 0, 0};
  out.sh_enu = to_float(total);
  out.sh_yup = to_float(rotate_sh(total, yup_from_enu()));
  out.sh_ambient_enu = to_float(project_environment_enu(ambient));
}

std::optional<Rgb> measured_ground_albedo(const Illumination& il, const cv::Vec3d& ground_mean) {
  const double s_up = std::isfinite(il.sun_direction_enu[2]) ? std::max(0.0, il.sun_direction_enu[2]) : 0.0;
  Rgb albedo{};
  for (int c = 0; c < 3; ++c) {
    const double E_up = il.sky_irradiance[c] + s_up * il.sun_irradiance[c];
    // A Lambertian surface of albedo a under irradiance E shows a E / pi.
    const double a = std::numbers::pi * ground_mean[c] / E_up;
    if (!std::isfinite(a) || !(E_up > 0) || a < 0) return std::nullopt;
    albedo[c] = std::min(a, 1.0);
  }
  return albedo;
}

Illumination make_illumination(const EstimateState& st, const SunInput& sun, const cv::Vec3d& s, double level,
                               TimePoint t, std::int64_t frame_index, const EstimatorConfig& config) {
  Illumination out;
  out.frame_index = frame_index;
  out.t = t;
  out.model = st.model;
  out.reason = st.reason;
  out.valid = st.model != LightModel::None;
  out.sun_above_horizon = sun.above_horizon;
  out.sun_direction_enu = s;
  out.sun_direction_camera = sun.R_world_from_camera.t() * s;
  out.sun_azimuth_deg = sun.azimuth_deg;
  out.sun_elevation_deg = sun.elevation_deg;
  out.age_s = std::max(0.0, seconds_between(st.evidence_t, t));
  if (!out.valid) return out;
  const bool sun_on = is_sun_model(st.model);
  out.sun_presence = sun_on ? SunPresence::Present : st.presence;
  out.sun_present = out.sun_presence == SunPresence::Present;
  out.sky_gradient = st.model == LightModel::SunGradientSky ? st.gradient : 0.0;
  const double zenith_factor = 1 + out.sky_gradient / 3.0;  // L(zenith) / L0
  for (int c = 0; c < 3; ++c) {
    const double S = st.sky_rel[c] * level;
    const double k = sun_on ? st.k[c] : 0.0;
    out.sky_irradiance[c] = S;
    out.sun_irradiance[c] = k * S;
    out.sky_radiance[c] = S / std::numbers::pi * zenith_factor;
    out.sun_radiance[c] = k * S / sun_solid_angle_sr();
    out.ratio_sun_over_sky[c] = k;
    out.ratio_uncertainty[c] = sun_on ? st.sigma_k[c] : 0.0;
  }
  out.shadow_intensity = shadow_intensity(out.sky_irradiance, out.sun_irradiance, s);
  set_environment_sh(out, {config.ground_albedo, config.ground_albedo, config.ground_albedo});
  out.confidence = std::clamp(st.confidence, 0.0, 1.0);
  out.votes = st.votes;
  out.inliers = st.inliers;
  return out;
}

}  // namespace estimate_detail
}  // namespace probeless
