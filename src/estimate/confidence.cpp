#include "confidence.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {

double estimate_confidence(double support, std::size_t inliers, int min_inliers,
                           const std::array<double, 3>& sigma_log_k) {
  const double rel = (sigma_log_k[0] + sigma_log_k[1] + sigma_log_k[2]) / 3;
  const double enough = std::min(1.0, static_cast<double>(inliers) / (4.0 * min_inliers));
  return support * enough * std::exp(-rel / 0.05);
}

}  // namespace probeless::estimate_detail
