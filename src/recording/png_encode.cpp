#include "recording/png_encode.hpp"

#include <csetjmp>
#include <cstdio>

namespace probeless {
namespace {

void flush_nothing(png_structp) {}  // each writer flushes (and syncs) its own sink

}  // namespace

bool encode_png_rows(const PngRows& rows, const PngWriteSettings& settings, png_rw_ptr write, void* io,
                     PngError& error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  if (!png) {
    std::snprintf(error.message, sizeof error.message, "libpng cannot start");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, io, write, flush_nothing);
  if (settings.filter >= 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, settings.filter);
  png_set_compression_level(png, settings.level);
  if (settings.strategy >= 0) png_set_compression_strategy(png, settings.strategy);
  png_set_IHDR(png, info, static_cast<png_uint_32>(rows.width), static_cast<png_uint_32>(rows.height),
               rows.bit_depth, rows.colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  if (settings.bgr && (rows.colour & PNG_COLOR_MASK_COLOR)) png_set_bgr(png);
  if (rows.bit_depth == 16) png_set_swap(png);  // PNG is big-endian, this host's uint16 little-endian
  png_write_image(png, rows.rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace probeless
