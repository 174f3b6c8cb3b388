// The published confidence of a sun estimate, in [0, 1].
#pragma once

#include <array>
#include <cstddef>

namespace probeless::estimate_detail {

// support (weighted inliers / weighted candidates) x enough inliers (full
// from 4 x min_inliers) x precision (exp(-mean sigma of log k / 0.05): a 5 %
// mean relative uncertainty of k gives 1/e).
double estimate_confidence(double support, std::size_t inliers, int min_inliers,
                           const std::array<double, 3>& sigma_log_k);

}  // namespace probeless::estimate_detail
