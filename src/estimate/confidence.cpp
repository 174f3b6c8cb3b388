#include "confidence.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {

double relative_sigma(const std::array<double, 3>& k, const std::array<double, 3>& sigma_k) {
  double sum = 0;
  for (int c = 0; c < 3; ++c) {
    const double rel = sigma_k[c] / k[c];
    if (!(k[c] > 0) || !std::isfinite(rel) || rel < 0) return INFINITY;
    sum += rel;
  }
  return sum / 3;
}

std::size_t distinct_cells(const std::vector<const Sample*>& samples) {
  std::vector<std::int32_t> cells;
  cells.reserve(samples.size());
  for (const Sample* s : samples) cells.push_back(s->cell);
  std::sort(cells.begin(), cells.end());
  return static_cast<std::size_t>(std::unique(cells.begin(), cells.end()) - cells.begin());
}

double estimate_confidence(double support, std::size_t independent, int min_inliers, double relative_sigma) {
  const double enough =
      std::min(1.0, static_cast<double>(independent) / (4.0 * static_cast<double>(std::max(1, min_inliers))));
  const double precision =
      std::isfinite(relative_sigma) ? std::exp(-std::max(0.0, relative_sigma) / kConfidenceSigmaScale) : 0.0;
  return std::clamp(support, 0.0, 1.0) * enough * precision;
}

double sky_only_confidence(SunPresence presence, bool level_measured) {
  const double base = presence == SunPresence::Unknown ? kUnknownSunConfidence : kDecidedNoSunConfidence;
  return level_measured ? base : 0.5 * base;
}

}  // namespace probeless::estimate_detail
