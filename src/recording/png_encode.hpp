// Internal: the one libpng encoder behind both PNG writers (recorded frames
// written straight to their file, and images encoded in memory as imwrite
// would). The writers differ only in the settings and in where the bytes go.
#pragma once

#include "recording/png_error.hpp"

#include <png.h>

namespace probeless {

struct PngRows {
  int width = 0, height = 0, bit_depth = 8, colour = PNG_COLOR_TYPE_RGB;
  png_bytepp rows = nullptr;
};

struct PngWriteSettings {
  int level = 1;      // zlib level 0..9
  int filter = -1;    // PNG_FILTER_* mask, or -1 for libpng's adaptive choice
  int strategy = -1;  // zlib strategy, or -1 for libpng's default
  bool bgr = false;   // colour pixels in memory are B, G, R (OpenCV's order)
};

// Encodes `rows` through `write` (libpng's write callback, reading `io` with
// png_get_io_ptr). libpng reports errors by longjmp: nothing in this
// function's frames needs a destructor; false with the reason in `error`.
bool encode_png_rows(const PngRows& rows, const PngWriteSettings& settings, png_rw_ptr write, void* io,
                     PngError& error);

}  // namespace probeless
