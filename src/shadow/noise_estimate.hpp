// Per-frame-pair statistics estimated from a pixel subsample: the global gain
// (auto exposure), the disparity-change threshold, the intensity noise model
// sigma(I) and the log-chromaticity noise. All robust (medians and MADs), so the
// few percent of pixels that really changed do not bias them.
#pragma once

#include "probeless/select.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

namespace probeless::shadow {

struct NoiseEstimate {
  cv::Vec3f gain{1, 1, 1};           // per channel: current = gain * reference on unchanged pixels
  float disparity_threshold_px = 0;  // |d_now - d_ref| above this is a depth change
  // sigma of (I_now - I_ref_gain) for I = R+G+B, tabulated over sqrt(I / 3) in
  // [0, 1]: sigma_lut[i] at sqrt(I/3) = i / (kLutSize - 1).
  static constexpr int kLutSize = 256;
  std::array<float, kLutSize> sigma_lut{};
  // Relative noise squared, (sigma(I) / I)^2, on the same grid.
  std::array<float, kLutSize> rel_var_lut{};
  // Variance of one component of the log-chromaticity change between two
  // frames of a static pixel whose intensity R+G+B is about I, same grid. Measured
  // directly (path-tracing and demosaicing noise is largely common to the three
  // channels, so it cannot be predicted from the intensity noise).
  std::array<float, kLutSize> chroma_var_lut{};
  float chroma_sigma = 0;         // robust sigma of one component over all static samples
  float intensity_noise_rel = 0;  // median relative noise of the samples
  int gain_samples = 0;

  static int lut_index(float intensity_sum) {
    const float u = std::sqrt(std::max(intensity_sum, 0.0f) * (1.0f / 3.0f));
    const int i = static_cast<int>(u * (kLutSize - 1) + 0.5f);
    return i < 0 ? 0 : (i >= kLutSize ? kLutSize - 1 : i);
  }
  float sigma(float intensity_sum) const { return sigma_lut[lut_index(intensity_sum)]; }
  float rel_var(float intensity_sum) const { return rel_var_lut[lut_index(intensity_sum)]; }
  // Chromaticity-shift variance of a pixel that went from i_lit to i_now: each
  // frame contributes half of the two-frame variance at its own intensity.
  float chroma_var(float i_now, float i_lit) const {
    return 0.5f * (chroma_var_lut[lut_index(i_now)] + chroma_var_lut[lut_index(i_lit)]);
  }
};

struct NoiseConfig {
  int subsample_step = 8;
  double disparity_k_sigma = 2.5;
  double min_disparity_change_px = 0.05;
  double disparity_noise_quantile = 0.5;  // sigma = this quantile of |dd| / its half-normal value
  int min_samples = 32;                   // fewer usable samples: gain 1
};

// Reusable scratch so that steady-state estimation does not allocate.
struct NoiseScratch {
  std::vector<float> values;
  std::vector<float> values2;
  struct Sample {
    cv::Vec3f now, ref;
  };
  std::vector<Sample> samples;
  std::vector<unsigned char> inlier;
  std::array<std::vector<float>, 16> per_bin;  // one per intensity bin
};

// z with P(|x| <= z) = q for a standard normal x, q in (0, 1): the MAD's
// 0.6745 at q = 0.5, 1.645 at q = 0.9.
double half_normal_quantile(double q);

// known_gain: the camera's exposure ratio now/ref (metadata); when given it is
// the gain of every channel and only the inliers are estimated.
NoiseEstimate estimate_noise(const cv::Mat& rgb_now, const cv::Mat& flags_now, const cv::Mat& disp_now,
                             const cv::Mat& rgb_ref, const cv::Mat& flags_ref, const cv::Mat& disp_ref,
                             const NoiseConfig& config, NoiseScratch& scratch,
                             std::optional<float> known_gain = std::nullopt);

}  // namespace probeless::shadow
