#include "recording/png_file.hpp"

#include "recording/png_error.hpp"

#include "probeless/error.hpp"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace probeless {
namespace {

struct PngLayout {
  int width = 0, height = 0, bit_depth = 8, colour = PNG_COLOR_TYPE_RGB;
  png_bytepp rows = nullptr;
};

// libpng reports errors by longjmp: nothing in this function's frames may
// need a destructor, so it takes plain pointers and says the error in `error`.
bool encode(std::FILE* file, const PngLayout& layout, int level, PngError& error) {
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
  png_init_io(png, file);
  png_set_compression_level(png, level);
  // Unfiltered rows at level 0: filtering only helps a compressor, and its
  // per-pixel arithmetic is most of what level 0 would otherwise cost.
  if (level == 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(layout.width), static_cast<png_uint_32>(layout.height),
               layout.bit_depth, layout.colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  if (layout.bit_depth == 16) png_set_swap(png);  // PNG is big-endian, this host's uint16 little-endian
  png_write_image(png, layout.rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what, int error) {
  throw InputError(path.string(), 0, what + (error ? std::string(": ") + std::strerror(error) : ""));
}

}  // namespace

void write_png_file(const std::filesystem::path& path, const cv::Mat& image, int level, bool sync) {
  PngLayout layout{image.cols, image.rows};
  if ((image.depth() != CV_8U && image.depth() != CV_16U) || (image.channels() != 1 && image.channels() != 3))
    throw InputError(path.string(), 0, "cannot write image: expected 8- or 16-bit grey or RGB pixels");
  layout.bit_depth = image.depth() == CV_16U ? 16 : 8;
  layout.colour = image.channels() == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY;
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr(y));
  layout.rows = rows.data();
  errno = 0;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) fail(path, "cannot write image", errno);
  PngError error;
  const bool encoded = encode(file, layout, level, error);
  int saved = errno;
  bool ok = encoded && std::fflush(file) == 0;
  if (!ok && saved == 0) saved = errno;
  if (ok && sync && ::fsync(fileno(file)) != 0) {
    saved = errno;
    ok = false;
  }
  if (std::fclose(file) != 0 && ok) {
    saved = errno;
    ok = false;
  }
  if (!ok) {
    const std::string why = error.message[0] ? std::string(" (") + error.message + ")" : "";
    fail(path, "cannot write image" + why, saved);
  }
}

}  // namespace probeless
