// libjpeg error handling shared by decode_jpeg and encode_jpeg. libjpeg's default
// error_exit prints and calls exit(); JpegErrorJump keeps the formatted reason and
// jump_on_jpeg_error longjmps back to the setjmp of the caller's guarded frame (a frame
// that owns no C++ object, so nothing is skipped by the jump).
// Include after <cstdio> and <jpeglib.h>.
#pragma once

#include <csetjmp>

namespace skelseg {

struct JpegErrorJump {
  jpeg_error_mgr base;  // first, so libjpeg's cinfo->err points at the whole struct
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] inline void jump_on_jpeg_error(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<JpegErrorJump*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, errors->message);
  std::longjmp(errors->jump, 1);
}

}  // namespace skelseg
