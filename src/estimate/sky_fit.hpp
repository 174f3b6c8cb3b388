// Step 7 of a frame's estimate: no sun, the uniform or the gradient sky, by
// BIC over the window's candidates (samples counted as image cells); the
// published sky follows SkyModelChoice's hysteresis (docs/estimator.md,
// "Model selection").
#pragma once

#include "attempt.hpp"
#include "sky_model_choice.hpp"

#include <array>
#include <string>

namespace probeless::estimate_detail {

struct SkyFit {
  bool sun = true;  // false: the BIC prefers no sun (why says so)
  LightModel model = LightModel::SunUniformSky;
  FitResult best;
  std::array<double, 3> model_var{};  // variance of log k from the sky model's choice
  std::string why;
};

// Spread (std) of the gradient's regressor M / V over the samples that carry
// a sky moment; 0 with fewer than 8 values (g is not identifiable).
double moment_spread(const std::vector<const Sample*>& samples);
// Spread (std) of the sky the moving occluder hides from the shadowed pixels,
// the circumsolar term's regressor; 0 with fewer than 8 samples.
double hidden_sky_spread(const std::vector<const Sample*>& samples);

// The sky model of the chosen attempt; `choice` carries the hysteresis.
SkyFit choose_sky(const FrameContext& ctx, const Attempt& chosen, SkyModelChoice& choice);

}  // namespace probeless::estimate_detail
