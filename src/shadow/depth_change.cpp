#include "depth_change.hpp"

#include <cmath>

namespace probeless::shadow {

void mark_depth_change_row(const float* now, const float* before, int cols, const DepthChangeThresholds& t,
                           std::uint8_t* w, int row_start, std::vector<int>& seeds) {
  for (int x = 0; x < cols; ++x) {
    const bool fin_n = std::isfinite(now[x]), fin_r = std::isfinite(before[x]);
    const float d = fin_n && fin_r ? std::abs(now[x] - before[x]) : 0.0f;
    w[x] = fin_n != fin_r || d > t.weak ? 255 : 0;
    if (d > t.strong) seeds.push_back(row_start + x);
  }
}

void grow_from_seeds(const cv::Mat& weak, std::vector<int>& seeds, cv::Mat& object) {
  CV_Assert(weak.type() == CV_8UC1 && weak.isContinuous() && object.type() == CV_8UC1 &&
            object.isContinuous() && object.size() == weak.size());
  const int cols = weak.cols, rows = weak.rows;
  const std::uint8_t* w = weak.ptr<std::uint8_t>(0);
  std::uint8_t* o = object.ptr<std::uint8_t>(0);
  for (const int i : seeds) o[i] = 255;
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
        }
      }
  }
}

}  // namespace probeless::shadow
