#include "pipeline/static_depth.hpp"

#include <cmath>
#include <cstdint>

namespace probeless {

void StaticDepthModel::reset() {
  static_.release();
  farther_.release();
  closer_since_.release();
  start_.reset();
}

const cv::Mat& StaticDepthModel::update(const cv::Mat& depth, TimePoint t) {
  CV_Assert(depth.type() == CV_32FC1);
  if (static_.size() != depth.size()) {
    static_ = depth.clone();
    farther_ = cv::Mat::zeros(depth.size(), CV_16UC1);
    closer_since_ = cv::Mat(depth.size(), CV_64FC1, cv::Scalar(NAN));
    start_ = t;
    return static_;
  }
  const double now = seconds_between(*start_, t);
  for (int y = 0; y < depth.rows; ++y) {
    const float* cur = depth.ptr<float>(y);
    float* st = static_.ptr<float>(y);
    auto* far = farther_.ptr<std::uint16_t>(y);
    double* since = closer_since_.ptr<double>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const float c = cur[x];
      if (!std::isfinite(c)) continue;  // no measurement: keep what we know
      if (!std::isfinite(st[x])) {
        st[x] = c;
        continue;
      }
      const float tol = config_.tolerance_rel * st[x];
      if (std::abs(c - st[x]) <= tol) {
        st[x] += config_.follow_rate * (c - st[x]);
        far[x] = 0;
        since[x] = NAN;
      } else if (c > st[x]) {
        since[x] = NAN;
        if (++far[x] >= config_.reveal_frames) {
          st[x] = c;
          far[x] = 0;
        }
      } else {
        far[x] = 0;
        if (std::isnan(since[x]))
          since[x] = now;
        else if (now - since[x] >= config_.settle_s) {
          st[x] = c;
          since[x] = NAN;
        }
      }
    }
  }
  return static_;
}

}  // namespace probeless
