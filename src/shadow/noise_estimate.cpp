#include "noise_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace probeless::shadow {

namespace {

constexpr float kMadToSigma = 1.4826f;  // sigma of a Gaussian = 1.4826 * MAD
constexpr int kNoiseBins = 16;          // bins over sqrt(I / 3) for sigma(I)
constexpr int kMinBinSamples = 20;

float sum3(const cv::Vec3f& v) { return v[0] + v[1] + v[2]; }

}  // namespace

double half_normal_quantile(double q) {
  // Solve erf(z / sqrt 2) = q by bisection: P(|x| <= z) = q for x ~ N(0, 1).
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid / std::numbers::sqrt2) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

// Robust sigma of values around their median (reorders values).
float mad_sigma(std::vector<float>& values) {
  if (values.empty()) return std::numeric_limits<float>::quiet_NaN();
  const float med = median_inplace(values);
  for (float& x : values) x = std::abs(x - med);
  return kMadToSigma * median_inplace(values);
}

float disparity_threshold(const cv::Mat& disp_now, const cv::Mat& disp_ref, const NoiseConfig& config,
                          std::vector<float>& values) {
  values.clear();
  const int step = config.subsample_step;
  for (int y = step / 2; y < disp_now.rows; y += step) {
    const float* dn = disp_now.ptr<float>(y);
    const float* dr = disp_ref.ptr<float>(y);
    for (int x = step / 2; x < disp_now.cols; x += step)
      if (std::isfinite(dn[x]) && std::isfinite(dr[x])) values.push_back(std::abs(dn[x] - dr[x]));
  }
  // Stereo disparity differences are quantised (1/16 px for SGBM) and heavy
  // tailed: their median magnitude is often one quantum while 10 % of a static
  // surface moves by 3-5 quanta. Sigma comes from a high quantile of |dd|
  // (quantile / its Gaussian value), which sees the tail, yet ignores the moving
  // object as long as it covers less than 1 - quantile of the samples.
  float sigma = 0.0f;
  if (!values.empty()) {
    const auto at =
        static_cast<std::size_t>(config.disparity_noise_quantile * static_cast<double>(values.size() - 1));
    sigma =
        static_cast<float>(kth_smallest(values, at) / half_normal_quantile(config.disparity_noise_quantile));
  }
  return std::max(static_cast<float>(config.disparity_k_sigma) * sigma,
                  static_cast<float>(config.min_disparity_change_px));
}

void collect_samples(const cv::Mat& rgb_now, const cv::Mat& flags_now, const cv::Mat& disp_now,
                     const cv::Mat& rgb_ref, const cv::Mat& flags_ref, const cv::Mat& disp_ref, int step,
                     float disp_threshold, std::vector<NoiseScratch::Sample>& samples) {
  samples.clear();
  for (int y = step / 2; y < rgb_now.rows; y += step) {
    const auto* cn = rgb_now.ptr<cv::Vec3f>(y);
    const auto* cr = rgb_ref.ptr<cv::Vec3f>(y);
    const auto* fn = flags_now.ptr<std::uint8_t>(y);
    const auto* fr = flags_ref.ptr<std::uint8_t>(y);
    const float* dn = disp_now.ptr<float>(y);
    const float* dr = disp_ref.ptr<float>(y);
    for (int x = step / 2; x < rgb_now.cols; x += step) {
      if (fn[x] | fr[x]) continue;
      if (!(std::abs(dn[x] - dr[x]) <= disp_threshold)) continue;  // also rejects NaN
      const cv::Vec3f& a = cn[x];
      const cv::Vec3f& b = cr[x];
      if (!(a[0] > 0 && a[1] > 0 && a[2] > 0 && b[0] > 0 && b[1] > 0 && b[2] > 0)) continue;
      if (!(std::isfinite(sum3(a)) && std::isfinite(sum3(b)))) continue;
      samples.push_back({a, b});
    }
  }
}

// Per-channel median of now/ref over the samples marked inlier.
cv::Vec3f median_gain(const std::vector<NoiseScratch::Sample>& samples,
                      const std::vector<unsigned char>& inlier, std::vector<float>& values) {
  cv::Vec3f gain(1, 1, 1);
  for (int c = 0; c < 3; ++c) {
    values.clear();
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (inlier[i]) values.push_back(samples[i].now[c] / samples[i].ref[c]);
    if (!values.empty()) gain[c] = median_inplace(values);
  }
  return gain;
}

