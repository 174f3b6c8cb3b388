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

// A bound below the threshold k sigma(I_lit) at every intensity up to 10^6
// (far beyond a linear image's ~3; the exact test takes the rest): a line
// capped, min(a + b I_lit, cap). A pixel with |I_now - I_lit| within it is
// unchanged whatever its table entry, so sixteen such pixels need neither
// the square root nor the table look-ups of the exact test (most pixels of a
// frame are well inside their noise). cap < 0: no bound, every pixel takes
// the exact test.
struct UnchangedBound {
  float a = 0, b = 0, cap = -1;
};

// The bound for this frame's noise table and k: of the lines below the table
// (with a margin far beyond float rounding, and through the end of each
// entry's intensity range), the one nearest the thresholds on the table's
// grid. No bound when a threshold is not finite.
UnchangedBound unchanged_bound(const NoiseEstimate& noise, float k);

// Per pixel of a row: kUnchanged when either flag has kPixelNonFinite or
// I_now - I_lit is not finite, else kBrighter when it exceeds k sigma(I_lit),
// kDarker when below -k sigma(I_lit), I = R+G+B and lit = gain * ref per
// channel. bound: unchanged_bound(noise, k) (or none); the codes are the
// same with any bound that lies below the thresholds.
void colour_change_row(const cv::Vec3f* now, const cv::Vec3f* ref, const std::uint8_t* flags_now,
                       const std::uint8_t* flags_ref, int cols, const cv::Vec3f& gain, float k,
                       const NoiseEstimate& noise, const UnchangedBound& bound, std::uint8_t* code);

}  // namespace probeless::shadow
