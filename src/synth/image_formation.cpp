#include "synth/image_formation.hpp"

#include "probeless/response.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace probeless::synth {

std::vector<double> per_frame_factors(const std::vector<FrameFactor>& steps, int frame_count) {
  std::vector<FrameFactor> sorted = steps;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.frame < b.frame; });
  std::vector<double> f(static_cast<std::size_t>(std::max(0, frame_count)), 1.0);
  for (const FrameFactor& s : sorted)
    for (int i = std::max(0, s.frame); i < frame_count; ++i) f[static_cast<std::size_t>(i)] = s.factor;
  return f;
}

double exposure_K(const SynthConfig& config, bool sun_present, double sky_horizontal) {
  if (config.exposure_K > 0) return config.exposure_K;
  const auto exposure = per_frame_factors(config.exposure_steps, config.frames);
  const auto sun = per_frame_factors(config.clouds, config.frames);
  const double max_exposure = *std::max_element(exposure.begin(), exposure.end());
  const double max_sun = *std::max_element(sun.begin(), sun.end());
  double brightest = 0;
  for (int c = 0; c < 3; ++c) {
    const double e_sun = sun_present ? config.sun_irradiance_rgb[c] * max_sun : 0.0;
    brightest = std::max(brightest, (e_sun + std::numbers::pi * config.sky_radiance_rgb[c] * sky_horizontal) /
                                        std::numbers::pi);
  }
  return brightest > 0 ? 0.9 / (brightest * max_exposure) : 1.0;
}

cv::Mat encode_srgb8(const cv::Mat& radiance, double gain, double sigma_dn, std::uint64_t seed, int frame,
                     int view) {
  cv::Mat out(radiance.size(), CV_8UC3);
  const CameraResponse srgb{CameraResponse::Kind::Srgb, 2.2};
  cv::parallel_for_(cv::Range(0, radiance.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      cv::RNG rng(seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(frame) * 1000003ULL +
                  static_cast<std::uint64_t>(view) * 7919ULL + static_cast<std::uint64_t>(y) * 104729ULL + 1);
      const auto* in = radiance.ptr<cv::Vec3f>(y);
      auto* px = out.ptr<cv::Vec3b>(y);
      for (int x = 0; x < radiance.cols; ++x)
        for (int c = 0; c < 3; ++c) {
          const double linear = std::isfinite(in[x][c]) ? gain * in[x][c] : 0.0;
          double v = 255.0 * encode_value(linear, srgb);
          if (sigma_dn > 0) v += rng.gaussian(sigma_dn);
          px[x][c] = static_cast<std::uint8_t>(std::clamp(std::round(v), 0.0, 255.0));
        }
    }
  });
  return out;
}

}  // namespace probeless::synth
