// The published level of the sun estimates, a median over recent frames.
//
// The level is the luminance of the up-facing irradiance S (1 + s_z k),
// relative to the exposure. Publishing the median of the last window_s of
// estimates keeps a frame whose lines fix the level badly from making the
// renderer's light flicker; a real change (a cloud, a gain step, which the
// relative units already remove) shows within half the window.
#pragma once

#include "probeless/time.hpp"

#include <array>
#include <cstddef>
#include <deque>
#include <utility>
#include <vector>

namespace probeless::estimate_detail {

class LevelHistory {
 public:
  // Adds this frame's level (from S, k and the sun's up component sun_z) and
  // scales S so that its level is the median of the estimates of the last
  // window_s seconds. Returns how many estimates the median is over; 0 when
  // this frame's level is not positive and finite (S is then unchanged).
  // A time before the last one starts the history again.
  std::size_t smooth(TimePoint t, double window_s, double sun_z, const std::array<double, 3>& k,
                     std::array<double, 3>& S);
  void clear() { history_.clear(); }

 private:
  std::deque<std::pair<TimePoint, double>> history_;
  std::vector<double> buf_;  // reused for the median
};

}  // namespace probeless::estimate_detail
