// Hysteresis between the uniform and the gradient sky (see sky_model_choice.hpp).
#include "sky_model_choice.hpp"

#include <cmath>

namespace probeless::estimate_detail {

LightModel SkyModelChoice::decide(double d, double margin, int frames) {
  const bool gradient_now = current_ == LightModel::SunGradientSky;
  // Evidence for the other model: the gradient by more than the margin, or
  // (when the gradient is published) the uniform sky by more than it. A
  // gradient that was not fitted is evidence for the uniform sky.
  const bool other = gradient_now ? !(d > -margin) : (std::isfinite(d) && d > margin);
  streak_ = other ? streak_ + 1 : 0;
  if (streak_ >= frames) {
    current_ = gradient_now ? LightModel::SunUniformSky : LightModel::SunGradientSky;
    streak_ = 0;
  }
  return current_;
}

}  // namespace probeless::estimate_detail
