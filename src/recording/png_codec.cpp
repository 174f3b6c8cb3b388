#include "recording/png_codec.hpp"

#include "probeless/error.hpp"
#include "recording/png_encode.hpp"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>

namespace probeless {
namespace {

struct ByteSource {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0, at = 0;
};

void read_bytes(png_structp png, png_bytep out, png_size_t n) {
  auto* source = static_cast<ByteSource*>(png_get_io_ptr(png));
  if (n > source->size - source->at) png_error(png, "file ends early");
  std::memcpy(out, source->data + source->at, n);
  source->at += n;
}

struct DecodedLayout {
  int width = 0, height = 0, bit_depth = 8, channels = 1;
};

// The transformations that turn what the file stores into `pixels`.
void request_pixels(png_structp png, png_infop info, PngPixels pixels, ChannelOrder order) {
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (depth == 16) {
    if (pixels == PngPixels::AsStored)
      png_set_swap(png);  // PNG is big-endian, this host's uint16 little-endian
    else
      png_set_strip_16(png);
  }
  const bool grey = (colour & PNG_COLOR_MASK_COLOR) == 0;
  if (pixels == PngPixels::Grey8) {
    // Rec. 601 luma weights (R, G; B takes the rest), in libpng's 1/100000 units.
    if (!grey) png_set_rgb_to_gray_fixed(png, 1, 29900, 58700);
    png_set_strip_alpha(png);
    return;
  }
  if (pixels == PngPixels::Colour8) png_set_strip_alpha(png);
  // Grey with alpha has no two-channel image type worth keeping: BGRA.
  if (grey && (pixels == PngPixels::Colour8 || (colour & PNG_COLOR_MASK_ALPHA) ||
               png_get_valid(png, info, PNG_INFO_tRNS)))
    png_set_gray_to_rgb(png);
  if (order == ChannelOrder::Bgr) png_set_bgr(png);
}

// libpng reports errors by longjmp: nothing in these two functions' frames
// may need a destructor, so they take plain pointers.
bool start_decode(png_structp png, png_infop info, ByteSource* source, PngPixels pixels, ChannelOrder order,
                  DecodedLayout* layout) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, source, read_bytes);
  png_read_info(png, info);
  request_pixels(png, info, pixels, order);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  layout->width = static_cast<int>(png_get_image_width(png, info));
  layout->height = static_cast<int>(png_get_image_height(png, info));
  layout->bit_depth = png_get_bit_depth(png, info);
  layout->channels = png_get_channels(png, info);
  return true;
}

bool finish_decode(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

struct ReadStructs {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~ReadStructs() { png_destroy_read_struct(&png, &info, nullptr); }
};

cv::Mat allocate(const DecodedLayout& layout, std::string& why) {
  const bool known_depth = layout.bit_depth == 8 || layout.bit_depth == 16;
  if (!known_depth || layout.channels < 1 || layout.channels > 4 || layout.channels == 2) {
    why = "unsupported layout: " + std::to_string(layout.channels) + " channels of " +
          std::to_string(layout.bit_depth) + " bits";
    return {};
  }
  if (layout.width <= 0 || layout.height <= 0) {
    why = "image has no pixels";
    return {};
  }
  return cv::Mat(layout.height, layout.width,
                 CV_MAKETYPE(layout.bit_depth == 16 ? CV_16U : CV_8U, layout.channels));
}

void write_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  try {
    out->insert(out->end(), data, data + n);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");
  }
}

std::vector<std::uint8_t> file_bytes(const std::filesystem::path& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(
        path.string(), 0,
        std::string("cannot open image") + (errno ? std::string(": ") + std::strerror(errno) : ""));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path.string(), 0, "cannot read image");
  return bytes;
}

}  // namespace

cv::Mat decode_png_pixels(std::span<const std::uint8_t> bytes, PngPixels pixels, ChannelOrder order,
                          std::string& why) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    why = "not a PNG file";
    return {};
  }
  PngError error;
  ReadStructs s;
  s.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  if (s.png) s.info = png_create_info_struct(s.png);
  if (!s.png || !s.info) {
    why = "libpng cannot start";
    return {};
  }
  ByteSource source{bytes.data(), bytes.size(), 0};
  DecodedLayout layout;
  if (!start_decode(s.png, s.info, &source, pixels, order, &layout)) {
    why = error.message;
    return {};
  }
  cv::Mat image = allocate(layout, why);
  if (image.empty()) return image;
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) rows[static_cast<std::size_t>(y)] = image.ptr(y);
  if (!finish_decode(s.png, s.info, rows.data())) {
    why = error.message;
    return {};
  }
  return image;
}

cv::Mat decode_png(std::span<const std::uint8_t> bytes, const std::string& name, PngPixels pixels) {
  std::string why;
  cv::Mat image = decode_png_pixels(bytes, pixels, ChannelOrder::Bgr, why);
  if (image.empty()) throw InputError(name, 0, "cannot decode PNG: " + why);
  return image;
}

cv::Mat read_png(const std::filesystem::path& path, PngPixels pixels) {
  return decode_png(file_bytes(path), path.string(), pixels);
}

cv::Mat read_colour_image(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = file_bytes(path);
  const bool jpeg = bytes.size() >= 3 && bytes[0] == 0xff && bytes[1] == 0xd8 && bytes[2] == 0xff;
  return jpeg ? decode_jpeg(bytes, path.string()) : decode_png(bytes, path.string(), PngPixels::Colour8);
}

std::vector<std::uint8_t> encode_png(const cv::Mat& image, const std::string& name) {
  const int channels = image.channels();
  if ((image.depth() != CV_8U && image.depth() != CV_16U) || channels == 2 || channels > 4 || image.empty())
    throw InputError(name, 0, "cannot encode PNG: expected 8- or 16-bit pixels with 1, 3 or 4 channels");
  PngRows layout{image.cols, image.rows, image.depth() == CV_16U ? 16 : 8,
                 channels == 1   ? PNG_COLOR_TYPE_GRAY
                 : channels == 3 ? PNG_COLOR_TYPE_RGB
                                 : PNG_COLOR_TYPE_RGB_ALPHA};
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr(y));
  layout.rows = rows.data();
  std::vector<std::uint8_t> out;
  PngError error;
  // imwrite's defaults, so the files are the same bytes as before.
  const PngWriteSettings settings{Z_BEST_SPEED, PNG_FILTER_SUB, Z_RLE, true};
  if (!encode_png_rows(layout, settings, write_bytes, &out, error))
    throw InputError(name, 0, std::string("cannot encode PNG: ") + error.message);
  return out;
}

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image, path.string());
  errno = 0;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  bool ok = file && std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  int saved = errno;
  if (file && std::fclose(file) != 0 && ok) {
    saved = errno;
    ok = false;
  }
  if (!ok)
    throw InputError(
        path.string(), 0,
        std::string("cannot write image") + (saved ? std::string(": ") + std::strerror(saved) : ""));
}

}  // namespace probeless
