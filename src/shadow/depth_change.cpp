#include "depth_change.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <cmath>
#include <limits>

namespace probeless::shadow {

namespace {

// Pixels [x, x + 4) of mark_depth_change_row at once: the weak changes as
// all-ones lanes, the strong ones as bits of `strong` (lane j = bit j). The
// same comparisons as one pixel's (a value is finite when |v| <= FLT_MAX,
// which NaN and infinity fail).
inline __attribute__((always_inline)) cv::v_int32x4 depth_change_x4(const float* now, const float* before,
                                                                    const DepthChangeThresholds& t,
                                                                    int& strong) {
  const cv::v_float32x4 n = cv::v_load(now), b = cv::v_load(before);
  const cv::v_float32x4 finite_max = cv::v_setall_f32(std::numeric_limits<float>::max());
  const cv::v_float32x4 fin_n = cv::v_abs(n) <= finite_max, fin_b = cv::v_abs(b) <= finite_max;
  const cv::v_float32x4 d = cv::v_select(fin_n & fin_b, cv::v_abs(n - b), cv::v_setzero_f32());
  strong = cv::v_signmask(d > cv::v_setall_f32(t.strong));
  return cv::v_reinterpret_as_s32((fin_n ^ fin_b) | (d > cv::v_setall_f32(t.weak)));
}

// Pixels [x, x + 16): four groups of four, their all-ones lanes packed
// (saturating, -1 stays -1) into 255 bytes of `w` in one store. Seeds are
// rare (the object's strong changes), so their bits are only walked when
// any is set.
void mark_depth_change_x16(const float* now, const float* before, int x, const DepthChangeThresholds& t,
                           std::uint8_t* w, int row_start, std::vector<int>& seeds) {
  int s0, s1, s2, s3;
  const cv::v_int16x8 a = cv::v_pack(depth_change_x4(now + x, before + x, t, s0),
                                     depth_change_x4(now + x + 4, before + x + 4, t, s1));
  const cv::v_int16x8 b = cv::v_pack(depth_change_x4(now + x + 8, before + x + 8, t, s2),
                                     depth_change_x4(now + x + 12, before + x + 12, t, s3));
  cv::v_store(w + x, cv::v_reinterpret_as_u8(cv::v_pack(a, b)));
  const int strong = s0 | (s1 << 4) | (s2 << 8) | (s3 << 12);
  if (strong != 0)
    for (int j = 0; j < 16; ++j)
      if ((strong >> j) & 1) seeds.push_back(row_start + x + j);
}

}  // namespace

void mark_depth_change_row(const float* now, const float* before, int cols, const DepthChangeThresholds& t,
                           std::uint8_t* w, int row_start, std::vector<int>& seeds) {
  int x = 0;
  for (; x + 16 <= cols; x += 16) mark_depth_change_x16(now, before, x, t, w, row_start, seeds);
  for (; x < cols; ++x) {
    const bool fin_n = std::isfinite(now[x]), fin_r = std::isfinite(before[x]);
    const float d = fin_n && fin_r ? std::abs(now[x] - before[x]) : 0.0f;
    w[x] = fin_n != fin_r || d > t.weak ? 255 : 0;
    if (d > t.strong) seeds.push_back(row_start + x);
  }
}

void grow_from_seeds(const cv::Mat& weak, std::vector<int>& seeds, cv::Mat& object,
                     std::vector<int>* marked) {
  CV_Assert(weak.type() == CV_8UC1 && weak.isContinuous() && object.type() == CV_8UC1 &&
            object.isContinuous() && object.size() == weak.size());
  const int cols = weak.cols, rows = weak.rows;
  const std::uint8_t* w = weak.ptr<std::uint8_t>(0);
  std::uint8_t* o = object.ptr<std::uint8_t>(0);
  for (const int i : seeds) o[i] = 255;
  if (marked != nullptr) marked->insert(marked->end(), seeds.begin(), seeds.end());
  // Depth-first: each pixel enters the stack once, when it joins the object.
  while (!seeds.empty()) {
    const int i = seeds.back();
    seeds.pop_back();
    const int y = i / cols, x = i - y * cols;
    const int y0 = y > 0 ? y - 1 : y, y1 = y + 1 < rows ? y + 1 : y;
    const int x0 = x > 0 ? x - 1 : x, x1 = x + 1 < cols ? x + 1 : x;
    for (int yy = y0; yy <= y1; ++yy)
      for (int xx = x0; xx <= x1; ++xx) {
        const int j = yy * cols + xx;
        if (w[j] && !o[j]) {
          o[j] = 255;
          seeds.push_back(j);
          if (marked != nullptr) marked->push_back(j);
        }
      }
  }
}

}  // namespace probeless::shadow
