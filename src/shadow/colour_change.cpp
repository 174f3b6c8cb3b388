#include "colour_change.hpp"

#include "probeless/response.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <array>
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

// I_now - I_lit and I_lit of pixels [x, x + 4), in the order of code_of's
// operations.
struct Sums4 {
  cv::v_float32x4 d, i_lit;
};

inline __attribute__((always_inline)) Sums4 sums_x4(const float* now, const float* ref,
                                                    const cv::v_float32x4 g[3]) {
  cv::v_float32x4 nr, ng, nb, rr, rg, rb;
  cv::v_load_deinterleave(now, nr, ng, nb);
  cv::v_load_deinterleave(ref, rr, rg, rb);
  const cv::v_float32x4 i_now = (nr + ng) + nb;
  const cv::v_float32x4 i_lit = (g[0] * rr + g[1] * rg) + g[2] * rb;
  return {i_now - i_lit, i_lit};
}

// Beyond this intensity the table index overflows the int conversion and
// clamps to entry 0 (NoiseEstimate::lut_index): the bound does not hold
// there, so such pixels take the exact test. Linear images reach about 3.
constexpr float kBoundedIntensity = 1e6f;

// All-ones lanes where |d| lies within the bound (so the pixel is
// unchanged); NaN fails the comparisons and takes the exact test.
inline __attribute__((always_inline)) cv::v_float32x4 within_bound(const Sums4& s, const cv::v_float32x4& a,
                                                                   const cv::v_float32x4& b,
                                                                   const cv::v_float32x4& cap) {
  return (cv::v_abs(s.d) <= cv::v_min(a + b * s.i_lit, cap)) &
         (s.i_lit <= cv::v_setall_f32(kBoundedIntensity));
}

// Codes of four pixels as 32-bit lanes (0, kBrighter or kDarker), the flags
// not yet applied. The threshold's table index is NoiseEstimate::lut_index:
// a NaN intensity truncates to INT_MIN and clamps to 0 (its delta is not
// finite, so it stays unchanged).
inline __attribute__((always_inline)) cv::v_int32x4 codes_x4(const Sums4& s, float k,
                                                             const float* sigma_lut) {
  const cv::v_float32x4 zero = cv::v_setzero_f32(), third = cv::v_setall_f32(1.0f / 3.0f);
  const cv::v_float32x4 top = cv::v_setall_f32(NoiseEstimate::kLutSize - 1), half = cv::v_setall_f32(0.5f);
  const cv::v_int32x4 lo = cv::v_setzero_s32(), hi = cv::v_setall_s32(NoiseEstimate::kLutSize - 1);
  const cv::v_float32x4 u = cv::v_sqrt(cv::v_max(s.i_lit, zero) * third);
  const cv::v_int32x4 index = cv::v_min(cv::v_max(cv::v_trunc(u * top + half), lo), hi);
  const cv::v_float32x4 threshold = cv::v_setall_f32(k) * cv::v_lut(sigma_lut, index);
  // |d| <= FLT_MAX fails for NaN and infinity: those stay unchanged.
  const cv::v_float32x4 finite = cv::v_abs(s.d) <= cv::v_setall_f32(std::numeric_limits<float>::max());
  const cv::v_int32x4 brighter = cv::v_reinterpret_as_s32(finite & (s.d > threshold));
  const cv::v_int32x4 darker = cv::v_reinterpret_as_s32(finite & (s.d < zero - threshold));
  return (brighter & cv::v_setall_s32(kBrighter)) | (darker & cv::v_setall_s32(kDarker));
}

// The intensity range [0, upper] whose pixels take table entry i (the index
// rounds sqrt(I / 3) (kLutSize - 1)), widened by far more than float
// rounding moves the index at an entry's edge.
double entry_upper_intensity(int i) {
  const double u = (i + 0.5) / (NoiseEstimate::kLutSize - 1);
  return 3.0 * u * u * (1.0 + 1e-3);
}

// The largest slope b for which a + b I stays below every entry's allowed
// bound up to its upper intensity (the last entry is left to the cap: its
// range is unbounded); -1 when a itself is above one.
double steepest_slope(const std::array<double, NoiseEstimate::kLutSize>& allowed, double a) {
  double b = std::numeric_limits<double>::infinity();
  for (int i = 0; i + 1 < NoiseEstimate::kLutSize; ++i) {
    if (!(a <= allowed[static_cast<std::size_t>(i)])) return -1;
    b = std::min(b, (allowed[static_cast<std::size_t>(i)] - a) / entry_upper_intensity(i));
  }
  return b;
}

}  // namespace

