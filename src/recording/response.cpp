#include "probeless/response.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace probeless {

double linearise_value(double v, const CameraResponse& response) {
  v = std::clamp(v, 0.0, 1.0);
  switch (response.kind) {
    case CameraResponse::Kind::Linear:
      return v;
    case CameraResponse::Kind::Srgb:
      // IEC 61966-2-1 inverse transfer function.
      return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    case CameraResponse::Kind::Gamma:
      return std::pow(v, response.gamma);
  }
  return v;
}

double encode_value(double linear, const CameraResponse& response) {
  linear = std::clamp(linear, 0.0, 1.0);
  switch (response.kind) {
    case CameraResponse::Kind::Linear:
      return linear;
    case CameraResponse::Kind::Srgb:
      return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
    case CameraResponse::Kind::Gamma:
      return std::pow(linear, 1.0 / response.gamma);
  }
  return linear;
}

namespace {

// Per encoded level: its linear value, and its flag bits as a table, so a
// pixel costs six loads and no comparison: kPixelSaturated where the level is
// at or above the saturation level, kLevelLit where at or above the dark level
// (the same comparisons, made once per level instead of per pixel channel).
constexpr std::uint8_t kLevelLit = 0x80;  // a level's "not dark" bit; never in a pixel's flags
static_assert((kLevelLit & (kPixelSaturated | kPixelDark | kPixelNonFinite)) == 0);

template <typename T>
void linearise_integer(const cv::Mat& encoded, const CameraResponse& response, const ResponseConfig& config,
                       double full_scale, LinearImage& out) {
  const std::size_t levels = static_cast<std::size_t>(full_scale) + 1;
  std::vector<float> lut(levels);
  std::vector<std::uint8_t> level_flags(levels);
  const double sat = config.saturation_level * full_scale;
  const double dark = config.dark_level * full_scale;
  for (std::size_t i = 0; i < levels; ++i) {
    lut[i] = static_cast<float>(linearise_value(static_cast<double>(i) / full_scale, response));
    const auto v = static_cast<double>(static_cast<T>(i));
    level_flags[i] =
        static_cast<std::uint8_t>((v >= sat ? kPixelSaturated : 0) | (v >= dark ? kLevelLit : 0));
  }
  out.rgb.create(encoded.size(), CV_32FC3);
  out.flags.create(encoded.size(), CV_8UC1);
  for (int y = 0; y < encoded.rows; ++y) {
    const auto* in = encoded.ptr<cv::Vec<T, 3>>(y);
    auto* rgb = out.rgb.ptr<cv::Vec3f>(y);
    auto* flags = out.flags.ptr<std::uint8_t>(y);
    for (int x = 0; x < encoded.cols; ++x) {
      const T r = in[x][0], g = in[x][1], b = in[x][2];
      rgb[x] = cv::Vec3f(lut[r], lut[g], lut[b]);
      const std::uint8_t f = level_flags[r] | level_flags[g] | level_flags[b];
      // Dark: no channel at or above the dark level.
      flags[x] = static_cast<std::uint8_t>((f & kPixelSaturated) | ((f & kLevelLit) != 0 ? 0 : kPixelDark));
    }
  }
  out.response = response;
  out.full_scale = full_scale;
}

// Float input is not quantised (full_scale 0) and keeps the default response.
void linearise_float(const cv::Mat& encoded, const CameraResponse& response, const ResponseConfig& config,
                     LinearImage& out) {
  out.rgb.create(encoded.size(), CV_32FC3);
  out.flags.create(encoded.size(), CV_8UC1);
  out.response = CameraResponse{};
  out.full_scale = 0;
  for (int y = 0; y < encoded.rows; ++y) {
    const auto* in = encoded.ptr<cv::Vec3f>(y);
    auto* rgb = out.rgb.ptr<cv::Vec3f>(y);
    auto* flags = out.flags.ptr<std::uint8_t>(y);
    for (int x = 0; x < encoded.cols; ++x) {
      std::uint8_t f = 0;
      bool all_dark = true;
      for (int c = 0; c < 3; ++c) {
        const float v = in[x][c];
        if (!std::isfinite(v)) {
          f |= kPixelNonFinite;
          rgb[x][c] = 0.0f;
          continue;
        }
        rgb[x][c] = static_cast<float>(linearise_value(v, response));
        if (v >= config.saturation_level) f |= kPixelSaturated;
        if (v >= config.dark_level) all_dark = false;
      }
      if (all_dark) f |= kPixelDark;
      flags[x] = f;
    }
  }
}

}  // namespace

double log_quantisation_variance(double linear, const CameraResponse& response, double full_scale) {
  if (!(full_scale > 0)) return 0.0;
  if (!(linear > 0)) return INFINITY;
  // d log(L) / dv by a central difference over one level around the encoded value.
  const double v = encode_value(linear, response);
  const double h = 0.5 / full_scale;
  const double lo = linearise_value(std::max(v - h, 0.0), response);
  const double hi = linearise_value(std::min(v + h, 1.0), response);
  if (!(lo > 0)) {
    const double step = std::log(hi / linear) * 2;  // one-sided at the bottom of the curve
    return step * step / 12.0;
  }
  const double step = std::log(hi / lo) * (2 * h) / (std::min(v + h, 1.0) - std::max(v - h, 0.0));
  return step * step / 12.0;
}

LinearImage linearise(const cv::Mat& encoded, const CameraResponse& response, const ResponseConfig& config) {
  LinearImage out;
  linearise_into(encoded, response, config, out);
  return out;
}

void linearise_into(const cv::Mat& encoded, const CameraResponse& response, const ResponseConfig& config,
                    LinearImage& out) {
  if (encoded.channels() != 3)
    throw std::invalid_argument("linearise: expected a 3-channel RGB image, got " +
                                std::to_string(encoded.channels()) + " channels");
  switch (encoded.depth()) {
    case CV_8U:
      return linearise_integer<std::uint8_t>(encoded, response, config, 255.0, out);
    case CV_16U:
      return linearise_integer<std::uint16_t>(encoded, response, config, 65535.0, out);
    case CV_32F:
      return linearise_float(encoded, response, config, out);
    default:
      throw std::invalid_argument("linearise: unsupported pixel depth (expected 8U, 16U or 32F)");
  }
}

}  // namespace probeless
