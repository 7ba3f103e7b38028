#include "skelseg/io/decode_jpeg.h"

// jpeglib.h needs size_t and FILE declared first.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>
#include <jerror.h>

#include <csetjmp>

#include "skelseg/core/error.h"
#include "skelseg/io/jpeg_error_jump.h"

namespace skelseg {

namespace {

constexpr JDIMENSION kMaxSide = 1u << 15;


// Level -1 is a warning about corrupt data (a truncated file, bad entropy data), after
// which libjpeg would carry on with made-up pixels: an error for us. The one exception is
// stray bytes between segments (JWRN_EXTRANEOUS_DATA), which some cameras write and which
// cost no pixel: OpenCV read those files, so we do too. Trace messages (level >= 0) are
// dropped.
void on_message(j_common_ptr cinfo, int level) {
  if (level < 0 && cinfo->err->msg_code != JWRN_EXTRANEOUS_DATA) jump_on_jpeg_error(cinfo);
}

enum class Outcome { kDecoded, kLibjpegError, kCmyk, kTooLarge };

// Everything that can longjmp happens in this frame, which owns no C++ object: the image
// and the decompressor belong to the caller (which destroys the decompressor).
Outcome decode_guarded(jpeg_decompress_struct* cinfo, JpegErrorJump* errors, const unsigned char* data, size_t size,
                       cv::Mat* image) {
  if (setjmp(errors->jump)) return Outcome::kLibjpegError;
  jpeg_create_decompress(cinfo);
  jpeg_mem_src(cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(cinfo, TRUE);
  if (cinfo->jpeg_color_space == JCS_CMYK || cinfo->jpeg_color_space == JCS_YCCK || cinfo->num_components == 4) {
    return Outcome::kCmyk;
  }
  if (cinfo->image_width > kMaxSide || cinfo->image_height > kMaxSide) return Outcome::kTooLarge;
  // As OpenCV 4.6's JpegDecoder for IMREAD_UNCHANGED: colour straight to B,G,R (libjpeg-turbo's
  // JCS_EXT_BGR), gray as gray; DCT and upsampling left at libjpeg's defaults (ISLOW, fancy).
  const bool color = cinfo->num_components > 1;
  cinfo->out_color_space = color ? JCS_EXT_BGR : JCS_GRAYSCALE;
  cinfo->out_color_components = color ? 3 : 1;
  jpeg_start_decompress(cinfo);
  image->create(static_cast<int>(cinfo->output_height), static_cast<int>(cinfo->output_width), color ? CV_8UC3 : CV_8UC1);
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = image->ptr(static_cast<int>(cinfo->output_scanline));
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return Outcome::kDecoded;
}

}  // namespace

cv::Mat decode_jpeg(const std::string& bytes, const std::string& file, const std::string& field) {
  if (bytes.size() < 3 || static_cast<unsigned char>(bytes[0]) != 0xFF || static_cast<unsigned char>(bytes[1]) != 0xD8) {
    throw InputError(file, field, "not a JPEG file (no SOI marker)");
  }
  jpeg_decompress_struct cinfo{};
  JpegErrorJump errors{};
  cinfo.err = jpeg_std_error(&errors.base);
  errors.base.error_exit = jump_on_jpeg_error;
  errors.base.emit_message = on_message;
  // jpeg_destroy is safe on a struct jpeg_create_decompress never reached (it is zeroed).
  struct Release {
    jpeg_decompress_struct* cinfo;
    ~Release() { jpeg_destroy_decompress(cinfo); }
  } release{&cinfo};

  cv::Mat image;
  switch (decode_guarded(&cinfo, &errors, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), &image)) {
    case Outcome::kDecoded: return image;
    case Outcome::kLibjpegError:
      throw InputError(file, field, std::string("cannot be decoded as a JPEG image: ") + errors.message);
    case Outcome::kCmyk:
      throw InputError(file, field, "a CMYK/YCCK JPEG; FORMATS.md allows colour (YCbCr/RGB) or gray JPEG only");
    case Outcome::kTooLarge:
      throw InputError(file, field, "the JPEG claims " + std::to_string(cinfo.image_width) + "x" +
                                        std::to_string(cinfo.image_height) + " pixels, over 32768 a side");
  }
  throw InternalError("decode_jpeg: unhandled outcome");
}

}  // namespace skelseg
