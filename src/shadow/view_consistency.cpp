#include "view_consistency.hpp"

#include "probeless/error.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::shadow {

void RightView::configure(const cv::Mat& right, const CameraResponse& response) {
  const int depth = right.depth();
  if (right.channels() != 3 || (depth != CV_8U && depth != CV_16U && depth != CV_32F))
    throw InputError("shadow detector", 0, "right image must be CV_8UC3, CV_16UC3 or CV_32FC3");
  if (depth == depth_ && response.kind == response_.kind && response.gamma == response_.gamma) return;
  depth_ = depth;
  response_ = response;
  table_.clear();
  if (depth == CV_32F) return;
  const int levels = depth == CV_8U ? 256 : 65536;
  table_.resize(static_cast<std::size_t>(levels));
  for (int i = 0; i < levels; ++i)
    table_[static_cast<std::size_t>(i)] =
        static_cast<float>(linearise_value(i / double(levels - 1), response));
}

cv::Vec3f RightView::linear_at(const cv::Mat& right, int x, int y) const {
  if (depth_ == CV_32F) return right.at<cv::Vec3f>(y, x);
  if (depth_ == CV_8U) {
    const cv::Vec3b& v = right.at<cv::Vec3b>(y, x);
    return {table_[v[0]], table_[v[1]], table_[v[2]]};
  }
  const cv::Vec3w& v = right.at<cv::Vec3w>(y, x);
  return {table_[v[0]], table_[v[1]], table_[v[2]]};
}

bool views_disagree(const ViewPair& v, float variance, float k_sigma) {
  if (!(v.left_now > 0 && v.left_lit > 0 && v.right_now > 0 && v.right_lit > 0)) return false;
  const float ratio = (v.left_now * v.right_lit) / (v.left_lit * v.right_now);
  const float limit = k_sigma * k_sigma * variance;
  // |log r| <= |r - 1| / min(r, 1) for r > 0: a ratio that bound puts within
  // the noise, by a margin far beyond float rounding, agrees without the
  // logarithm (most candidates' views agree, and this runs for up to three
  // right pixels each). Not finite: the logarithm decides.
  const float bound = std::abs(ratio - 1.0f) / std::min(ratio, 1.0f);
  if (bound * bound <= 0.999f * limit) return false;
  const float diff = std::log(ratio);
  return diff * diff > limit;
}

}  // namespace probeless::shadow
