// libpng error handling shared by decode_png and encode_png. libpng's default error handler
// prints and aborts; keep_png_error_and_jump keeps the reason in the PngErrorText given to
// png_create_*_struct as the error pointer and longjmps back to the caller's guarded frame
// (a frame that owns no C++ object, so nothing is skipped by the jump).
// Include after <png.h>.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>

namespace skelseg {

struct PngErrorText {
  char message[256];
};

[[noreturn]] inline void keep_png_error_and_jump(png_structp png, png_const_charp message) {
  auto* text = static_cast<PngErrorText*>(png_get_error_ptr(png));
  std::snprintf(text->message, sizeof text->message, "%s", message ? message : "unknown libpng error");
  png_longjmp(png, 1);
}

// Warnings are about ancillary chunks (a bad CRC, an unknown profile): the pixels are fine,
// and libpng would print them to stderr.
inline void ignore_png_warning(png_structp, png_const_charp) {}

// PNG stores 16-bit samples big-endian.
inline bool host_is_little_endian() {
  const uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace skelseg
