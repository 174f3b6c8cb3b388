// The filtered k and its published sigma (see published_sigma.hpp).
#include "published_sigma.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {

// A fit without a sigma (rank-deficient) counts as known to one vote bin.
std::array<double, 3> filter_ratio(const FrameContext& ctx, RatioFilter& filter, FitResult& best,
                                   const std::array<double, 3>& systematic_var, std::string& why) {
  const EstimatorConfig& cfg = ctx.cfg;
  std::array<double, 3> sigma{}, scatter{};
  for (int c = 0; c < 3; ++c)
    sigma[c] = std::isfinite(best.sigma_log_k[c]) ? best.sigma_log_k[c] : ctx.window.k_axis().width();
  if (cfg.filter_ratio) {
    RatioFilterParams fp;
    fp.drift_per_sqrt_s = cfg.filter_drift_per_sqrt_s;
    fp.change_sigmas = cfg.filter_change_sigmas;
    fp.forgetting_s = cfg.forgetting_s;
    fp.scatter_memory_s = cfg.window_s;
    const RatioFilterOutput f = filter.update(ctx.t, best.params.log_k, sigma, systematic_var, fp);
    best.params.log_k = f.log_k;
    sigma = f.sigma_log_k;
    scatter = f.scatter_var;
    if (f.change) why += "; k changed: the filter follows the frame";
  }
  // Systematic terms are the same in every frame: not averaged by the filter.
  // V_sky's shared error is no change of the light either, but it does not
  // vary between frames, so the change gate need not allow for it.
  // The innovations' scatter (ratio_filter.hpp) is the same uncertainty seen
  // from the frames: a fit that switches between explanations of the window
  // (sky model, G's level, G or none) scatters by the distance the
  // systematic terms state beforehand. The larger of the two is kept, so the
  // switching is not counted twice, and where the systematic terms miss it
  // (a BIC weight near 0 or 1 for fits that then alternate) the scatter shows it.
  const double v2 = cfg.vsky_rel_sigma * cfg.vsky_rel_sigma;
  for (int c = 0; c < 3; ++c)
    sigma[c] = std::sqrt(sigma[c] * sigma[c] + std::max(systematic_var[c] + v2, scatter[c]));
  return sigma;
}

}  // namespace probeless::estimate_detail
