#include "geometry/wls_filter.hpp"

#include "probeless/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace probeless {
namespace {

// Neighbour weights exp(-|dI| / sigma) for every 8-bit intensity step.
std::array<double, 256> weight_table(double sigma_color) {
  std::array<double, 256> w{};
  for (int i = 0; i < 256; ++i) w[static_cast<std::size_t>(i)] = std::exp(-i / std::max(sigma_color, 1e-6));
  return w;
}

// Minimises sum (u_i - f_i)^2 + lambda * sum w_i (u_{i+1} - u_i)^2 along one
// line of n samples with C interleaved channels, in place (Thomas algorithm:
// the system is tridiagonal and diagonally dominant, so no pivoting).
// `w[i]` joins samples i and i+1; `scratch` holds n modified super-diagonals.
template <int C>
void solve_line(float* f, const double* w, int n, double lambda, std::vector<double>& scratch) {
  scratch.resize(static_cast<std::size_t>(n));
  double prev_c = 0.0;             // modified super-diagonal of the previous row
  std::array<double, C> prev_f{};  // modified right-hand side of the previous row
  for (int i = 0; i < n; ++i) {
    const double left = i > 0 ? lambda * w[i - 1] : 0.0, right = i + 1 < n ? lambda * w[i] : 0.0;
    // Pivot after eliminating the sub-diagonal (-left); prev_c <= 0, so m >= 1.
    const double m = 1.0 + left + right + left * prev_c;
    prev_c = -right / m;
    scratch[static_cast<std::size_t>(i)] = prev_c;
    for (int k = 0; k < C; ++k) {
      prev_f[k] = (f[i * C + k] + left * prev_f[k]) / m;
      f[i * C + k] = static_cast<float>(prev_f[k]);
    }
  }
  for (int i = n - 2; i >= 0; --i)
    for (int k = 0; k < C; ++k)
      f[i * C + k] =
          static_cast<float>(f[i * C + k] - scratch[static_cast<std::size_t>(i)] * f[(i + 1) * C + k]);
}

// One 1-D pass along every row of `planes`, weights from the same rows of `guide`.
template <int C>
void smooth_rows(const cv::Mat& guide, cv::Mat& planes, double lambda, const std::array<double, 256>& table) {
  std::vector<double> w(static_cast<std::size_t>(std::max(guide.cols - 1, 0))), scratch;
  for (int y = 0; y < guide.rows; ++y) {
    const std::uint8_t* g = guide.ptr<std::uint8_t>(y);
    for (int x = 0; x + 1 < guide.cols; ++x)
      w[static_cast<std::size_t>(x)] = table[static_cast<std::size_t>(std::abs(g[x + 1] - g[x]))];
    solve_line<C>(planes.ptr<float>(y), w.data(), guide.cols, lambda, scratch);
  }
}

template <int C>
void smooth(const cv::Mat& guide, cv::Mat& planes, const WlsSmoothing& s) {
  const std::array<double, 256> table = weight_table(s.sigma_color);
  cv::Mat guide_t, planes_t;
  cv::transpose(guide, guide_t);
  // Min et al.'s schedule: lambda_t = 1.5 * 4^(T-t) / (4^T - 1) * lambda, so
  // that the sweeps together smooth about as much as one 2-D solve with
  // lambda, while later, weaker sweeps remove the streaks of earlier ones.
  const int T = std::max(1, s.iterations);
  const double denominator = std::pow(4.0, T) - 1.0;
  for (int t = 1; t <= T; ++t) {
    const double lambda_t = 1.5 * std::pow(4.0, T - t) / denominator * s.lambda;
    smooth_rows<C>(guide, planes, lambda_t, table);
    cv::transpose(planes, planes_t);
    smooth_rows<C>(guide_t, planes_t, lambda_t, table);
    cv::transpose(planes_t, planes);
  }
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("wls_densify", 0, what);
}

}  // namespace

