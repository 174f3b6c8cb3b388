// From scene radiance to 8-bit pixels, as a camera with an sRGB response:
//   linear = K * factor[i] * L,   pixel = round(255 * srgb(clip(linear, 0, 1)) + noise),
// noise ~ N(0, sigma_dn) in 8-bit units, clamped to 0..255. Left and right
// share the frame's factor; noise is independent per frame, view and pixel.
#pragma once

#include "probeless/synth.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace probeless::synth {

// Per-frame values of piecewise-constant steps ("from frame f on, factor x";
// later steps override earlier ones from their frame on; 1 before any step).
std::vector<double> per_frame_factors(const std::vector<FrameFactor>& steps, int frame_count);

// K from the config, or automatic: 0.9 / (max over channels of the radiance of
// a white surface facing the sun under the open sky, (E_sun + pi*L_sky)/pi),
// divided by the largest exposure factor times the largest sun factor.
double exposure_K(const SynthConfig& config, bool sun_present, double sky_horizontal = 1.0);

// Encodes CV_32FC3 RGB radiance into CV_8UC3 RGB. The noise stream is a pure
// function of (seed, frame, view, row), so results do not depend on threading.
cv::Mat encode_srgb8(const cv::Mat& radiance, double gain, double sigma_dn, std::uint64_t seed, int frame,
                     int view);

}  // namespace probeless::synth
