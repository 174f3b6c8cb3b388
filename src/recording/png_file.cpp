#include "recording/png_file.hpp"

#include "recording/png_encode.hpp"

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

void write_to_file(png_structp png, png_bytep data, png_size_t n) {
  if (std::fwrite(data, 1, n, static_cast<std::FILE*>(png_get_io_ptr(png))) != n)
    png_error(png, "short write");
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what, int error) {
  throw InputError(path.string(), 0, what + (error ? std::string(": ") + std::strerror(error) : ""));
}

}  // namespace

void write_png_file(const std::filesystem::path& path, const cv::Mat& image, int level, bool sync) {
  PngRows layout{image.cols, image.rows};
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
  // Unfiltered rows at level 0: filtering only helps a compressor, and its
  // per-pixel arithmetic is most of what level 0 would otherwise cost.
  const PngWriteSettings settings{level, level == 0 ? PNG_FILTER_NONE : -1, -1, false};
  const bool encoded = encode_png_rows(layout, settings, write_to_file, file, error);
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
