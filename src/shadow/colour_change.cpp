#include "colour_change.hpp"

#include "probeless/response.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <cmath>

namespace probeless::shadow {

namespace {

// I_now - I_lit and the noise table's index of I_lit (NoiseEstimate::lut_index)
// for pixels [0, end) of a row, end a multiple of 4. The same operations in
// the same order as the scalar ones (no fused multiply-add), so the same
// values to the bit: the detections must not depend on the instruction set.
void deltas_x4(const float* now, const float* ref, int end, const cv::Vec3f& g, float* delta, int* index) {
  const cv::v_float32x4 g0 = cv::v_setall_f32(g[0]), g1 = cv::v_setall_f32(g[1]), g2 = cv::v_setall_f32(g[2]);
  const cv::v_float32x4 zero = cv::v_setzero_f32(), third = cv::v_setall_f32(1.0f / 3.0f);
  const cv::v_float32x4 top = cv::v_setall_f32(NoiseEstimate::kLutSize - 1), half = cv::v_setall_f32(0.5f);
  const cv::v_int32x4 lo = cv::v_setzero_s32(), hi = cv::v_setall_s32(NoiseEstimate::kLutSize - 1);
  for (int x = 0; x < end; x += 4) {
    cv::v_float32x4 nr, ng, nb, rr, rg, rb;
    cv::v_load_deinterleave(now + 3 * x, nr, ng, nb);
    cv::v_load_deinterleave(ref + 3 * x, rr, rg, rb);
    const cv::v_float32x4 i_now = (nr + ng) + nb;
    const cv::v_float32x4 i_lit = (g0 * rr + g1 * rg) + g2 * rb;
    cv::v_store(delta + x, i_now - i_lit);
    const cv::v_float32x4 u = cv::v_sqrt(cv::v_max(i_lit, zero) * third);
    // NaN truncates to INT_MIN, clamped to 0: such a pixel is not judged.
    const cv::v_int32x4 i = cv::v_trunc(u * top + half);
    cv::v_store(index + x, cv::v_min(cv::v_max(i, lo), hi));
  }
}

}  // namespace

void colour_change_row(const cv::Vec3f* now, const cv::Vec3f* ref, const std::uint8_t* flags_now,
                       const std::uint8_t* flags_ref, int cols, const cv::Vec3f& gain, float k,
                       const NoiseEstimate& noise, std::uint8_t* code, std::vector<float>& scratch) {
  scratch.resize(2 * static_cast<std::size_t>(cols));
  float* delta = scratch.data();
  int* index = reinterpret_cast<int*>(scratch.data() + cols);  // float and int are both 4 bytes
  static_assert(sizeof(int) == sizeof(float));
  const int end = cols / 4 * 4;
  deltas_x4(&now[0][0], &ref[0][0], end, gain, delta, index);
  for (int x = end; x < cols; ++x) {
    const float i_now = now[x][0] + now[x][1] + now[x][2];
    const float i_lit = gain[0] * ref[x][0] + gain[1] * ref[x][1] + gain[2] * ref[x][2];
    delta[x] = i_now - i_lit;
    index[x] = NoiseEstimate::lut_index(i_lit);
  }
  for (int x = 0; x < cols; ++x) {
    const float d = delta[x];
    const float threshold = k * noise.sigma_lut[static_cast<std::size_t>(index[x])];
    const bool judged = ((flags_now[x] | flags_ref[x]) & kPixelNonFinite) == 0 && std::isfinite(d);
    code[x] = !judged ? kUnchanged : d > threshold ? kBrighter : d < -threshold ? kDarker : kUnchanged;
  }
}

}  // namespace probeless::shadow
