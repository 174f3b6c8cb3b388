// The variance of log(linear) from rounding to the encoded levels, as a table
// over log(linear): the chromaticity shift of a pixel whose value changed has
// independent rounding errors in both frames, which the noise measured on
// unchanged static pixels (mostly the same level in both frames) misses.
#pragma once

#include "probeless/response.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace probeless::shadow {

class QuantisationNoise {
 public:
  // Rebuilds the table when the response or the full scale changed.
  void configure(const CameraResponse& response, double full_scale);
  // Variance of log(linear) for a linear value in (0, 1]; the darkest bin's
  // below the table, 0 when the input was not quantised.
  float log_var(float linear) const {
    if (!quantised_) return 0.0f;
    if (!(linear > kMin)) return table_[0];  // also NaN: no float-to-int cast of it
    const float u = std::min((std::log2(linear) - kLog2Min) * kScale, static_cast<float>(kBins - 1));
    const int i = std::clamp(static_cast<int>(u), 0, kBins - 1);
    return table_[static_cast<std::size_t>(i)];
  }

 private:
  static constexpr int kBins = 512;
  static constexpr float kMin = 1.0f / 65536.0f;  // 2^-16
  static constexpr float kLog2Min = -16.0f;
  static constexpr float kScale = kBins / 16.0f;  // bins per octave over [2^-16, 1]
  std::array<float, kBins> table_{};
  bool quantised_ = false;
  CameraResponse response_{};
  double full_scale_ = -1;
};

}  // namespace probeless::shadow
