// Disparity of a rectified pair with OpenCV's block matchers (BM, SGBM), at an
// optional reduced resolution, with the matcher's left-right check, speckle
// filtering and optional WLS densification (wls_filter.hpp). Output: full-resolution pixels.
#include "geometry/wls_filter.hpp"
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace probeless {

// Presets, chosen on the courtyard demo and a noisier synthetic scene (see
// docs/geometry.md): SGBM keeps its density on weak or noisy texture where BM
// drops to 0.4-0.7; 3-way SGBM at half resolution with 3x3 blocks is the
// fastest setting that still gives bad-2 < 3 %, density > 0.95 and normals < 3 deg.
DisparityConfig DisparityConfig::fast() {
  DisparityConfig c;
  c.method = Method::SGBM_3WAY;
  c.downscale = 2;
  c.block_size = 3;
  return c;
}

DisparityConfig DisparityConfig::balanced() {
  DisparityConfig c;
  c.method = Method::SGBM_3WAY;
  c.downscale = 1;
  c.block_size = 5;
  return c;
}

DisparityConfig DisparityConfig::accurate() {
  DisparityConfig c;
  c.method = Method::SGBM;
  c.downscale = 1;
  c.block_size = 5;
  return c;
}

namespace {

// The grey image: converted into `scratch` (3 channels) or the input itself
// (1 channel; never assigned to `scratch`, which later calls write into).
cv::Mat to_grey(const cv::Mat& img, const char* which, cv::Mat& scratch) {
  if (img.empty()) throw InputError("compute_disparity", 0, std::string(which) + " image is empty");
  if (img.depth() != CV_8U)
    throw InputError("compute_disparity", 0,
                     std::string(which) + " image must be 8-bit, got depth " + std::to_string(img.depth()));
  if (img.channels() == 1) return img;
  if (img.channels() != 3)
    throw InputError("compute_disparity", 0, std::string(which) + " image must have 1 or 3 channels");
  cv::cvtColor(img, scratch, cv::COLOR_RGB2GRAY);
  return scratch;
}

int odd_at_least(int v, int lo) {
  v = std::max(v, lo);
  return v % 2 == 0 ? v + 1 : v;
}

// The search range at the matching resolution, rounded up to the multiple of
// 16 that OpenCV requires.
int matching_range(const DisparityConfig& c) {
  return std::max(16, ((c.num_disparities / c.downscale + 15) / 16) * 16);
}

// Matcher for the matching resolution.
cv::Ptr<cv::StereoMatcher> make_matcher(const DisparityConfig& c) {
  const int num = matching_range(c);
  const int min_d = c.min_disparity / c.downscale;
  if (c.method == DisparityConfig::Method::BM) {
    auto bm = cv::StereoBM::create(num, odd_at_least(c.block_size, 5));
    bm->setMinDisparity(min_d);
    bm->setUniquenessRatio(c.uniqueness_ratio);
    bm->setTextureThreshold(c.texture_threshold);
    bm->setPreFilterCap(std::clamp(c.prefilter_cap, 1, 63));
    bm->setSpeckleWindowSize(c.speckle_window);
    bm->setSpeckleRange(c.speckle_range_px * 16);
    bm->setDisp12MaxDiff(c.lr_max_diff_px);
    return bm;
  }
  const int block = odd_at_least(c.block_size, 1);
  int mode = cv::StereoSGBM::MODE_SGBM;
  if (c.method == DisparityConfig::Method::SGBM_HH) mode = cv::StereoSGBM::MODE_HH;
  if (c.method == DisparityConfig::Method::SGBM_3WAY) mode = cv::StereoSGBM::MODE_SGBM_3WAY;
  return cv::StereoSGBM::create(min_d, num, block, c.p1 * block * block, c.p2 * block * block,
                                c.lr_max_diff_px, std::clamp(c.prefilter_cap, 1, 63), c.uniqueness_ratio,
                                c.speckle_window, c.speckle_range_px * 16, mode);
}

// What make_matcher's matcher depends on: equal keys give matchers that
// compute the same disparities.
using MatcherKey = std::array<int, 12>;
MatcherKey matcher_key(const DisparityConfig& c) {
  return {static_cast<int>(c.method),
          matching_range(c),
          c.min_disparity / c.downscale,
          c.block_size,
          c.uniqueness_ratio,
          c.texture_threshold,
          c.prefilter_cap,
          c.speckle_window,
          c.speckle_range_px,
          c.lr_max_diff_px,
          c.p1,
          c.p2};
}

// Per-thread buffers of compute_disparity, reused from call to call (same
// sizes every frame, so no fresh pages to fault in), and the matcher, kept
// while the settings stay (OpenCV's matchers keep their speckle filter's
// scratch between calls; the disparities do not depend on what a matcher
// computed before). None of these maps is ever handed to the caller.
struct DisparityScratch {
  cv::Mat left_grey, right_grey, left_small, right_small, left_padded, right_padded, fixed, disp;
  MatcherKey key{};
  cv::Ptr<cv::StereoMatcher> matcher;

  cv::StereoMatcher& matcher_for(const DisparityConfig& c) {
    if (!matcher || key != matcher_key(c)) {
      matcher = make_matcher(c);
      key = matcher_key(c);
    }
    return *matcher;
  }
};

// OpenCV fixed-point disparity (1/16 px) to float pixels, invalid -> NaN, into
// `out` (its buffer kept when it fits); returns out.
cv::Mat fixed_to_float(const cv::Mat& fixed16, int min_disparity, cv::Mat& out) {
  out.create(fixed16.size(), CV_32F);
  const short invalid_below = static_cast<short>((min_disparity - 1) * 16);
  for (int y = 0; y < fixed16.rows; ++y) {
    const short* s = fixed16.ptr<short>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < fixed16.cols; ++x) d[x] = s[x] <= invalid_below ? NAN : s[x] / 16.0f;
  }
  return out;
}

// OpenCV's matchers give no disparity in the leftmost min_disparity +
// num_disparities columns (their search would leave the right image). Padding
// both images on the left by that much lets every real pixel search; matches
// that point into the padding (x - d < 0: the point is outside the right view)
// are dropped afterwards.
// Into `out` (its buffer kept when it fits); returns out.
cv::Mat pad_left(const cv::Mat& img, int pad, cv::Mat& out) {
  cv::copyMakeBorder(img, out, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

void drop_out_of_view(cv::Mat& disp) {
  for (int y = 0; y < disp.rows; ++y) {
    float* d = disp.ptr<float>(y);
    for (int x = 0; x < disp.cols; ++x)
      if (d[x] > static_cast<float>(x)) d[x] = NAN;
  }
}

// The right view's disparity (positive, towards its own left image): the same
// matcher on the mirrored pair, the mirrored right image taking the left's
// role, padded like the left view's so that the right view's last columns
// (the mirrored image's first) are matched too.
cv::Mat right_view_disparity(cv::StereoMatcher& matcher, const cv::Mat& left, const cv::Mat& right, int min_d,
                             int pad) {
  cv::Mat left_m, right_m, left_mp, right_mp, fixed, disp;
  cv::flip(left, left_m, 1);
  cv::flip(right, right_m, 1);
  matcher.compute(pad > 0 ? pad_left(right_m, pad, right_mp) : right_m,
                  pad > 0 ? pad_left(left_m, pad, left_mp) : left_m, fixed);
  fixed_to_float(fixed, min_d, disp);
  if (pad > 0) disp = disp(cv::Rect(pad, 0, right.cols, right.rows)).clone();
  cv::flip(disp, disp, 1);
  return disp;
}

// Edge-aware densification of the left disparity, guided by the left image:
// confidence from the left-right check (1.5 matching px to zero confidence),
// none within a third of the matching window of a depth edge (a jump of more
// than one matching px), then FGS(c * d) / FGS(c). Pixels below
// wls_min_confidence become NaN.
void densify(cv::Mat& disp, cv::StereoMatcher& matcher, const cv::Mat& left, const cv::Mat& right, int min_d,
             int pad, const DisparityConfig& config) {
  cv::Mat conf = left_right_confidence(disp, right_view_disparity(matcher, left, right, min_d, pad), 1.5f);
  suppress_depth_edges(conf, disp, static_cast<int>(std::ceil(0.33 * odd_at_least(config.block_size, 1))),
                       1.0f);
  disp = wls_densify(disp, conf, left, WlsSmoothing{config.wls_lambda, config.wls_sigma_color});
  if (config.wls_min_confidence <= 0) return;
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x)
      if (conf.at<float>(y, x) < config.wls_min_confidence) disp.at<float>(y, x) = NAN;
}

// Back to full resolution (x scale): bilinear where the four source samples
// exist and agree within one matching pixel (smooth surfaces keep their
// sub-pixel slope, which normals need), nearest neighbour elsewhere (edges
// and NaN marks stay sharp). Values scale with the pixel size.
cv::Mat upsample_disparity(const cv::Mat& disp, cv::Size full, int scale) {
  cv::Mat out(full, CV_32F);
  const float s = static_cast<float>(scale);
  for (int y = 0; y < full.height; ++y) {
    const float ys = (static_cast<float>(y) + 0.5f) / s - 0.5f;
    const int y0 = std::clamp(static_cast<int>(std::floor(ys)), 0, disp.rows - 1);
    const int y1 = std::min(y0 + 1, disp.rows - 1);
    const float fy = std::clamp(ys - static_cast<float>(y0), 0.0f, 1.0f);
    const int yn = std::clamp(y / scale, 0, disp.rows - 1);
    const float *r0 = disp.ptr<float>(y0), *r1 = disp.ptr<float>(y1), *rn = disp.ptr<float>(yn);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < full.width; ++x) {
      const float xs = (static_cast<float>(x) + 0.5f) / s - 0.5f;
      const int x0 = std::clamp(static_cast<int>(std::floor(xs)), 0, disp.cols - 1);
      const int x1 = std::min(x0 + 1, disp.cols - 1);
      const float fx = std::clamp(xs - static_cast<float>(x0), 0.0f, 1.0f);
      const float a = r0[x0], b = r0[x1], c = r1[x0], d = r1[x1];
      const float lo = std::min(std::min(a, b), std::min(c, d)),
                  hi = std::max(std::max(a, b), std::max(c, d));
      float v;
      if (hi - lo <= 1.0f)  // false when any is NaN
        v = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
      else
        v = rn[std::min(x / scale, disp.cols - 1)];
      o[x] = v * s;
    }
  }
  return out;
}

// Fills NaN runs of at most max_gap pixels along a row whose two ends exist and
// agree within max_diff, linearly: speckle-filter holes and unmatched texture
// gaps inside a surface; runs at a depth edge (ends disagree) stay NaN.
void fill_row_gaps(cv::Mat& disp, int max_gap, float max_diff) {
  if (max_gap <= 0) return;
  for (int y = 0; y < disp.rows; ++y) {
    float* d = disp.ptr<float>(y);
    int last = -1;  // last valid column
    for (int x = 0; x < disp.cols; ++x) {
      if (!std::isfinite(d[x])) continue;
      const int gap = x - last - 1;
      if (last >= 0 && gap > 0 && gap <= max_gap && std::abs(d[x] - d[last]) <= max_diff)
        for (int i = 1; i <= gap; ++i)
          d[last + i] = d[last] + (d[x] - d[last]) * static_cast<float>(i) / static_cast<float>(gap + 1);
      last = x;
    }
  }
}

}  // namespace

