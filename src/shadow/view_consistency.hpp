// Left/right photometric consistency of a darkening, for the diffuse-surface
// test. On a Lambertian surface a shadow darkens the point alike in both
// views: the ratio now / lit of the right image, sampled where the point
// appears there (x - d, rectified), equals the left one up to noise, whatever
// the texture (the same right pixel in both frames, so the albedo cancels). A
// glossy surface reflects the scene, and what it mirrors (a walker passing,
// the sun's highlight) lies at another depth than the surface and appears in
// another place in each view: the two ratios differ.
#pragma once

#include "probeless/response.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace probeless::shadow {

// The right view's pixels as linear values: float images are taken as linear,
// 8- and 16-bit ones go through the exact inverse of the camera response (a
// table rebuilt when the response or the depth changes).
class RightView {
 public:
  // Throws InputError when `right` is not CV_8UC3, CV_16UC3 or CV_32FC3.
  void configure(const cv::Mat& right, const CameraResponse& response);
  cv::Vec3f linear_at(const cv::Mat& right, int x, int y) const;

 private:
  std::vector<float> table_;  // encoded level -> linear
  int depth_ = -1;
  CameraResponse response_{};
};

// The four R+G+B sums of one point: left now and lit (gain-compensated), right
// now and lit (the same gain: both views share the exposure).
struct ViewPair {
  float left_now, left_lit, right_now, right_lit;
};

// True when log(left_now / left_lit) - log(right_now / right_lit) lies beyond
// k_sigma times its noise: `variance` is that difference's variance (the
// measured relative noise of the four values plus their quantisation).
// Non-positive values: no evidence, false.
bool views_disagree(const ViewPair& v, float variance, float k_sigma);

}  // namespace probeless::shadow
