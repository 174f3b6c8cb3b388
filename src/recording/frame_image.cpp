#include "recording/frame_image.hpp"

#include "probeless/error.hpp"
#include "recording/png_codec.hpp"

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>

namespace probeless {
namespace {

struct PngSize {
  std::uint32_t width = 0, height = 0;
};

std::uint32_t big_endian_u32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// The size from a PNG's IHDR chunk, which the format requires to come first:
// 8-byte signature, then length (4), "IHDR" (4), width (4), height (4), ...
std::optional<PngSize> png_header_size(std::string_view bytes) {
  static constexpr std::array<unsigned char, 8> kSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33) return std::nullopt;  // signature + a whole IHDR chunk with its CRC
  for (std::size_t i = 0; i < kSignature.size(); ++i)
    if (static_cast<unsigned char>(bytes[i]) != kSignature[i]) return std::nullopt;
  if (big_endian_u32(bytes, 8) != 13 || bytes.substr(12, 4) != "IHDR") return std::nullopt;
  return PngSize{big_endian_u32(bytes, 16), big_endian_u32(bytes, 20)};
}

[[noreturn]] void corrupt(const ImageOrigin& origin, const std::string& kind, const std::string& why) {
  throw InputError(origin.file, 0,
                   "unreadable or corrupt " + kind + " (referenced from " + origin.referenced_from + ")" +
                       (why.empty() ? "" : ": " + why));
}

std::string size_text(std::uint64_t width, std::uint64_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Checks the header's size against the camera's, then decodes the PNG as stored.
cv::Mat decode_checked_png(std::string_view bytes, const CameraIntrinsics& camera, const ImageOrigin& origin,
                           const std::string& kind) {
  const auto size = png_header_size(bytes);
  if (!size) corrupt(origin, kind, "not a PNG file");
  if (size->width != static_cast<std::uint32_t>(camera.width) ||
      size->height != static_cast<std::uint32_t>(camera.height))
    throw InputError(
        origin.file, 0,
        kind + " is " + size_text(size->width, size->height) + ", recording.json says " +
            size_text(static_cast<std::uint64_t>(camera.width), static_cast<std::uint64_t>(camera.height)));
  std::string why;
  const cv::Mat img =
      decode_png_pixels(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()),
                        PngPixels::AsStored, ChannelOrder::Rgb, why);
  if (img.empty()) corrupt(origin, kind, why);
  if (img.cols != camera.width || img.rows != camera.height)
    corrupt(origin, kind,
            "decoded size " +
                size_text(static_cast<std::uint64_t>(img.cols), static_cast<std::uint64_t>(img.rows)) +
                " differs from its header's");
  return img;
}

}  // namespace

cv::Mat decode_colour_image(std::string_view bytes, const CameraIntrinsics& camera, const ImageOrigin& origin,
                            ColourNeed need) {
  cv::Mat img = decode_checked_png(bytes, camera, origin, "image");
  if (img.depth() != CV_8U && img.depth() != CV_16U)
    throw InputError(origin.file, 0, "expected an 8- or 16-bit image");
  if (img.channels() == 1 && need == ColourNeed::Required)
    throw InputError(
        origin.file, 0,
        "the left image is greyscale; the shadow test needs colour (only the right image may be grey)");
  // Decoded in the file's (and the pipeline's) RGB order; alpha is dropped.
  if (img.channels() == 4)
    cv::cvtColor(img, img, cv::COLOR_RGBA2RGB);
  else if (img.channels() == 1)
    cv::cvtColor(img, img, cv::COLOR_GRAY2RGB);
  else if (img.channels() != 3)
    throw InputError(origin.file, 0, "unsupported channel count " + std::to_string(img.channels()));
  return img;
}

cv::Mat decode_disparity_image(std::string_view bytes, const CameraIntrinsics& camera,
                               const DisparityEncoding& encoding, const ImageOrigin& origin) {
  const cv::Mat raw = decode_checked_png(bytes, camera, origin, "disparity image");
  if (raw.channels() != 1 || raw.depth() != CV_16U)
    throw InputError(origin.file, 0, "disparity must be a 16-bit single-channel PNG");
  cv::Mat disp(raw.size(), CV_32FC1);
  const auto invalid = static_cast<std::uint16_t>(encoding.invalid);
  const float inv_scale = static_cast<float>(1.0 / encoding.scale);
  for (int y = 0; y < raw.rows; ++y) {
    const auto* in = raw.ptr<std::uint16_t>(y);
    auto* out = disp.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x)
      out[x] = in[x] == invalid ? NAN : static_cast<float>(in[x]) * inv_scale;
  }
  return disp;
}

}  // namespace probeless
