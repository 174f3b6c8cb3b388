#include "pipeline/search_range.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace probeless {

namespace {

// Selections of a rank near either end keep only the values from that end
// in a heap (a few hundred floats) and compare most values once with its
// top, instead of a selection over all of them.
constexpr std::size_t kHeapMost = 4096;

// The m-th of `values` in the order `before` (a strict weak order:
// std::greater for the m-th largest): a heap of the m first in that order,
// whose top is the last of them. Ties do not change the value.
template <typename Before>
float mth_in_order(const std::vector<float>& values, std::size_t m, Before before) {
  std::vector<float> heap(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(m));
  // A max-heap under `before`: its top is the latest in that order.
  std::make_heap(heap.begin(), heap.end(), before);
  for (std::size_t i = m; i < values.size(); ++i)
    if (before(values[i], heap.front())) {
      std::pop_heap(heap.begin(), heap.end(), before);
      heap.back() = values[i];
      std::push_heap(heap.begin(), heap.end(), before);
    }
  return heap.front();
}

}  // namespace

double quantile_of(std::vector<float>& values, double q) {
  const std::size_t n = values.size();
  if (n == 0) return NAN;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(n - 1));
  // The k-th smallest (from 0) is the (k+1)-th smallest and the (n-k)-th largest.
  if (n - k <= kHeapMost) return mth_in_order(values, n - k, std::greater<float>());
  if (k + 1 <= kHeapMost) return mth_in_order(values, k + 1, std::less<float>());
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

double finite_quantile(const cv::Mat& map, double q) {
  CV_Assert(map.empty() || map.type() == CV_32FC1);
  std::vector<float> v;
  for (int y = 0; y < map.rows; y += 2) {
    const float* p = map.ptr<float>(y);
    for (int x = 0; x < map.cols; x += 2)
      if (std::isfinite(p[x])) v.push_back(p[x]);
  }
  return quantile_of(v, q);
}

SearchRange::SearchRange(int max_px, SearchRangeConfig config)
    : config_(config), max_px_(max_px), range_px_(max_px) {}

void SearchRange::reset(int max_px) {
  max_px_ = max_px;
  range_px_ = max_px;
  held_frames_ = 0;
  held_px_ = 0;
  since_full_ = 0;
  lost_mean_ = NAN;
}

int SearchRange::need_px(double nearest) const {
  const double need = nearest * (1 + config_.margin_rel) + config_.margin_px;
  const int rounded = static_cast<int>(std::ceil(need / 16.0)) * 16;
  return std::clamp(rounded, 16, std::max(16, max_px_));
}

// One pass over every 2nd row and column of both maps: their finite values
// (into buffers kept from frame to frame: a fresh 300 kB one a map was a page
// fault per 4 kB) and the counts something_nearer weighs.
SearchRange::Counts SearchRange::sample(const cv::Mat& disparity, int searched_px,
                                        const cv::Mat& static_disparity) {
  now_values_.clear();
  static_values_.clear();
  Counts c;
  const float end = 0.9f * static_cast<float>(searched_px);
  for (int y = 0; y < disparity.rows; y += 2) {
    const float* p = disparity.ptr<float>(y);
    const float* s = static_disparity.ptr<float>(y);
    for (int x = 0; x < disparity.cols; x += 2) {
      const bool has_static = std::isfinite(s[x]);
      if (has_static) static_values_.push_back(s[x]);
      if (!std::isfinite(p[x])) {
        c.lost += has_static;
        continue;
      }
      now_values_.push_back(p[x]);
      c.at_end += p[x] >= end;
    }
  }
  c.valid = static_cast<long>(now_values_.size());
  c.static_valid = static_cast<long>(static_values_.size());
  return c;
}

bool SearchRange::something_nearer(const Counts& c, int searched_px) {
  const double lost_share =
      c.static_valid > 0 ? static_cast<double>(c.lost) / static_cast<double>(c.static_valid) : 0;
  const bool lost_jump = std::isfinite(lost_mean_) && lost_share > lost_mean_ + config_.lost_fraction;
  lost_mean_ = std::isfinite(lost_mean_) ? 0.8 * lost_mean_ + 0.2 * lost_share : lost_share;
  if (searched_px >= max_px_) return false;  // nothing lies beyond the whole range
  return lost_jump || (c.valid > 0 &&
                       static_cast<double>(c.at_end) >= config_.end_fraction * static_cast<double>(c.valid));
}

void SearchRange::update(const cv::Mat& disparity, int searched_px, const cv::Mat& static_disparity) {
  CV_Assert(disparity.size() == static_disparity.size());
  since_full_ = searched_px >= max_px_ ? 0 : since_full_ + 1;
  // The nearest surfaces: a high quantile, so a few stray matches do not count.
  const Counts counts = sample(disparity, searched_px, static_disparity);
  const double nearest_static = quantile_of(static_values_, 0.999);
  const double nearest_now = quantile_of(now_values_, 0.999);
  const bool nearer = something_nearer(counts, searched_px);
  if (!std::isfinite(nearest_static) || nearer || since_full_ + 1 >= config_.recheck_frames) {
    range_px_ = max_px_;  // look again over everything
    return;
  }
  if (std::isfinite(nearest_now) && nearest_now > nearest_static * (1 + config_.margin_rel)) {
    held_px_ = std::max(nearest_now, held_frames_ > 0 ? held_px_ : 0.0);
    held_frames_ = config_.hold_frames;
  } else if (held_frames_ > 0) {
    --held_frames_;
  }
  range_px_ = need_px(std::max(nearest_static, held_frames_ > 0 ? held_px_ : 0.0));
}

}  // namespace probeless
