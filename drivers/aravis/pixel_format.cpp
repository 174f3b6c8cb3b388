#include "aravis/pixel_format.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace probeless::drivers {
namespace {

struct Layout {
  int type;        // OpenCV type of the raw data
  int code;        // cvtColor code to RGB, or -1 for none
  int left_shift;  // bits to scale 10/12-bit data to 16 bits
};

// OpenCV names Bayer patterns by the second row's second and third pixels,
// GenICam by the first row's first two: GenICam RG is OpenCV's BG, and so on.
bool layout_of(std::uint32_t format, Layout& out) {
  switch (format) {
    case pfnc::kMono8:
      out = {CV_8UC1, cv::COLOR_GRAY2RGB, 0};
      return true;
    case pfnc::kMono10:
      out = {CV_16UC1, cv::COLOR_GRAY2RGB, 6};
      return true;
    case pfnc::kMono12:
      out = {CV_16UC1, cv::COLOR_GRAY2RGB, 4};
      return true;
    case pfnc::kMono16:
      out = {CV_16UC1, cv::COLOR_GRAY2RGB, 0};
      return true;
    case pfnc::kBayerRG8:
      out = {CV_8UC1, cv::COLOR_BayerBG2RGB, 0};
      return true;
    case pfnc::kBayerGR8:
      out = {CV_8UC1, cv::COLOR_BayerGB2RGB, 0};
      return true;
    case pfnc::kBayerGB8:
      out = {CV_8UC1, cv::COLOR_BayerGR2RGB, 0};
      return true;
    case pfnc::kBayerBG8:
      out = {CV_8UC1, cv::COLOR_BayerRG2RGB, 0};
      return true;
    case pfnc::kRGB8:
      out = {CV_8UC3, -1, 0};
      return true;
    case pfnc::kBGR8:
      out = {CV_8UC3, cv::COLOR_BGR2RGB, 0};
      return true;
    case pfnc::kYUV422_UYVY:
      out = {CV_8UC2, cv::COLOR_YUV2RGB_UYVY, 0};
      return true;
    case pfnc::kYUV422_YUYV:
      out = {CV_8UC2, cv::COLOR_YUV2RGB_YUYV, 0};
      return true;
    default:
      return false;
  }
}

cv::Mat wrap(const RawImage& image, int type) {
  if (image.width <= 0 || image.height <= 0)
    throw std::invalid_argument("image of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height));
  const std::size_t needed = static_cast<std::size_t>(image.width) * image.height * CV_ELEM_SIZE(type);
  if (!image.data || image.size < needed)
    throw std::invalid_argument(pixel_format_name(image.pixel_format) + " " + std::to_string(image.width) +
                                "x" + std::to_string(image.height) + " needs " + std::to_string(needed) +
                                " bytes, the buffer has " + std::to_string(image.size));
  return cv::Mat(image.height, image.width, type, const_cast<void*>(image.data));
}

}  // namespace

std::string pixel_format_name(std::uint32_t format) {
  switch (format) {
    case pfnc::kMono8:
      return "Mono8";
    case pfnc::kMono10:
      return "Mono10";
    case pfnc::kMono12:
      return "Mono12";
    case pfnc::kMono16:
      return "Mono16";
    case pfnc::kBayerGR8:
      return "BayerGR8";
    case pfnc::kBayerRG8:
      return "BayerRG8";
    case pfnc::kBayerGB8:
      return "BayerGB8";
    case pfnc::kBayerBG8:
      return "BayerBG8";
    case pfnc::kRGB8:
      return "RGB8";
    case pfnc::kBGR8:
      return "BGR8";
    case pfnc::kYUV422_UYVY:
      return "YUV422Packed";
    case pfnc::kYUV422_YUYV:
      return "YUV422_YUYVPacked";
    case pfnc::kCoord3D_C16:
      return "Coord3D_C16";
    default: {
      std::ostringstream s;
      s << "0x" << std::hex << format;
      return s.str();
    }
  }
}

namespace {

cv::Mat converted(const RawImage& image, bool copy) {
  Layout layout{};
  if (!layout_of(image.pixel_format, layout))
    throw std::invalid_argument("pixel format " + pixel_format_name(image.pixel_format) +
                                " is not supported (Mono8/10/12/16, Bayer*8, RGB8, BGR8, YUV422)");
  const cv::Mat raw = wrap(image, layout.type);
  if (layout.code < 0) return copy ? raw.clone() : raw;
  cv::Mat rgb;
  cv::cvtColor(raw, rgb, layout.code);
  if (layout.left_shift > 0) rgb *= (1 << layout.left_shift);
  return rgb;
}

}  // namespace

cv::Mat to_rgb(const RawImage& image) { return converted(image, true); }
cv::Mat rgb_view(const RawImage& image) { return converted(image, false); }

cv::Mat to_disparity(const RawImage& image, double scale, int invalid) {
  if (image.pixel_format != pfnc::kMono16 && image.pixel_format != pfnc::kCoord3D_C16)
    throw std::invalid_argument("disparity in " + pixel_format_name(image.pixel_format) +
                                ": expected Mono16 or Coord3D_C16");
  const cv::Mat raw = wrap(image, CV_16UC1);
  cv::Mat out(raw.size(), CV_32FC1);
  for (int y = 0; y < raw.rows; ++y) {
    const auto* in = raw.ptr<std::uint16_t>(y);
    auto* px = out.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x) px[x] = in[x] == invalid ? NAN : static_cast<float>(in[x] / scale);
  }
  return out;
}

}  // namespace probeless::drivers
