// The level of a frame's sun estimate (see frame_level.hpp).
#include "frame_level.hpp"

#include "level.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace probeless::estimate_detail {

// A fixed-level fit publishes the albedo prior's level, not the level its G
// was held at: that albedo switches between the prior and the scene's (from
// trusted lines) as the lines come and go, and the light would step by
// their ratio (x0.66 for 0.25 -> 0.38) with no change of gain or light.
// The scene's albedo only sets how much of the shadowed light G claims.
bool level_of(const FrameContext& ctx, const Attempt& chosen, const SkyFit& sky, std::array<double, 3>& S,
              std::string& why) {
  const EstimatorConfig& cfg = ctx.cfg;
  if (chosen.lines && !chosen.fixed_level) {
    for (int c = 0; c < 3; ++c) S[c] = std::exp(sky.best.params.log_s[c]);
    why += "; level from the indirect-light lines";
  } else {
    // A median: a stride of the inliers will do.
    stride_subsample(chosen.inliers, std::max(cfg.refine_max_samples, 1000), ctx.buffers.fit_set);
    S = albedo_prior_level(ctx.buffers.fit_set, sky.best.params, sky.model, cfg.albedo_prior);
    std::ostringstream os;
    os << "; level from the albedo prior " << cfg.albedo_prior;
    why += os.str();
  }
  for (int c = 0; c < 3; ++c)
    if (!(S[c] > 0) || !std::isfinite(S[c])) return false;
  return true;
}

}  // namespace probeless::estimate_detail
