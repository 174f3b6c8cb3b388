#include "quantisation_noise.hpp"

#include <algorithm>

namespace probeless::shadow {

void QuantisationNoise::configure(const CameraResponse& response, double full_scale) {
  if (full_scale == full_scale_ && response.kind == response_.kind && response.gamma == response_.gamma)
    return;
  response_ = response;
  full_scale_ = full_scale;
  quantised_ = full_scale > 0;
  if (!quantised_) return;
  for (int i = 0; i < kBins; ++i) {
    // The bin's centre in log2(linear).
    const double linear = std::exp2(kLog2Min + (i + 0.5) / kScale);
    const double v = log_quantisation_variance(linear, response, full_scale);
    table_[static_cast<std::size_t>(i)] = static_cast<float>(std::min(v, 1e6));
  }
}

}  // namespace probeless::shadow
