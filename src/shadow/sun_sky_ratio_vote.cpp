#include "sun_sky_ratio_vote.hpp"

#include "noise_estimate.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::shadow {

bool sun_sky_ratio_point(const cv::Vec3f& lit, const cv::Vec3f& shadow, cv::Vec2f& point) {
  // y_c = lit_c / shadow_c - 1 = (lit_c - shadow_c) / shadow_c.
  float y[3];
  for (int c = 0; c < 3; ++c) {
    if (!(shadow[c] > 0) || !(lit[c] > shadow[c])) return false;
    y[c] = (lit[c] - shadow[c]) / shadow[c];
  }
  point = cv::Vec2f(std::log(y[0] / y[1]), std::log(y[2] / y[1]));
  return std::isfinite(point[0]) && std::isfinite(point[1]);
}

RatioVoteResult vote_sun_sky_ratio(const std::vector<cv::Vec2f>& points, const RatioVoteConfig& config,
                                   std::vector<int>& histogram, std::vector<float>& scratch) {
  RatioVoteResult out;
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * config.half_range / config.bin_width)));
  histogram.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0);
  const float lo = static_cast<float>(-config.half_range);
  const float inv_bin = static_cast<float>(1.0 / config.bin_width);
  auto bin_of = [&](float v, int& b) {
    const float u = (v - lo) * inv_bin;
    if (!(u >= 0) || !(u < static_cast<float>(n))) return false;
    b = static_cast<int>(u);
    return true;
  };
  for (const cv::Vec2f& p : points) {
    int bx, by;
    if (bin_of(p[0], bx) && bin_of(p[1], by)) ++histogram[static_cast<std::size_t>(by * n + bx)];
  }
  // Window sums by brute force: the grid is small (80 x 80 by default) and the
  // window 5 x 5, i.e. 160 k additions, negligible beside the per-pixel pass.
  const int w = config.window_half_bins;
  int best = -1, best_sum = 0;
  for (int by = 0; by < n; ++by)
    for (int bx = 0; bx < n; ++bx) {
      int sum = 0;
      for (int dy = std::max(0, by - w); dy <= std::min(n - 1, by + w); ++dy)
        for (int dx = std::max(0, bx - w); dx <= std::min(n - 1, bx + w); ++dx)
          sum += histogram[static_cast<std::size_t>(dy * n + dx)];
      if (sum > best_sum) {
        best_sum = sum;
        best = by * n + bx;
      }
    }
  if (best < 0 || best_sum < config.min_votes) return out;
  const float peak_x = lo + (static_cast<float>(best % n) + 0.5f) * static_cast<float>(config.bin_width);
  const float peak_y = lo + (static_cast<float>(best / n) + 0.5f) * static_cast<float>(config.bin_width);

  // The mode: per-axis medians of the points near the peak (the bin grid's
  // quantisation and the window's asymmetry vanish).
  const float half = static_cast<float>(config.refine_half_width);
  cv::Vec2f mode;
  for (int axis = 0; axis < 2; ++axis) {
    scratch.clear();
    for (const cv::Vec2f& p : points)
      if (std::abs(p[0] - peak_x) <= half && std::abs(p[1] - peak_y) <= half) scratch.push_back(p[axis]);
    out.support = static_cast<int>(scratch.size());
    mode[axis] = median_inplace(scratch);
  }
  out.mode = mode;
  out.found = out.support >= config.min_votes && std::isfinite(mode[0]) && std::isfinite(mode[1]);
  return out;
}

}  // namespace probeless::shadow
