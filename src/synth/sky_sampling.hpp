// Cosine-weighted hemisphere sampling of the sky view factor
//   V_sky(p, n) = (1/pi) * integral over the hemisphere of n of
//                 cos(theta) * [direction above the horizon and unblocked] dw,
// estimated as the fraction of cosine-distributed directions that are free.
// Directions are stratified (an m x m jittered grid on the unit square mapped
// by Malley's method) and drawn from a fixed bank of patterns; each pixel uses
// the same pattern in every frame, so static pixels carry no temporal noise.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace probeless::synth {

class HemispherePatterns {
 public:
  // `samples` is rounded up to a square; `patterns` independent jitters.
  HemispherePatterns(int samples, int patterns, std::uint64_t seed);
  int samples() const { return samples_; }
  // The pattern of pixel (x, y) of view `view`: local directions (z = normal).
  const cv::Vec3d* pattern_for(int x, int y, int view) const;

 private:
  int samples_;
  int patterns_;
  std::uint64_t seed_;
  std::vector<cv::Vec3d> dirs_;
};

// An orthonormal frame (t, b, n) for a unit normal n (Duff et al. 2017).
void tangent_frame(const cv::Vec3d& n, cv::Vec3d& t, cv::Vec3d& b);

}  // namespace probeless::synth