cv::Mat left_right_confidence(const cv::Mat& left, const cv::Mat& right, float tolerance_px) {
  require(left.type() == CV_32FC1 && right.type() == CV_32FC1 && left.size() == right.size(),
          "left and right disparities must be CV_32FC1 of one size");
  cv::Mat conf(left.size(), CV_32FC1, cv::Scalar(0));
  for (int y = 0; y < left.rows; ++y) {
    const float *l = left.ptr<float>(y), *r = right.ptr<float>(y);
    float* c = conf.ptr<float>(y);
    for (int x = 0; x < left.cols; ++x) {
      if (!std::isfinite(l[x])) continue;
      const long xr = std::lround(static_cast<double>(x) - l[x]);
      if (xr < 0 || xr >= left.cols || !std::isfinite(r[xr])) continue;
      const float disagreement = std::abs(l[x] - r[xr]);
      c[x] = 255.0f * std::clamp(1.0f - disagreement / std::max(tolerance_px, 1e-6f), 0.0f, 1.0f);
    }
  }
  return conf;
}

void suppress_depth_edges(cv::Mat& confidence, const cv::Mat& disparity, int radius, float jump_px) {
  require(
      confidence.type() == CV_32FC1 && disparity.type() == CV_32FC1 && confidence.size() == disparity.size(),
      "confidence and disparity must be CV_32FC1 of one size");
  if (radius <= 0 || disparity.empty()) return;
  cv::Mat edge(disparity.size(), CV_8UC1, cv::Scalar(0));
  auto jump = [&](float a, float b) {
    return std::isfinite(a) && std::isfinite(b) && std::abs(a - b) > jump_px;
  };
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    const float* below = y + 1 < disparity.rows ? disparity.ptr<float>(y + 1) : nullptr;
    std::uint8_t *e = edge.ptr<std::uint8_t>(y), *e_below = below ? edge.ptr<std::uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < disparity.cols; ++x) {
      if (x + 1 < disparity.cols && jump(d[x], d[x + 1])) e[x] = e[x + 1] = 255;
      if (below && jump(d[x], below[x])) e[x] = e_below[x] = 255;
    }
  }
  cv::dilate(edge, edge, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1)));
  confidence.setTo(0.0f, edge);
}

void fast_global_smooth(const cv::Mat& guide, cv::Mat& planes, const WlsSmoothing& smoothing) {
  require(guide.type() == CV_8UC1, "the guide must be an 8-bit grey image");
  require(planes.size() == guide.size() && (planes.type() == CV_32FC1 || planes.type() == CV_32FC2),
          "the smoothed planes must be CV_32FC1 or CV_32FC2 of the guide's size");
  if (guide.empty()) return;
  if (planes.channels() == 1)
    smooth<1>(guide, planes, smoothing);
  else
    smooth<2>(guide, planes, smoothing);
}

cv::Mat wls_densify(const cv::Mat& disparity, const cv::Mat& confidence, const cv::Mat& guide,
                    const WlsSmoothing& smoothing) {
  require(!disparity.empty(), "the disparity is empty");
  require(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1,
          "disparity and confidence must be CV_32FC1");
  require(confidence.size() == disparity.size() && guide.size() == disparity.size(),
          "disparity, confidence and guide differ in size");
  // Channel 0: c * d, channel 1: c, smoothed by one shared solve per line.
  cv::Mat planes(disparity.size(), CV_32FC2);
  for (int y = 0; y < disparity.rows; ++y) {
    const float *d = disparity.ptr<float>(y), *c = confidence.ptr<float>(y);
    auto* p = planes.ptr<cv::Vec2f>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      const float weight =
          std::isfinite(d[x]) && std::isfinite(c[x]) ? std::clamp(c[x] / 255.0f, 0.0f, 1.0f) : 0.0f;
      p[x] = {weight > 0 ? weight * d[x] : 0.0f, weight};
    }
  }
  fast_global_smooth(guide, planes, smoothing);
  cv::Mat out(disparity.size(), CV_32FC1);
  // Below this smoothed confidence the ratio is rounding noise: no confident
  // pixel reaches here through the guide's edges.
  constexpr float kNoSupport = 1e-5f;
  for (int y = 0; y < out.rows; ++y) {
    const auto* p = planes.ptr<cv::Vec2f>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) o[x] = p[x][1] > kNoSupport ? p[x][0] / p[x][1] : NAN;
  }
  return out;
}

}  // namespace probeless