float lit_sum(const NoiseScratch::Sample& s, const cv::Vec3f& gain) {
  return s.ref[0] * gain[0] + s.ref[1] * gain[1] + s.ref[2] * gain[2];
}

// The gain is a median of ratios; pixels that really changed (shadows, the
// moving object's colour) are then excluded by their intensity residual and
// the median recomputed over the rest.
// Marks the samples whose intensity residual under `gain` is within 3 sigma.
void mark_inliers(NoiseScratch& scratch, const cv::Vec3f& gain) {
  auto& e = scratch.values2;
  e.clear();
  for (const auto& s : scratch.samples) e.push_back(sum3(s.now) / lit_sum(s, gain) - 1.0f);
  std::vector<float>& tmp = scratch.values;
  tmp = e;
  const float centre = median_inplace(tmp);
  for (float& x : tmp) x = std::abs(x - centre);
  const float limit = 3.0f * kMadToSigma * median_inplace(tmp) + 1e-6f;
  scratch.inlier.resize(scratch.samples.size());
  for (std::size_t i = 0; i < scratch.samples.size(); ++i)
    scratch.inlier[i] = std::abs(e[i] - centre) <= limit;
}

cv::Vec3f estimate_gain(NoiseScratch& scratch) {
  scratch.inlier.assign(scratch.samples.size(), 1);
  cv::Vec3f gain = median_gain(scratch.samples, scratch.inlier, scratch.values);
  for (int iteration = 0; iteration < 2; ++iteration) {
    mark_inliers(scratch, gain);
    gain = median_gain(scratch.samples, scratch.inlier, scratch.values);
  }
  return gain;
}

int bin_of(float intensity_sum) {
  const float u = std::sqrt(std::max(intensity_sum, 0.0f) / 3.0f);
  return std::min(static_cast<int>(u * kNoiseBins), kNoiseBins - 1);
}

// Tabulates per-bin values over the LUT grid, interpolating linearly between
// populated bins (centres at (b + 0.5) / kNoiseBins in sqrt(I/3)) and holding
// the end values beyond them. Returns false when no bin is populated.
bool bins_to_lut(const std::array<float, kNoiseBins>& value, const std::array<bool, kNoiseBins>& valid,
                 std::array<float, NoiseEstimate::kLutSize>& lut) {
  bool any = false;
  for (bool v : valid) any = any || v;
  if (!any) return false;
  for (int i = 0; i < NoiseEstimate::kLutSize; ++i) {
    const float pos = static_cast<float>(i) / (NoiseEstimate::kLutSize - 1) * kNoiseBins - 0.5f;
    int lo = -1, hi = -1;
    for (int b = 0; b < kNoiseBins; ++b) {
      if (!valid[b]) continue;
      if (b <= pos) lo = b;
      if (b >= pos && hi < 0) hi = b;
    }
    if (lo < 0) {
      lut[i] = value[hi];
    } else if (hi < 0 || hi == lo) {
      lut[i] = value[lo];
    } else {
      const float w = (pos - lo) / static_cast<float>(hi - lo);
      lut[i] = (1 - w) * value[lo] + w * value[hi];
    }
  }
  return true;
}

// sigma(I): robust sigma of I_now - I_lit per bin of sqrt(I_lit / 3).
void fit_intensity_noise(NoiseScratch& scratch, NoiseEstimate& out) {
  static_assert(std::tuple_size_v<decltype(scratch.per_bin)> == kNoiseBins);
  for (auto& v : scratch.per_bin) v.clear();
  for (const auto& s : scratch.samples) {
    const float lit = lit_sum(s, out.gain);
    scratch.per_bin[static_cast<std::size_t>(bin_of(lit))].push_back(sum3(s.now) - lit);
  }
  std::array<float, kNoiseBins> sigma{};
  std::array<bool, kNoiseBins> valid{};
  for (int b = 0; b < kNoiseBins; ++b) {
    auto& v = scratch.per_bin[static_cast<std::size_t>(b)];
    if (static_cast<int>(v.size()) >= kMinBinSamples) {
      sigma[b] = mad_sigma(v);
      valid[b] = true;
    }
  }
  const bool fitted = bins_to_lut(sigma, valid, out.sigma_lut);
  for (int i = 0; i < NoiseEstimate::kLutSize; ++i) {
    const float u = static_cast<float>(i) / (NoiseEstimate::kLutSize - 1);
    const float intensity = std::max(3.0f * u * u, 1e-4f);
    float s = fitted ? out.sigma_lut[i] : 0.01f * intensity + 1e-4f;  // no data: a generic 1 % model
    // Floor: float rounding, so noise-free data does not give a zero threshold.
    s = std::max(s, 1e-4f * intensity + 1e-6f);
    out.sigma_lut[i] = s;
    out.rel_var_lut[i] = (s / intensity) * (s / intensity);
  }
}

