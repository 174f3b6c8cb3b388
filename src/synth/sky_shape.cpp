// The sky's shape and its horizontal irradiance (see sky_shape.hpp).
#include "synth/sky_shape.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace probeless::synth {

double SkyShape::factor(const cv::Vec3d& d) const {
  if (uniform()) return 1.0;
  const double toward_sun = std::max(0.0, d.dot(sun));
  return (1 + horizon * (1 - d[2])) * (1 + circumsolar * std::pow(toward_sun, power));
}

// Midpoint rule in (cos theta, phi): d_z d(omega) = mu dmu dphi, smooth for
// power >= 1 at this resolution (tested against closed forms).
double SkyShape::horizontal_factor() const {
  if (uniform()) return 1.0;
  constexpr int kMu = 400, kPhi = 800;
  double sum = 0;
  for (int i = 0; i < kMu; ++i) {
    const double mu = (i + 0.5) / kMu;
    const double r = std::sqrt(1 - mu * mu);
    for (int j = 0; j < kPhi; ++j) {
      const double phi = 2 * std::numbers::pi * (j + 0.5) / kPhi;
      sum += factor({r * std::cos(phi), r * std::sin(phi), mu}) * mu;
    }
  }
  const double cell = (1.0 / kMu) * (2 * std::numbers::pi / kPhi);
  return sum * cell / std::numbers::pi;
}

}  // namespace probeless::synth
