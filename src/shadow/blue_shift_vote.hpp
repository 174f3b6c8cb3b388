// The vote for the shadows' common chromaticity-shift direction (Madsen et al.
// 2009): every non-grey candidate votes with the angle of its shift
// s = (dlog(R/G), dlog(B/G)); the window of +-tolerance with the most votes,
// centred in the blue half-plane (s_B > 0), wins; the direction is then the
// mean unit vector of the votes inside that window.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace probeless::shadow {

struct VoteConfig {
  int bins = 72;
  double tolerance_deg = 60.0;
  int min_votes = 30;
};

struct VoteResult {
  bool found = false;
  cv::Vec2f direction{0, 0};  // unit vector
  int support = 0;            // votes within tolerance of the winner
};

// shifts: the candidates' s vectors (any length > 0); histogram: scratch.
VoteResult vote_blue_shift(const std::vector<cv::Vec2f>& shifts, const VoteConfig& config,
                           std::vector<int>& histogram);

// True when s lies within tolerance of direction and points to blue (s_B > 0).
inline bool consistent_with(const cv::Vec2f& s, const cv::Vec2f& direction, float cos_tolerance) {
  const float norm = std::sqrt(s[0] * s[0] + s[1] * s[1]);
  return s[1] > 0 && s[0] * direction[0] + s[1] * direction[1] >= cos_tolerance * norm;
}

}  // namespace probeless::shadow
