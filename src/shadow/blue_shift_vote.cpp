#include "blue_shift_vote.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace probeless::shadow {

namespace {

// The bin of an angle a in [-pi, pi] among `bins` over the circle.
int bin_of_angle(double a, int bins) {
  // a + pi >= 0 but for float's -pi, a hair below -pi: truncation is the
  // floor there, and both give 0 after the clamp for (-1, 0). (A floor of
  // a double is a dozen instructions without SSE4.1; this runs per vote.)
  const int b = static_cast<int>((a + std::numbers::pi) / (2.0 * std::numbers::pi) * bins);
  return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
}

struct Peak {
  int bin = -1;
  int support = -1;
};

// Slide a window of +-half_width bins; only centres with angle in (0, pi),
// i.e. dlog(B/G) > 0, may win.
Peak densest_blue_window(const std::vector<int>& histogram, int half_width) {
  const int bins = static_cast<int>(histogram.size());
  const double bin_width = 2.0 * std::numbers::pi / bins;
  // Ties (a narrow cluster fits in many windows) are broken by the support of
  // the inner half of the window, which centres the winner on the cluster.
  const int inner_width = half_width / 2;
  auto window_sum = [&](int c, int w) {
    int sum = 0;
    for (int k = -w; k <= w; ++k) sum += histogram[static_cast<std::size_t>(((c + k) % bins + bins) % bins)];
    return sum;
  };
  Peak best;
  int best_inner = -1;
  for (int c = 0; c < bins; ++c) {
    const double centre = -std::numbers::pi + (c + 0.5) * bin_width;
    if (!(centre > 0 && centre < std::numbers::pi)) continue;
    const int support = window_sum(c, half_width);
    const int inner = window_sum(c, inner_width);
    if (support > best.support || (support == best.support && inner > best_inner)) {
      best = {c, support};
      best_inner = inner;
    }
  }
  return best;
}

}  // namespace

VoteResult vote_blue_shift(const std::vector<cv::Vec2f>& shifts, const VoteConfig& config,
                           std::vector<int>& histogram) {
  VoteResult out;
  const int bins = config.bins;
  histogram.assign(static_cast<std::size_t>(bins), 0);
  // Each shift's bin, kept for the refinement below (one atan2 per shift).
  std::vector<int> bin_of_shift(shifts.size());
  for (std::size_t i = 0; i < shifts.size(); ++i) {
    bin_of_shift[i] = bin_of_angle(std::atan2(shifts[i][1], shifts[i][0]), bins);
    ++histogram[static_cast<std::size_t>(bin_of_shift[i])];
  }
  const double bin_width = 2.0 * std::numbers::pi / bins;
  const int half_width =
      std::max(0, static_cast<int>(std::floor(config.tolerance_deg * std::numbers::pi / 180.0 / bin_width)));
  const Peak peak = densest_blue_window(histogram, half_width);
  const int best = peak.bin;
  if (best < 0 || peak.support < config.min_votes) return out;

  // Refine: mean unit vector of the votes counted in the winning window, then
  // once more over the votes within tolerance of that mean.
  const float cos_tol = static_cast<float>(std::cos(config.tolerance_deg * std::numbers::pi / 180.0));
  auto in_window = [&](std::size_t i) {
    // Both bins lie in [0, bins): one wrap gives the circular distance
    // without the two divisions of a modulo (this runs once per shift).
    const int b = bin_of_shift[i];
    const int d = b >= best ? b - best : b - best + bins;
    return d <= half_width || bins - d <= half_width;
  };
  cv::Vec2f direction(0, 0);
  int n = 0;
  for (int pass = 0; pass < 2; ++pass) {
    double mx = 0, my = 0;
    int count = 0;
    for (std::size_t i = 0; i < shifts.size(); ++i) {
      const cv::Vec2f& s = shifts[i];
      const float norm = std::sqrt(s[0] * s[0] + s[1] * s[1]);
      if (!(norm > 0)) continue;
      const bool take =
          pass == 0 ? in_window(i) : s[0] * direction[0] + s[1] * direction[1] >= cos_tol * norm;
      if (!take) continue;
      mx += s[0] / norm;
      my += s[1] / norm;
      ++count;
    }
    const double len = std::hypot(mx, my);
    if (count == 0 || !(len > 0)) break;
    direction = cv::Vec2f(static_cast<float>(mx / len), static_cast<float>(my / len));
    n = count;
  }
  if (n == 0) return out;
  out.direction = direction;
  out.support = n;
  out.found = out.direction[1] > 0;
  return out;
}

}  // namespace probeless::shadow
