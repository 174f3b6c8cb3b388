// Camera response: from encoded pixel values to linear relative radiance.
#pragma once

#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <utility>

namespace probeless {

// Per-pixel flags of a linearised image (CV_8UC1, bits may combine).
enum PixelFlag : std::uint8_t {
  kPixelSaturated = 1,  // some channel at or above the saturation level
  kPixelDark = 2,       // every channel below the dark level: no usable ratio
  kPixelNonFinite = 4,  // NaN or Inf in the input (float images only)
};

struct ResponseConfig {
  // Thresholds on the *encoded* value as a fraction of full scale (255 or 65535).
  // Saturation: near full scale the sensor clips, so ratios are meaningless.
  double saturation_level = 250.0 / 255.0;
  // Darkness: below this, quantisation dominates (1 DN of 8 bit is >10% here).
  double dark_level = 8.0 / 255.0;
};

struct LinearImage {
  LinearImage() = default;
  LinearImage(cv::Mat rgb_in, cv::Mat flags_in) : rgb(std::move(rgb_in)), flags(std::move(flags_in)) {}
  cv::Mat rgb;    // CV_32FC3, RGB, linear; 1.0 = the radiance that encodes to full scale
  cv::Mat flags;  // CV_8UC1, PixelFlag bits
  // Where the values came from, for their quantisation noise: the response and
  // the encoded full scale (255, 65535; 0 = float input, not quantised).
  CameraResponse response;
  double full_scale = 0;
};

// Variance of log(linear) that rounding the encoded value to an integer level
// adds (a uniform error of one level: variance 1/12 level^2, carried through
// d log(linear) / d level). 0 for full_scale 0; +inf for linear <= 0.
double log_quantisation_variance(double linear, const CameraResponse& response, double full_scale);

// Inverse of the camera response for one normalised encoded value v in [0, 1].
double linearise_value(double v, const CameraResponse& response);
// Forward response (linear -> encoded), for writers and synthetic renderers.
double encode_value(double linear, const CameraResponse& response);

// Linearises an 8- or 16-bit RGB image (or a float image already in [0, 1]).
// Exact: 8- and 16-bit inputs go through a lookup table of the exact curve.
LinearImage linearise(const cv::Mat& encoded, const CameraResponse& response,
                      const ResponseConfig& config = {});
// The same into out: its rgb and flags are written in place where they already
// have the image's size and type (every pixel is written), else allocated
// afresh. The caller must be their only user: whoever shares them sees the
// new frame.
void linearise_into(const cv::Mat& encoded, const CameraResponse& response, const ResponseConfig& config,
                    LinearImage& out);

}  // namespace probeless
