#include "level_history.hpp"

#include "level.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {

std::size_t LevelHistory::smooth(TimePoint t, double window_s, double sun_z, const std::array<double, 3>& k,
                                 std::array<double, 3>& S) {
  std::array<double, 3> up{};
  for (int c = 0; c < 3; ++c) up[c] = S[c] * (1 + std::max(0.0, sun_z) * k[c]);
  const double y = luminance(up);
  if (!(y > 0) || !std::isfinite(y)) return 0;
  while (!history_.empty() &&
         (!(history_.back().first < t) || seconds_between(history_.front().first, t) > window_s))
    if (!(history_.back().first < t))
      history_.pop_back();  // time went backwards: start again
    else
      history_.pop_front();
  history_.emplace_back(t, y);
  buf_.clear();
  for (const auto& e : history_) buf_.push_back(e.second);
  const auto mid = buf_.begin() + static_cast<std::ptrdiff_t>(buf_.size() / 2);
  std::nth_element(buf_.begin(), mid, buf_.end());
  const double scale = *mid / y;
  for (double& v : S) v *= scale;
  return history_.size();
}

}  // namespace probeless::estimate_detail
