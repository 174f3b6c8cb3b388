// Accuracy of the geometry against truth-v1 maps, and the truth decoders.
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace probeless {

namespace {
void require(bool ok, const char* where, const char* what) {
  if (!ok) throw InputError(where, 0, what);
}
}  // namespace

DisparityScore disparity_bad_pct_and_density(const cv::Mat& est, const cv::Mat& truth_depth_m, double fx,
                                             double baseline_m, double threshold_px) {
  require(est.type() == CV_32FC1 && truth_depth_m.type() == CV_32FC1 && est.size() == truth_depth_m.size(),
          "disparity_bad_pct_and_density", "estimate and truth depth must be CV_32FC1 of one size");
  const double fb = fx * baseline_m;
  std::size_t truth = 0, with_est = 0, bad = 0;
  for (int y = 0; y < est.rows; ++y)
    for (int x = 0; x < est.cols; ++x) {
      const float z = truth_depth_m.at<float>(y, x);
      if (!(std::isfinite(z) && z > 0)) continue;
      ++truth;
      const float d = est.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      ++with_est;
      if (std::abs(d - fb / z) > threshold_px) ++bad;
    }
  DisparityScore s;
  s.truth_pixels = truth;
  if (truth > 0) s.density = static_cast<double>(with_est) / static_cast<double>(truth);
  if (with_est > 0) s.bad_pct = 100.0 * static_cast<double>(bad) / static_cast<double>(with_est);
  return s;
}

double normal_median_error_deg(const cv::Mat& est, const cv::Mat& truth) {
  require(est.type() == CV_32FC3 && truth.type() == CV_32FC3 && est.size() == truth.size(),
          "normal_median_error_deg", "estimate and truth normals must be CV_32FC3 of one size");
  std::vector<float> err;
  err.reserve(est.total());
  for (int y = 0; y < est.rows; ++y)
    for (int x = 0; x < est.cols; ++x) {
      const cv::Vec3f a = est.at<cv::Vec3f>(y, x), b = truth.at<cv::Vec3f>(y, x);
      const double na = cv::norm(a), nb = cv::norm(b);
      if (!(std::isfinite(na) && std::isfinite(nb) && na > 0 && nb > 0)) continue;
      const double c = std::clamp(a.dot(b) / (na * nb), -1.0, 1.0);
      err.push_back(static_cast<float>(std::acos(c) * 180.0 / std::numbers::pi));
    }
  if (err.empty()) return NAN;
  auto mid = err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2);
  std::nth_element(err.begin(), mid, err.end());
  return *mid;
}

double vsky_mae(const cv::Mat& est, const cv::Mat& truth, const cv::Mat& mask) {
  require(est.type() == CV_32FC1 && truth.type() == CV_32FC1 && est.size() == truth.size(), "vsky_mae",
          "estimate and truth must be CV_32FC1 of one size");
  require(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == est.size()), "vsky_mae",
          "mask must be CV_8UC1 of the maps' size");
  double sum = 0;
  std::size_t n = 0;
  for (int y = 0; y < est.rows; ++y)
    for (int x = 0; x < est.cols; ++x) {
      if (!mask.empty() && mask.at<uchar>(y, x) == 0) continue;
      const float a = est.at<float>(y, x), b = truth.at<float>(y, x);
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      sum += std::abs(a - b);
      ++n;
    }
  return n > 0 ? sum / static_cast<double>(n) : NAN;
}

cv::Mat decode_truth_depth_mm(const cv::Mat& mm) {
  require(mm.type() == CV_16UC1, "decode_truth_depth_mm",
          "truth depth must be a 16-bit single-channel image");
  cv::Mat out(mm.size(), CV_32F);
  for (int y = 0; y < mm.rows; ++y)
    for (int x = 0; x < mm.cols; ++x) {
      const auto v = mm.at<std::uint16_t>(y, x);
      out.at<float>(y, x) = v == 0 ? NAN : static_cast<float>(v) / 1000.0f;
    }
  return out;
}

cv::Mat decode_truth_normal(const cv::Mat& bgr) {
  require(bgr.type() == CV_16UC3, "decode_truth_normal", "truth normal must be a 16-bit 3-channel image");
  cv::Mat out(bgr.size(), CV_32FC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec<std::uint16_t, 3> v = bgr.at<cv::Vec<std::uint16_t, 3>>(y, x);
      if (v[0] == 0 && v[1] == 0 && v[2] == 0) {
        out.at<cv::Vec3f>(y, x) = cv::Vec3f(NAN, NAN, NAN);
        continue;
      }
      // read_png gives BGR: channel 2 is the file's first channel (E).
      cv::Vec3f n(v[2] / 65535.0f * 2 - 1, v[1] / 65535.0f * 2 - 1, v[0] / 65535.0f * 2 - 1);
      const float len = static_cast<float>(cv::norm(n));
      out.at<cv::Vec3f>(y, x) = len > 0 ? n / len : cv::Vec3f(NAN, NAN, NAN);
    }
  return out;
}

cv::Mat decode_truth_vsky(const cv::Mat& u16) {
  require(u16.type() == CV_16UC1, "decode_truth_vsky", "truth vsky must be a 16-bit single-channel image");
  cv::Mat out;
  u16.convertTo(out, CV_32F, 1.0 / 65535.0);
  return out;
}

}  // namespace probeless
