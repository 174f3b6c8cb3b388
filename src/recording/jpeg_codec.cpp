// JPEG encoding and decoding with libjpeg (libjpeg-turbo's BGR extension).
#include "probeless/error.hpp"
#include "probeless/image_file.hpp"

#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>

namespace probeless {
namespace {

// libjpeg's default error handler exits the process: this one jumps back to
// the setjmp of the function that called libjpeg, with the message kept.
struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = "";
};

void on_jpeg_error(j_common_ptr info) {
  auto* error = reinterpret_cast<JpegError*>(info->err);
  info->err->format_message(info, error->message);
  std::longjmp(error->jump, 1);
}

void on_jpeg_message(j_common_ptr, int) {}  // corrupt-data warnings: the decode goes on

struct EncodeInput {
  int width = 0, height = 0, channels = 3, quality = 95;
  const cv::Mat* image = nullptr;
};

// libjpeg reports errors by longjmp: nothing in these functions' frames may
// need a destructor, so they take plain pointers and out-parameters.
bool compress(const EncodeInput& in, unsigned char** out, unsigned long* out_size, JpegError* error) {
  jpeg_compress_struct c;
  c.err = jpeg_std_error(&error->manager);
  error->manager.error_exit = on_jpeg_error;
  error->manager.emit_message = on_jpeg_message;
  if (setjmp(error->jump)) {
    jpeg_destroy_compress(&c);
    return false;
  }
  jpeg_create_compress(&c);
  jpeg_mem_dest(&c, out, out_size);
  c.image_width = static_cast<JDIMENSION>(in.width);
  c.image_height = static_cast<JDIMENSION>(in.height);
  c.input_components = in.channels;
  c.in_color_space = in.channels == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, in.quality, TRUE);
  jpeg_start_compress(&c, TRUE);
  while (c.next_scanline < c.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(in.image->ptr(static_cast<int>(c.next_scanline)));
    jpeg_write_scanlines(&c, &row, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  return true;
}

struct DecodeState {
  jpeg_decompress_struct d;
  JpegError error;
};

bool read_header(DecodeState* s, const unsigned char* bytes, unsigned long size, int* width, int* height) {
  s->d.err = jpeg_std_error(&s->error.manager);
  s->error.manager.error_exit = on_jpeg_error;
  s->error.manager.emit_message = on_jpeg_message;
  if (setjmp(s->error.jump)) return false;
  jpeg_create_decompress(&s->d);
  jpeg_mem_src(&s->d, bytes, size);
  jpeg_read_header(&s->d, TRUE);
  s->d.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&s->d);
  *width = static_cast<int>(s->d.output_width);
  *height = static_cast<int>(s->d.output_height);
  return true;
}

bool read_rows(DecodeState* s, cv::Mat* image) {
  if (setjmp(s->error.jump)) return false;
  while (s->d.output_scanline < s->d.output_height) {
    JSAMPROW row = image->ptr(static_cast<int>(s->d.output_scanline));
    jpeg_read_scanlines(&s->d, &row, 1);
  }
  jpeg_finish_decompress(&s->d);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality, const std::string& name) {
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1)
    throw InputError(name, 0, "cannot encode JPEG: expected 8-bit BGR or grey pixels");
  if (image.empty()) throw InputError(name, 0, "cannot encode JPEG: image has no pixels");
  const EncodeInput in{image.cols, image.rows, image.channels(), std::clamp(quality, 1, 100), &image};
  unsigned char* out = nullptr;
  unsigned long size = 0;
  JpegError error;
  const bool ok = compress(in, &out, &size, &error);
  std::vector<std::uint8_t> bytes;
  if (ok) bytes.assign(out, out + size);
  std::free(out);  // jpeg_mem_dest's buffer is malloc'ed and the caller's to free
  if (!ok) throw InputError(name, 0, std::string("cannot encode JPEG: ") + error.message);
  return bytes;
}

cv::Mat decode_jpeg(std::span<const std::uint8_t> bytes, const std::string& name) {
  if (bytes.empty()) throw InputError(name, 0, "cannot decode JPEG: no bytes");
  DecodeState s{};
  int width = 0, height = 0;
  cv::Mat image;
  bool ok = read_header(&s, bytes.data(), static_cast<unsigned long>(bytes.size()), &width, &height);
  if (ok) {
    image.create(height, width, CV_8UC3);
    ok = read_rows(&s, &image);
  }
  jpeg_destroy_decompress(&s.d);
  if (!ok) throw InputError(name, 0, std::string("cannot decode JPEG: ") + s.error.message);
  return image;
}

}  // namespace probeless
