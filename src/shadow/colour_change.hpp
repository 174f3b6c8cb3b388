// The colour test of the detector's pass over every pixel: whether R+G+B
// rose or fell beyond k sigma of its noise from the reference (after the
// gain). Most pixels do neither, so this is the part of the stage that runs
// on all of them; it goes sixteen pixels at a time, from the float images to
// the code bytes without a pass over intermediate values.
#pragma once

#include "noise_estimate.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace probeless::shadow {

enum ColourChange : std::uint8_t { kUnchanged = 0, kBrighter = 1, kDarker = 2 };

// Per pixel of a row: kUnchanged when either flag has kPixelNonFinite or
// I_now - I_lit is not finite, else kBrighter when it exceeds k sigma(I_lit),
// kDarker when below -k sigma(I_lit), I = R+G+B and lit = gain * ref per
// channel.
void colour_change_row(const cv::Vec3f* now, const cv::Vec3f* ref, const std::uint8_t* flags_now,
                       const std::uint8_t* flags_ref, int cols, const cv::Vec3f& gain, float k,
                       const NoiseEstimate& noise, std::uint8_t* code);

}  // namespace probeless::shadow
