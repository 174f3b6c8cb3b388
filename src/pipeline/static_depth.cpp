#include "pipeline/static_depth.hpp"

#include "probeless/geometry.hpp"

#include <cmath>
#include <cstdint>

namespace probeless {

void StaticDepthModel::reset() {
  static_.release();
  disparity_.release();
  farther_.release();
  closer_since_.release();
  start_.reset();
}

void StaticDepthModel::start(const cv::Mat& depth, TimePoint t) {
  static_ = depth.clone();
  farther_ = cv::Mat::zeros(depth.size(), CV_16UC1);
  closer_since_ = cv::Mat(depth.size(), CV_64FC1, cv::Scalar(NAN));
  start_ = t;
  disparity_.release();
  if (fb_ <= 0) return;
  disparity_.create(depth.size(), CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = static_.ptr<float>(y);
    float* d = disparity_.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) d[x] = disparity_at(fb_, z[x]);  // disparity_from_depth's value
  }
}

// One pixel with a known static depth `st` and a measurement c (the rule in
// static_depth.hpp).
void StaticDepthModel::follow(float c, float& st, std::uint16_t& far, double& since, double now) const {
  const float tol = config_.tolerance_rel * st;
  if (std::abs(c - st) <= tol) {
    st += config_.follow_rate * (c - st);
    far = 0;
    since = NAN;
  } else if (c > st) {
    since = NAN;
    if (++far >= config_.reveal_frames) {
      st = c;
      far = 0;
    }
  } else {
    far = 0;
    if (std::isnan(since))
      since = now;
    else if (now - since >= config_.settle_s) {
      st = c;
      since = NAN;
    }
  }
}

const cv::Mat& StaticDepthModel::update(const cv::Mat& depth, TimePoint t) {
  CV_Assert(depth.type() == CV_32FC1);
  if (static_.size() != depth.size()) {
    start(depth, t);
    return static_;
  }
  const bool track = !disparity_.empty();
  const double now = seconds_between(*start_, t);
  for (int y = 0; y < depth.rows; ++y) {
    const float* cur = depth.ptr<float>(y);
    float* st = static_.ptr<float>(y);
    auto* far = farther_.ptr<std::uint16_t>(y);
    double* since = closer_since_.ptr<double>(y);
    float* disp = track ? disparity_.ptr<float>(y) : nullptr;
    for (int x = 0; x < depth.cols; ++x) {
      const float c = cur[x];
      if (!std::isfinite(c)) continue;  // no measurement: keep what we know
      if (!std::isfinite(st[x]))
        st[x] = c;
      else
        follow(c, st[x], far[x], since[x], now);
    }
    // The running mean moves nearly every pixel every frame, so the row's
    // disparity is redone whole while the row is in cache: a pass without
    // branches per pixel, into the model's own buffer (no new map a frame).
    if (disp != nullptr)
      for (int x = 0; x < depth.cols; ++x) disp[x] = disparity_at(fb_, st[x]);
  }
  return static_;
}

}  // namespace probeless