cv::Mat compute_disparity(const cv::Mat& left_rgb, const cv::Mat& right_rgb, const DisparityConfig& config) {
  thread_local DisparityScratch scratch;
  const cv::Mat left = to_grey(left_rgb, "left", scratch.left_grey);
  const cv::Mat right = to_grey(right_rgb, "right", scratch.right_grey);
  if (left.size() != right.size())
    throw InputError("compute_disparity", 0, "left and right images differ in size");
  if (config.downscale < 1 || config.downscale > 8)
    throw InputError("compute_disparity", 0,
                     "downscale must be 1..8, got " + std::to_string(config.downscale));
  if (config.num_disparities < 1)
    throw InputError("compute_disparity", 0, "num_disparities must be positive");
  if (config.fill_gaps_px < 0) throw InputError("compute_disparity", 0, "fill_gaps_px must be >= 0");

  const int s = config.downscale;
  cv::Mat l = left, r = right;
  if (s > 1) {
    const cv::Size small(std::max(1, left.cols / s), std::max(1, left.rows / s));
    cv::resize(left, scratch.left_small, small, 0, 0, cv::INTER_AREA);
    cv::resize(right, scratch.right_small, small, 0, 0, cv::INTER_AREA);
    l = scratch.left_small;
    r = scratch.right_small;
  }

  cv::StereoMatcher& matcher = scratch.matcher_for(config);
  const int min_d = config.min_disparity / s;
  const int pad = config.pad_left ? std::max(0, matcher.getMinDisparity() + matcher.getNumDisparities()) : 0;
  const cv::Mat lp = pad > 0 ? pad_left(l, pad, scratch.left_padded) : l,
                rp = pad > 0 ? pad_left(r, pad, scratch.right_padded) : r;
  matcher.compute(lp, rp, scratch.fixed);
  cv::Mat disp = fixed_to_float(scratch.fixed, min_d, scratch.disp);
  if (config.wls) densify(disp, matcher, lp, rp, min_d, pad, config);
  // The real image's columns, edited in place (the scratch is this call's).
  if (pad > 0) {
    disp = disp(cv::Rect(pad, 0, l.cols, l.rows));
    drop_out_of_view(disp);
  }
  fill_row_gaps(disp, config.fill_gaps_px / s, 1.0f);

  if (s == 1) return disp.clone();  // the caller's own map
  return upsample_disparity(disp, left.size(), s);
}

}  // namespace probeless
