// Per-client temporal smoothing of the published light ("smooth_s" on watch),
// so that a renderer's lighting does not flicker with frame-to-frame noise.
#pragma once

#include "probeless/illumination.hpp"

#include <optional>

namespace probeless::publish {

// First-order low pass with time constant tau (s) on the light's levels:
// x <- x + (1 - exp(-dt / tau)) (y - x), dt from the frames' acquisition times.
// Smoothed: sun and sky irradiance and radiance, sky gradient, k and its
// uncertainty, shadow intensity, ground albedo. The sun direction (computed,
// not measured), the model, confidence and the bookkeeping are the newest
// frame's; the SH are recomputed from the smoothed levels and that direction,
// so sh_total - sh_ambient stays exactly the sun's delta. A frame without an
// estimate, or one earlier than the last (a replay starting over), passes
// through unchanged and restarts the filter.
class LightSmoother {
 public:
  explicit LightSmoother(double tau_s) : tau_s_(tau_s) {}
  Illumination apply(const Illumination& newest);
  double tau_s() const { return tau_s_; }

 private:
  double tau_s_;
  std::optional<Illumination> state_;
};

}  // namespace probeless::publish
