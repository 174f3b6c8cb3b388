// PNG and JPEG files and buffers, decoded with libpng and libjpeg.
// Pixels are in OpenCV's channel order, blue first (BGR, BGRA): the order the
// drawing and colour-conversion code around these calls uses. Recording and
// truth files store RGB; a caller that wants RGB converts.
// Every failure is an InputError naming the file (or the buffer's `name`).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace probeless {

// What a decoded PNG becomes.
enum class PngPixels {
  AsStored,  // 8 or 16 bits, 1, 3 or 4 channels as in the file (grey+alpha: BGRA; palette: BGR)
  Grey8,     // one 8-bit channel (colour weighted 0.299 R + 0.587 G + 0.114 B, alpha dropped)
  Colour8,   // three 8-bit channels, BGR (grey replicated, alpha dropped)
};

cv::Mat decode_png(std::span<const std::uint8_t> bytes, const std::string& name,
                   PngPixels pixels = PngPixels::AsStored);
cv::Mat read_png(const std::filesystem::path& path, PngPixels pixels = PngPixels::AsStored);

// `image`: CV_8U or CV_16U with 1, 3 (BGR) or 4 (BGRA) channels. Rows filtered
// with "sub" and deflated at level 1 (run-length strategy): quick to write,
// still compact for the smooth or flat images these files hold.
std::vector<std::uint8_t> encode_png(const cv::Mat& image, const std::string& name);
void write_png(const std::filesystem::path& path, const cv::Mat& image);

// JPEG baseline, 4:2:0 chroma, `quality` 1..100. `image`: CV_8UC3 BGR or CV_8UC1.
std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality, const std::string& name);
// Any JPEG libjpeg decodes -> CV_8UC3 BGR.
cv::Mat decode_jpeg(std::span<const std::uint8_t> bytes, const std::string& name);

// A PNG or a JPEG (told apart by their signatures) -> CV_8UC3 BGR.
cv::Mat read_colour_image(const std::filesystem::path& path);

}  // namespace probeless
