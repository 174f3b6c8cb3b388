// A synthetic sequence for the shadow tests: a textured ground plane under a
// known sun + sky, a moving box-shaped occluder casting a shadow that multiplies
// each channel by r_c = E_sky,c / (E_sky,c + E_sun,c), an optional grey wet
// patch, per-frame exposure and sensor noise. Frames go through the real sRGB
// 8-bit encoding and linearise(), so quantisation and flags are realistic.
#pragma once

#include "probeless/response.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <functional>
#include <random>

namespace probeless::test {

struct SyntheticScene {
  cv::Size size{320, 240};
  bool sun = true;
  cv::Vec3f e_sun{1.0f, 0.92f, 0.80f};
  cv::Vec3f e_sky{0.30f, 0.34f, 0.42f};
  float scale = 0.9f;  // linear = scale * albedo * E
  double frame_interval_s = 0.25;
  int occluder_speed_px = 24;  // per frame
  bool wet = false;            // grey wet patch appears at frame wet_from
  int wet_from = 3;
  float wet_factor = 0.6f;  // albedo multiplier (grey: alike in all channels)
  double noise_dn = 0.0;    // Gaussian noise in 8-bit units
  std::function<double(int)> exposure = [](int) { return 1.0; };
  bool occluder = true;

  cv::Vec3f r() const {
    return {e_sky[0] / (e_sky[0] + e_sun[0]), e_sky[1] / (e_sky[1] + e_sun[1]),
            e_sky[2] / (e_sky[2] + e_sun[2])};
  }
  TimePoint t(int i) const {
    return TimePoint{} + std::chrono::seconds(1'700'000'000) +
           std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(i * frame_interval_s * 1e9)));
  }
  cv::Rect occluder_rect(int i) const { return {20 + occluder_speed_px * i, 40, 30, 90}; }
  // The shadow lies on the ground below and to the right of the occluder.
  cv::Rect shadow_rect(int i) const { return {40 + occluder_speed_px * i, 150, 30, 60}; }
  cv::Rect wet_rect() const { return {200, 20, 60, 40}; }
  bool in_occluder(int i, int x, int y) const { return occluder && occluder_rect(i).contains({x, y}); }
  bool in_shadow(int i, int x, int y) const {
    return occluder && sun && shadow_rect(i).contains({x, y}) && !in_occluder(i, x, y);
  }
  bool in_wet(int i, int x, int y) const { return wet && i >= wet_from && wet_rect().contains({x, y}); }

  static cv::Vec3f albedo(int x, int y) {
    // Deterministic fine texture in [0.1, 0.6], coloured.
    const unsigned h = (static_cast<unsigned>(x) * 73856093u) ^ (static_cast<unsigned>(y) * 19349663u);
    const float v = 0.1f + 0.5f * static_cast<float>(h % 1000u) / 1000.0f;
    return {v * 1.0f, v * 0.9f, v * 0.8f};
  }
  static float ground_disparity(int y) { return 8.0f + 0.05f * static_cast<float>(y); }

  struct Rendered {
    LinearImage image;
    cv::Mat disparity;  // CV_32F px
  };
  Rendered render(int i, unsigned seed = 1) const {
    std::mt19937 rng(seed * 7919u + static_cast<unsigned>(i));
    std::normal_distribution<double> noise(0.0, noise_dn);
    cv::Mat encoded(size, CV_8UC3);
    cv::Mat disparity(size, CV_32F);
    const double a = exposure(i);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        cv::Vec3f lin;
        if (in_occluder(i, x, y)) {
          lin = cv::Vec3f(0.20f, 0.12f, 0.06f);
          disparity.at<float>(y, x) = 30.0f;
        } else {
          const cv::Vec3f alb = albedo(x, y) * (in_wet(i, x, y) ? wet_factor : 1.0f);
          const bool lit = sun && !in_shadow(i, x, y);
          for (int c = 0; c < 3; ++c) lin[c] = scale * alb[c] * (e_sky[c] + (lit ? e_sun[c] : 0.0f));
          disparity.at<float>(y, x) = ground_disparity(y);
        }
        for (int c = 0; c < 3; ++c) {
          double v = 255.0 * encode_value(a * lin[c], CameraResponse{}) + (noise_dn > 0 ? noise(rng) : 0.0);
          encoded.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(std::lround(v));
        }
      }
    return {linearise(encoded, CameraResponse{}), disparity};
  }
  // Truth: shadowed now, lit `lag` frames earlier, not the occluder now or then.
  cv::Mat dynamic_truth(int i, int lag) const {
    cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        if (in_shadow(i, x, y) && !in_shadow(i - lag, x, y) && !in_occluder(i - lag, x, y))
          m.at<std::uint8_t>(y, x) = 255;
    return m;
  }
  cv::Mat wet_mask(int i) const {
    cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        if (in_wet(i, x, y)) m.at<std::uint8_t>(y, x) = 255;
    return m;
  }
};

}  // namespace probeless::test
