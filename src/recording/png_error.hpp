// Internal: libpng's error callbacks. libpng reports an error by longjmp back
// to the setjmp of the function that called it; the message is kept here so
// that the C++ caller can put it in its InputError.
#pragma once

#include <png.h>

#include <cstdio>

namespace probeless {

struct PngError {
  char message[256] = "";
};

inline void on_png_error(png_structp png, png_const_charp message) {
  auto* error = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(error->message, sizeof error->message, "%s", message);
  png_longjmp(png, 1);
}

inline void on_png_warning(png_structp, png_const_charp) {}

}  // namespace probeless
