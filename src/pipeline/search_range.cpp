#include "pipeline/search_range.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace probeless {

double finite_quantile(const cv::Mat& map, double q) {
  CV_Assert(map.empty() || map.type() == CV_32FC1);
  std::vector<float> v;
  v.reserve(map.total() / 4);
  for (int y = 0; y < map.rows; y += 2) {
    const float* p = map.ptr<float>(y);
    for (int x = 0; x < map.cols; x += 2)
      if (std::isfinite(p[x])) v.push_back(p[x]);
  }
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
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

bool SearchRange::something_nearer(const cv::Mat& disparity, int searched_px,
                                   const cv::Mat& static_disparity) {
  long valid = 0, at_end = 0, static_valid = 0, lost = 0;
  const float end = 0.9f * static_cast<float>(searched_px);
  for (int y = 0; y < disparity.rows; y += 2) {
    const float* p = disparity.ptr<float>(y);
    const float* s = static_disparity.ptr<float>(y);
    for (int x = 0; x < disparity.cols; x += 2) {
      const bool has_static = std::isfinite(s[x]);
      static_valid += has_static;
      if (!std::isfinite(p[x])) {
        lost += has_static;
        continue;
      }
      ++valid;
      at_end += p[x] >= end;
    }
  }
  const double lost_share =
      static_valid > 0 ? static_cast<double>(lost) / static_cast<double>(static_valid) : 0;
  const bool lost_jump = std::isfinite(lost_mean_) && lost_share > lost_mean_ + config_.lost_fraction;
  lost_mean_ = std::isfinite(lost_mean_) ? 0.8 * lost_mean_ + 0.2 * lost_share : lost_share;
  if (searched_px >= max_px_) return false;  // nothing lies beyond the whole range
  return lost_jump ||
         (valid > 0 && static_cast<double>(at_end) >= config_.end_fraction * static_cast<double>(valid));
}

void SearchRange::update(const cv::Mat& disparity, int searched_px, const cv::Mat& static_disparity) {
  CV_Assert(disparity.size() == static_disparity.size());
  since_full_ = searched_px >= max_px_ ? 0 : since_full_ + 1;
  // The nearest surfaces: a high quantile, so a few stray matches do not count.
  const double nearest_static = finite_quantile(static_disparity, 0.999);
  const double nearest_now = finite_quantile(disparity, 0.999);
  const bool nearer = something_nearer(disparity, searched_px, static_disparity);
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