UnchangedBound unchanged_bound(const NoiseEstimate& noise, float k) {
  constexpr int n = NoiseEstimate::kLutSize;
  // Each entry's threshold as the exact test computes it (a float product),
  // less a relative margin of 1e-4: the bound's own float rounding is ~1e-7.
  std::array<double, n> allowed{};
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const float t = k * noise.sigma_lut[static_cast<std::size_t>(i)];
    if (!std::isfinite(t) || !(t > 0)) return {};
    allowed[static_cast<std::size_t>(i)] = static_cast<double>(t) * (1.0 - 1e-4);
    lowest = std::min(lowest, allowed[static_cast<std::size_t>(i)]);
  }
  const double cap = allowed[n - 1];
  // Intercepts from 0 to the lowest threshold: the line that covers the
  // largest share of the thresholds over the grid wins.
  UnchangedBound best;
  double best_cover = -1;
  for (int j = 0; j <= 8; ++j) {
    const double a = lowest * j / 8.0;
    const double b = steepest_slope(allowed, a);
    if (b < 0) continue;
    double cover = 0;
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(i) / (n - 1);
      cover += std::min(a + b * 3.0 * u * u, cap) / allowed[static_cast<std::size_t>(i)];
    }
    if (cover > best_cover) {
      best_cover = cover;
      best = {static_cast<float>(a), static_cast<float>(b), static_cast<float>(cap)};
    }
  }
  // The float conversions round to nearest: step each down to stay below.
  best.a = std::nextafter(best.a, 0.0f);
  best.b = std::nextafter(best.b, 0.0f);
  best.cap = std::nextafter(best.cap, 0.0f);
  return best;
}

void colour_change_row(const cv::Vec3f* now, const cv::Vec3f* ref, const std::uint8_t* flags_now,
                       const std::uint8_t* flags_ref, int cols, const cv::Vec3f& gain, float k,
                       const NoiseEstimate& noise, const UnchangedBound& bound, std::uint8_t* code) {
  const cv::v_float32x4 g[3] = {cv::v_setall_f32(gain[0]), cv::v_setall_f32(gain[1]),
                                cv::v_setall_f32(gain[2])};
  const cv::v_float32x4 a = cv::v_setall_f32(bound.a), b = cv::v_setall_f32(bound.b),
                        cap = cv::v_setall_f32(bound.cap);
  const cv::v_uint8x16 non_finite = cv::v_setall_u8(kPixelNonFinite), none = cv::v_setzero_u8();
  const float* n = &now[0][0];
  const float* r = &ref[0][0];
  const float* lut = noise.sigma_lut.data();
  int x = 0;
  // Sixteen pixels at a time: when all lie within the bound they are
  // unchanged; else four groups of four codes packed to bytes, then cleared
  // where either frame flags the pixel non-finite.
  for (; x + 16 <= cols; x += 16) {
    const Sums4 s0 = sums_x4(n + 3 * x, r + 3 * x, g), s1 = sums_x4(n + 3 * (x + 4), r + 3 * (x + 4), g);
    const Sums4 s2 = sums_x4(n + 3 * (x + 8), r + 3 * (x + 8), g),
                s3 = sums_x4(n + 3 * (x + 12), r + 3 * (x + 12), g);
    const cv::v_float32x4 quiet = within_bound(s0, a, b, cap) & within_bound(s1, a, b, cap) &
                                  within_bound(s2, a, b, cap) & within_bound(s3, a, b, cap);
    if (cv::v_check_all(quiet)) {
      cv::v_store(code + x, none);
      continue;
    }
    const cv::v_int16x8 lo = cv::v_pack(codes_x4(s0, k, lut), codes_x4(s1, k, lut));
    const cv::v_int16x8 hi = cv::v_pack(codes_x4(s2, k, lut), codes_x4(s3, k, lut));
    const cv::v_uint8x16 flagged = (cv::v_load(flags_now + x) | cv::v_load(flags_ref + x)) & non_finite;
    cv::v_store(code + x, cv::v_pack_u(lo, hi) & (flagged == none));
  }
  for (; x < cols; ++x) code[x] = code_of(now[x], ref[x], flags_now[x] | flags_ref[x], gain, k, noise);
}

}  // namespace probeless::shadow
