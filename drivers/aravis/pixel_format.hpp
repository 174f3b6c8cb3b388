// Camera pixel formats (GenICam PFNC, as Aravis names them) to the pipeline's
// RGB images, through OpenCV.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace probeless::drivers {

// GenICam pixel format codes (PFNC), the values of ArvPixelFormat.
namespace pfnc {
inline constexpr std::uint32_t kMono8 = 0x01080001u;
inline constexpr std::uint32_t kMono10 = 0x01100003u;
inline constexpr std::uint32_t kMono12 = 0x01100005u;
inline constexpr std::uint32_t kMono16 = 0x01100007u;
inline constexpr std::uint32_t kBayerGR8 = 0x01080008u;
inline constexpr std::uint32_t kBayerRG8 = 0x01080009u;
inline constexpr std::uint32_t kBayerGB8 = 0x0108000au;
inline constexpr std::uint32_t kBayerBG8 = 0x0108000bu;
inline constexpr std::uint32_t kRGB8 = 0x02180014u;
inline constexpr std::uint32_t kBGR8 = 0x02180015u;
inline constexpr std::uint32_t kYUV422_UYVY = 0x0210001fu;  // "YUV422Packed": U Y V Y
inline constexpr std::uint32_t kYUV422_YUYV = 0x02100032u;  // Y U Y V
inline constexpr std::uint32_t kCoord3D_C16 = 0x011000b8u;  // 16-bit disparity or depth
}  // namespace pfnc

// A raw image as the camera sent it.
struct RawImage {
  const void* data = nullptr;
  std::size_t size = 0;  // bytes available at data
  int width = 0;
  int height = 0;
  std::uint32_t pixel_format = 0;
};

// RGB (channel 0 = red): CV_8UC3 from 8-bit formats, CV_16UC3 from Mono10/12/16
// (scaled to the full 16-bit range, so 4095 in Mono12 becomes 65520). Mono
// images become grey RGB. Throws std::invalid_argument naming the format when
// it is not supported, or when the data is shorter than width x height needs.
cv::Mat to_rgb(const RawImage& image);
// The same, but RGB8 data is not copied: the result is then a view of
// image.data, valid only while the buffer is (for a caller that copies out of it).
cv::Mat rgb_view(const RawImage& image);

// A camera's 16-bit disparity (Mono16 or Coord3D_C16) as CV_32F pixels:
// value / scale, NaN where value == invalid.
cv::Mat to_disparity(const RawImage& image, double scale, int invalid);

// "Mono8", "BayerRG8", ..., or "0x...." for a code without a name here.
std::string pixel_format_name(std::uint32_t format);

}  // namespace probeless::drivers
