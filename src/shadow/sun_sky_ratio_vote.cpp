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

// The sums come from a summed-area table: four look-ups per window where
// adding the window up cost (2w + 1)^2, 160 k additions per frame at the
// default 80 x 80 bins, more than the rest of the vote. Integer sums: the
// same windows win as with the additions.
int densest_window(const std::vector<int>& histogram, int n, int w, std::vector<int>& integral,
                   int& best_sum) {
  const auto stride = static_cast<std::size_t>(n) + 1;
  integral.assign(stride * stride, 0);
  for (int y = 0; y < n; ++y) {
    int row = 0;
    for (int x = 0; x < n; ++x) {
      row += histogram[static_cast<std::size_t>(y * n + x)];
      integral[(static_cast<std::size_t>(y) + 1) * stride + static_cast<std::size_t>(x) + 1] =
          integral[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x) + 1] + row;
    }
  }
  const auto at = [&](int y, int x) {
    return integral[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)];
  };
  int best = -1;
  best_sum = 0;
  for (int by = 0; by < n; ++by) {
    const int y0 = std::max(0, by - w), y1 = std::min(n, by + w + 1);
    for (int bx = 0; bx < n; ++bx) {
      const int x0 = std::max(0, bx - w), x1 = std::min(n, bx + w + 1);
      const int sum = at(y1, x1) - at(y0, x1) - at(y1, x0) + at(y0, x0);
      if (sum > best_sum) {
        best_sum = sum;
        best = by * n + bx;
      }
    }
  }
  return best;
}

RatioVoteResult vote_sun_sky_ratio(const std::vector<cv::Vec2f>& points, const RatioVoteConfig& config,
                                   std::vector<int>& histogram, std::vector<float>& scratch,
                                   std::vector<int>& integral) {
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
  const int w = config.window_half_bins;
  int best_sum = 0;
  const int best = densest_window(histogram, n, w, integral, best_sum);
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
