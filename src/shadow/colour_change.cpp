#include "colour_change.hpp"

#include "probeless/response.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <cmath>
#include <limits>

namespace probeless::shadow {

namespace {

// The code of one pixel, as the vector path computes it for four: the same
// operations in the same order (no fused multiply-add), so the same code to
// the bit whatever the instruction set.
std::uint8_t code_of(const cv::Vec3f& now, const cv::Vec3f& ref, std::uint8_t flags, const cv::Vec3f& g,
                     float k, const NoiseEstimate& noise) {
  const float i_now = now[0] + now[1] + now[2];
  const float i_lit = g[0] * ref[0] + g[1] * ref[1] + g[2] * ref[2];
  const float d = i_now - i_lit;
  const float threshold = k * noise.sigma_lut[static_cast<std::size_t>(NoiseEstimate::lut_index(i_lit))];
  const bool judged = (flags & kPixelNonFinite) == 0 && std::isfinite(d);
  return !judged ? kUnchanged : d > threshold ? kBrighter : d < -threshold ? kDarker : kUnchanged;
}

// Codes of pixels [x, x + 4) as four 32-bit lanes (0, kBrighter or kDarker),
// the flags not yet applied. The threshold's table index is
// NoiseEstimate::lut_index: a NaN intensity truncates to INT_MIN and clamps
// to 0 (its delta is not finite, so it stays unchanged).
inline __attribute__((always_inline)) cv::v_int32x4 codes_x4(const float* now, const float* ref,
                                                             const cv::v_float32x4 g[3], float k,
                                                             const float* sigma_lut) {
  const cv::v_float32x4 zero = cv::v_setzero_f32(), third = cv::v_setall_f32(1.0f / 3.0f);
  const cv::v_float32x4 top = cv::v_setall_f32(NoiseEstimate::kLutSize - 1), half = cv::v_setall_f32(0.5f);
  const cv::v_int32x4 lo = cv::v_setzero_s32(), hi = cv::v_setall_s32(NoiseEstimate::kLutSize - 1);
  cv::v_float32x4 nr, ng, nb, rr, rg, rb;
  cv::v_load_deinterleave(now, nr, ng, nb);
  cv::v_load_deinterleave(ref, rr, rg, rb);
  const cv::v_float32x4 i_now = (nr + ng) + nb;
  const cv::v_float32x4 i_lit = (g[0] * rr + g[1] * rg) + g[2] * rb;
  const cv::v_float32x4 d = i_now - i_lit;
  const cv::v_float32x4 u = cv::v_sqrt(cv::v_max(i_lit, zero) * third);
  const cv::v_int32x4 index = cv::v_min(cv::v_max(cv::v_trunc(u * top + half), lo), hi);
  const cv::v_float32x4 threshold = cv::v_setall_f32(k) * cv::v_lut(sigma_lut, index);
  // |d| <= FLT_MAX fails for NaN and infinity: those stay unchanged.
  const cv::v_float32x4 finite = cv::v_abs(d) <= cv::v_setall_f32(std::numeric_limits<float>::max());
  const cv::v_int32x4 brighter = cv::v_reinterpret_as_s32(finite & (d > threshold));
  const cv::v_int32x4 darker = cv::v_reinterpret_as_s32(finite & (d < zero - threshold));
  return (brighter & cv::v_setall_s32(kBrighter)) | (darker & cv::v_setall_s32(kDarker));
}

}  // namespace

void colour_change_row(const cv::Vec3f* now, const cv::Vec3f* ref, const std::uint8_t* flags_now,
                       const std::uint8_t* flags_ref, int cols, const cv::Vec3f& gain, float k,
                       const NoiseEstimate& noise, std::uint8_t* code) {
  const cv::v_float32x4 g[3] = {cv::v_setall_f32(gain[0]), cv::v_setall_f32(gain[1]),
                                cv::v_setall_f32(gain[2])};
  const cv::v_uint8x16 non_finite = cv::v_setall_u8(kPixelNonFinite), none = cv::v_setzero_u8();
  const float* n = &now[0][0];
  const float* r = &ref[0][0];
  const float* lut = noise.sigma_lut.data();
  int x = 0;
  // Sixteen pixels at a time: four groups of four codes packed to bytes, then
  // cleared where either frame flags the pixel non-finite.
  for (; x + 16 <= cols; x += 16) {
    const cv::v_int16x8 a = cv::v_pack(codes_x4(n + 3 * x, r + 3 * x, g, k, lut),
                                       codes_x4(n + 3 * (x + 4), r + 3 * (x + 4), g, k, lut));
    const cv::v_int16x8 b = cv::v_pack(codes_x4(n + 3 * (x + 8), r + 3 * (x + 8), g, k, lut),
                                       codes_x4(n + 3 * (x + 12), r + 3 * (x + 12), g, k, lut));
    const cv::v_uint8x16 flagged = (cv::v_load(flags_now + x) | cv::v_load(flags_ref + x)) & non_finite;
    cv::v_store(code + x, cv::v_pack_u(a, b) & (flagged == none));
  }
  for (; x < cols; ++x) code[x] = code_of(now[x], ref[x], flags_now[x] | flags_ref[x], gain, k, noise);
}

}  // namespace probeless::shadow
