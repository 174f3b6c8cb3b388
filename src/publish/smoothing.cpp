#include "smoothing.hpp"

#include "probeless/sh.hpp"
#include "probeless/time.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace probeless::publish {
namespace {

void blend(Rgb& state, const Rgb& newest, double alpha) {
  for (int c = 0; c < 3; ++c) state[c] += alpha * (newest[c] - state[c]);
}
void blend(double& state, double newest, double alpha) { state += alpha * (newest - state); }

// The SH of the (smoothed) levels, as the estimator builds them (sh.hpp).
void rebuild_sh(Illumination& il) {
  const double s_up = std::isfinite(il.sun_direction_enu[2]) ? std::max(0.0, il.sun_direction_enu[2]) : 0.0;
  ShEnvironment env;
  env.sun_irradiance = il.sun_irradiance;
  env.sun_enu = il.sun_direction_enu;
  env.sky_irradiance = il.sky_irradiance;
  env.sky_gradient = il.sky_gradient;
  for (int c = 0; c < 3; ++c)
    env.ground_radiance[c] =
        il.ground_albedo[c] * (il.sky_irradiance[c] + s_up * il.sun_irradiance[c]) / std::numbers::pi;
  il.ground_radiance = env.ground_radiance;
  const ShCoefficients total = project_environment_enu(env);
  il.sh_enu = to_float(total);
  il.sh_yup = to_float(rotate_sh(total, yup_from_enu()));
  env.sun_irradiance = {0, 0, 0};
  il.sh_ambient_enu = to_float(project_environment_enu(env));
}

}  // namespace

Illumination LightSmoother::apply(const Illumination& newest) {
  const bool restart = !newest.valid || !state_ || !state_->valid || newest.t < state_->t;
  if (restart || !(tau_s_ > 0)) {
    state_ = newest;
    return newest;
  }
  const double dt = seconds_between(state_->t, newest.t);
  const double alpha = 1.0 - std::exp(-dt / tau_s_);
  Illumination out = newest;
  const Illumination& old = *state_;
  out.sun_irradiance = old.sun_irradiance;
  out.sun_radiance = old.sun_radiance;
  out.sky_irradiance = old.sky_irradiance;
  out.sky_radiance = old.sky_radiance;
  out.sky_gradient = old.sky_gradient;
  out.ratio_sun_over_sky = old.ratio_sun_over_sky;
  out.ratio_uncertainty = old.ratio_uncertainty;
  out.shadow_intensity = old.shadow_intensity;
  out.ground_albedo = old.ground_albedo;
  blend(out.sun_irradiance, newest.sun_irradiance, alpha);
  blend(out.sun_radiance, newest.sun_radiance, alpha);
  blend(out.sky_irradiance, newest.sky_irradiance, alpha);
  blend(out.sky_radiance, newest.sky_radiance, alpha);
  blend(out.sky_gradient, newest.sky_gradient, alpha);
  blend(out.ratio_sun_over_sky, newest.ratio_sun_over_sky, alpha);
  blend(out.ratio_uncertainty, newest.ratio_uncertainty, alpha);
  blend(out.shadow_intensity, newest.shadow_intensity, alpha);
  blend(out.ground_albedo, newest.ground_albedo, alpha);
  rebuild_sh(out);
  state_ = out;
  return out;
}

}  // namespace probeless::publish
