// Validation of the estimator's configuration: every knob is checked before
// use, and the first bad one is named.
#include "probeless/estimate.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace probeless {

void validate(const EstimatorConfig& c) {
  auto fail = [](const char* what) { throw std::invalid_argument(std::string("estimate config: ") + what); };
  if (c.ratio_bins < 8 || c.ratio_bins > 65536) fail("ratio_bins must be in [8, 65536]");
  if (c.line_k_bins < 8 || c.line_s_bins < 8 || c.line_k_bins * c.line_s_bins > 1 << 20)
    fail("line_k_bins and line_s_bins must be >= 8 with a product <= 2^20");
  if (!(c.k_min > 0 && c.k_max > c.k_min)) fail("need 0 < k_min < k_max");
  if (!(c.s_min > 0 && c.s_max > c.s_min)) fail("need 0 < s_min < s_max");
  if (c.max_votes < 1 || c.max_line_votes < 1 || c.max_candidates < 1)
    fail("max_votes, max_line_votes and max_candidates must be >= 1");
  if (!(c.min_cos_sun > 0 && c.min_cos_sun < 1)) fail("min_cos_sun must be in (0, 1)");
  if (!(c.min_vsky > 0 && c.min_vsky < 1)) fail("min_vsky must be in (0, 1)");
  if (!(c.min_ratio > 0 && c.max_ratio < 1 && c.min_ratio < c.max_ratio))
    fail("need 0 < min_ratio < max_ratio < 1");
  if (!(c.loss_scale > 0) || !(c.inlier_log_tol > 0)) fail("loss_scale and inlier_log_tol must be > 0");
  if (c.refine_max_iterations < 1) fail("refine_max_iterations must be >= 1");
  if (!(c.max_inlier_log_tol >= c.inlier_log_tol) || !(c.inlier_spread_factor > 0))
    fail("need max_inlier_log_tol >= inlier_log_tol and inlier_spread_factor > 0");
  if (!(c.max_indirect_share > 0 && c.max_indirect_share <= 1) ||
      !(c.min_line_support_ratio >= 0 && c.min_line_support_ratio <= 1) ||
      !(c.min_implied_albedo >= 0 && c.max_implied_albedo > c.min_implied_albedo))
    fail(
        "indirect-light plausibility: max_indirect_share in (0, 1], min_line_support_ratio in [0, 1], "
        "0 <= min_implied_albedo < max_implied_albedo");
  if (c.refine_max_samples < 1 || c.keep_per_frame < 1)
    fail("refine_max_samples and keep_per_frame must be >= 1");
  if (c.correlation_px < 1 || c.correlation_px > 4096) fail("correlation_px must be in [1, 4096]");
  if (!(c.forgetting_s > 0) || !(c.window_s > 0) || !(c.hold_max_s >= 0))
    fail("temporal constants must be > 0");
  if (!(c.filter_drift_per_sqrt_s > 0) || !(c.filter_change_sigmas > 0) ||
      !std::isfinite(c.filter_drift_per_sqrt_s) || !std::isfinite(c.filter_change_sigmas))
    fail("filter_drift_per_sqrt_s and filter_change_sigmas must be finite and > 0");
  if (!(c.albedo_prior > 0 && c.albedo_prior <= 1)) fail("albedo_prior must be in (0, 1]");
  if (!(c.indirect_rel_sigma >= 0) || !std::isfinite(c.indirect_rel_sigma))
    fail("indirect_rel_sigma must be finite and >= 0");
  if (!(c.albedo_log_sigma >= 0) || !std::isfinite(c.albedo_log_sigma))
    fail("albedo_log_sigma must be finite and >= 0");
  if (!(c.vsky_rel_sigma >= 0) || !std::isfinite(c.vsky_rel_sigma))
    fail("vsky_rel_sigma must be finite and >= 0");
  if (!(c.level_prior_sigma > 0)) fail("level_prior_sigma must be > 0");
  if (!(c.sky_only_vsky > 0 && c.sky_only_vsky <= 1)) fail("sky_only_vsky must be in (0, 1]");
  if (!(c.ground_albedo >= 0 && c.ground_albedo <= 1)) fail("ground_albedo must be in [0, 1]");
  if (!(c.min_sun_ratio >= 0) || !(c.sun_test_sigmas >= 0) || !std::isfinite(c.min_sun_ratio) ||
      !std::isfinite(c.sun_test_sigmas))
    fail("min_sun_ratio and sun_test_sigmas must be finite and >= 0");
  if (c.model_switch_frames < 1 || !(c.bic_margin >= 0)) fail("model_switch_frames >= 1, bic_margin >= 0");
  if (c.min_inliers < 1 || !(c.min_support >= 0 && c.min_support < 1))
    fail("min_inliers >= 1, min_support in [0, 1)");
}

}  // namespace probeless
