#include "skelseg/io/encode_jpeg.h"

// jpeglib.h needs size_t and FILE declared first.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>

#include <csetjmp>
#include <cstdlib>

#include "skelseg/core/error.h"
#include "skelseg/io/jpeg_error_jump.h"

namespace skelseg {

namespace {


void on_message(j_common_ptr, int) {}

// Everything that can longjmp happens in this frame, which owns no C++ object. libjpeg
// allocates the output buffer (jpeg_mem_dest); the caller frees it.
bool encode_guarded(jpeg_compress_struct* cinfo, JpegErrorJump* errors, const cv::Mat* image, int quality,
                    unsigned char** buffer, unsigned long* size) {
  if (setjmp(errors->jump)) return false;
  jpeg_create_compress(cinfo);
  jpeg_mem_dest(cinfo, buffer, size);
  cinfo->image_width = static_cast<JDIMENSION>(image->cols);
  cinfo->image_height = static_cast<JDIMENSION>(image->rows);
  const bool color = image->channels() == 3;
  cinfo->input_components = color ? 3 : 1;
  cinfo->in_color_space = color ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(cinfo);
  jpeg_set_quality(cinfo, quality, TRUE);
  jpeg_start_compress(cinfo, TRUE);
  while (cinfo->next_scanline < cinfo->image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image->ptr(static_cast<int>(cinfo->next_scanline)));
    jpeg_write_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_compress(cinfo);
  return true;
}

}  // namespace

std::string encode_jpeg(const cv::Mat& image, const JpegEncodeOptions& options) {
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1)) {
    throw InternalError("encode_jpeg: needs a non-empty CV_8UC3 or CV_8UC1 image, got type " +
                        std::to_string(image.type()) + (image.empty() ? " (empty)" : ""));
  }
  if (options.quality < 1 || options.quality > 100) {
    throw InternalError("encode_jpeg: quality " + std::to_string(options.quality) + " is outside 1..100");
  }
  jpeg_compress_struct cinfo{};
  JpegErrorJump errors{};
  cinfo.err = jpeg_std_error(&errors.base);
  errors.base.error_exit = jump_on_jpeg_error;
  errors.base.emit_message = on_message;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  struct Release {
    jpeg_compress_struct* cinfo;
    unsigned char** buffer;
    ~Release() {
      jpeg_destroy_compress(cinfo);
      std::free(*buffer);
    }
  } release{&cinfo, &buffer};
  if (!encode_guarded(&cinfo, &errors, &image, options.quality, &buffer, &size)) {
    throw InternalError(std::string("encode_jpeg: libjpeg failed: ") + errors.message);
  }
  return std::string(reinterpret_cast<const char*>(buffer), size);
}

}  // namespace skelseg
