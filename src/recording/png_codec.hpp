// Internal: the PNG decoder behind decode_png, for callers that word their own
// errors (the recording reader) and that want RGB rather than BGR order.
#pragma once

#include "probeless/image_file.hpp"

#include <cstdint>
#include <span>
#include <string>

namespace probeless {

enum class ChannelOrder { Bgr, Rgb };

// The decoded image, or an empty one with the reason in `why` (libpng's words).
cv::Mat decode_png_pixels(std::span<const std::uint8_t> bytes, PngPixels pixels, ChannelOrder order,
                          std::string& why);

}  // namespace probeless
