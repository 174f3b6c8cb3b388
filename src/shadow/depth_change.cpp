#include "depth_change.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace probeless::shadow {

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

void depth_change_object(const cv::Mat& before, const cv::Mat& now, const DepthChangeThresholds& t,
                         DepthChangeScratch& scratch, cv::Mat& object) {
  const cv::Size size = now.size();
  cv::Mat& weak = t.hysteresis ? scratch.weak : object;  // without hysteresis, weak is the object
  weak.create(size, CV_8UC1);
  std::vector<int>& seeds = scratch.stack;
  seeds.clear();
  const float strong = std::max(t.weak, t.strong);  // every seed is a weak change too
  for (int y = 0; y < size.height; ++y) {
    const float* dn = now.ptr<float>(y);
    const float* dr = before.ptr<float>(y);
    auto* w = weak.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      const bool fin_n = std::isfinite(dn[x]), fin_r = std::isfinite(dr[x]);
      const float d = fin_n && fin_r ? std::abs(dn[x] - dr[x]) : 0.0f;
      w[x] = fin_n != fin_r || d > t.weak ? 255 : 0;
      if (d > strong) seeds.push_back(y * size.width + x);
    }
  }
  if (!t.hysteresis) return;
  object.create(size, CV_8UC1);
  object.setTo(0);
  grow_from_seeds(weak, seeds, object);
}

}  // namespace probeless::shadow
