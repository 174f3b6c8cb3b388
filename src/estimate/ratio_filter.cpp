// Kalman filter on log k per channel (see ratio_filter.hpp).
#include "ratio_filter.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {
namespace {

// Rec. 709 luminance weights: the change test on one scalar, so one noisy
// channel does not restart the others.
constexpr std::array<double, 3> kWeights{0.2126, 0.7152, 0.0722};

}  // namespace

RatioFilterOutput RatioFilter::update(TimePoint t, const std::array<double, 3>& log_k,
                                      const std::array<double, 3>& sigma,
                                      const std::array<double, 3>& systematic_var,
                                      const RatioFilterParams& p) {
  RatioFilterOutput out;
  const double dt = have_ ? seconds_between(t_, t) : 0.0;
  // The fit is an exponentially weighted mean over frames (weight share a of
  // the newest, a = 1 - exp(-dt / tau)), whose variance is a / (2 - a) times a
  // frame's: the frame's own, new information has variance sigma^2 (2 - a) / a.
  const double a = have_ && dt > 0 ? std::max(-std::expm1(-dt / p.forgetting_s), 1e-3) : 1.0;
  std::array<double, 3> R{};
  for (int c = 0; c < 3; ++c) R[c] = sigma[c] * sigma[c] * (2 - a) / a;
  if (!have_ || !(dt > 0)) {
    // First measurement, or time did not advance (a restart): take it as it is.
    x_ = log_k;
    for (int c = 0; c < 3; ++c) P_[c] = sigma[c] * sigma[c];
    excess_sum_ = {};
    excess_weight_ = 0;
    have_ = true;
    t_ = t;
    out.restarted = true;
    out.log_k = x_;
    for (int c = 0; c < 3; ++c) out.sigma_log_k[c] = std::sqrt(P_[c]);
    return out;
  }
  std::array<double, 3> Pp{};
  double nu_y = 0, sd_y = 0;
  for (int c = 0; c < 3; ++c) {
    Pp[c] = P_[c] + p.drift_per_sqrt_s * p.drift_per_sqrt_s * dt;
    nu_y += kWeights[c] * (log_k[c] - x_[c]);
    sd_y += kWeights[c] *
            std::sqrt(Pp[c] + R[c] +
                      std::max(0.0, systematic_var[c]));  // channels fully correlated: the cautious spread
  }
  out.change = std::abs(nu_y) > p.change_sigmas * sd_y;
  const double decay = std::exp(-dt / p.scatter_memory_s);
  excess_weight_ = decay * excess_weight_ + 1;
  for (int c = 0; c < 3; ++c) {
    const double nu = log_k[c] - x_[c];
    // The scatter is judged against the prediction, before a change widens it.
    excess_sum_[c] = decay * excess_sum_[c] + nu * nu - (Pp[c] + R[c]);
    out.scatter_var[c] = std::max(0.0, excess_sum_[c] / excess_weight_);
    if (out.change) Pp[c] += nu * nu;
    const double gain = Pp[c] / (Pp[c] + R[c]);
    x_[c] += gain * nu;
    P_[c] = (1 - gain) * Pp[c];
    out.log_k[c] = x_[c];
    out.sigma_log_k[c] = std::sqrt(P_[c]);
  }
  t_ = t;
  return out;
}

}  // namespace probeless::estimate_detail