// Log-chromaticity change of static, unchanged pixels (the gain inliers).
void fit_chroma_noise(NoiseScratch& scratch, NoiseEstimate& out) {
  for (auto& v : scratch.per_bin) v.clear();
  auto& all = scratch.values;
  all.clear();
  for (std::size_t i = 0; i < scratch.samples.size(); ++i) {
    if (!scratch.inlier[i]) continue;
    const auto& s = scratch.samples[i];
    const cv::Vec3f lit(s.ref[0] * out.gain[0], s.ref[1] * out.gain[1], s.ref[2] * out.gain[2]);
    const float log_g = std::log(s.now[1] / lit[1]);
    const float a = std::abs(std::log(s.now[0] / lit[0]) - log_g);
    const float c = std::abs(std::log(s.now[2] / lit[2]) - log_g);
    auto& v = scratch.per_bin[static_cast<std::size_t>(bin_of(sum3(lit)))];
    v.push_back(a);
    v.push_back(c);
    all.push_back(a);
    all.push_back(c);
  }
  // Static shifts are centred on zero: the median magnitude is the MAD.
  out.chroma_sigma = all.empty() ? 0.0f : kMadToSigma * median_inplace(all);
  std::array<float, kNoiseBins> var{};
  std::array<bool, kNoiseBins> valid{};
  for (int b = 0; b < kNoiseBins; ++b) {
    auto& v = scratch.per_bin[static_cast<std::size_t>(b)];
    if (static_cast<int>(v.size()) >= 2 * kMinBinSamples) {
      const float sigma = kMadToSigma * median_inplace(v);
      var[b] = sigma * sigma;
      valid[b] = true;
    }
  }
  if (!bins_to_lut(var, valid, out.chroma_var_lut))
    out.chroma_var_lut.fill(out.chroma_sigma * out.chroma_sigma);
  all.clear();
  for (const auto& s : scratch.samples) all.push_back(std::sqrt(out.rel_var(lit_sum(s, out.gain))));
  out.intensity_noise_rel = all.empty() ? 0.0f : median_inplace(all);
}

}  // namespace

NoiseEstimate estimate_noise(const cv::Mat& rgb_now, const cv::Mat& flags_now, const cv::Mat& disp_now,
                             const cv::Mat& rgb_ref, const cv::Mat& flags_ref, const cv::Mat& disp_ref,
                             const NoiseConfig& config, NoiseScratch& scratch,
                             std::optional<float> known_gain) {
  NoiseEstimate out;
  out.disparity_threshold_px = disparity_threshold(disp_now, disp_ref, config, scratch.values);
  collect_samples(rgb_now, flags_now, disp_now, rgb_ref, flags_ref, disp_ref, config.subsample_step,
                  out.disparity_threshold_px, scratch.samples);
  out.gain_samples = static_cast<int>(scratch.samples.size());
  if (known_gain && out.gain_samples >= config.min_samples) {
    out.gain = cv::Vec3f(*known_gain, *known_gain, *known_gain);
    mark_inliers(scratch, out.gain);
  } else if (known_gain) {
    out.gain = cv::Vec3f(*known_gain, *known_gain, *known_gain);
    scratch.inlier.assign(scratch.samples.size(), 1);
  } else if (out.gain_samples >= config.min_samples) {
    out.gain = estimate_gain(scratch);
  } else {
    scratch.inlier.assign(scratch.samples.size(), 1);
  }
  fit_intensity_noise(scratch, out);
  fit_chroma_noise(scratch, out);
  return out;
}

}  // namespace probeless::shadow
