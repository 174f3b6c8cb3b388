// The sky's radiance over directions: uniform by default, or brighter towards
// the horizon and around the sun as a clear sky is,
//   L(d) = L_sky * f(d),  f(d) = (1 + horizon (1 - d_z)) (1 + circumsolar max(0, d.s)^power)
// for d above the horizon (0 below). The horizon term is the estimator's
// elevation gradient (g = -horizon / (1 + horizon / 3) about its mean); the
// circumsolar term is what no elevation gradient describes.
#pragma once

#include <opencv2/core.hpp>

namespace probeless::synth {

struct SkyShape {
  double horizon = 0;      // >= 0
  double circumsolar = 0;  // >= 0
  double power = 6;        // >= 1: width of the circumsolar brightening
  cv::Vec3d sun{0, 0, 1};  // unit direction towards the sun (ENU)

  bool uniform() const { return horizon == 0 && circumsolar == 0; }
  // f(d) for a unit direction d above the horizon.
  double factor(const cv::Vec3d& d) const;
  // (1/pi) * integral over the upper hemisphere of f(d) d_z d(omega): the
  // horizontal irradiance is pi * L_sky * this (1 for the uniform sky).
  double horizontal_factor() const;
};

}  // namespace probeless::synth
