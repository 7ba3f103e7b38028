#include "skelseg/io/decode_png.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/io/png_error_text.h"

namespace skelseg {

namespace {

constexpr png_uint_32 kMaxSide = 1u << 15;

struct MemorySource {
  const unsigned char* data;
  size_t size;
  size_t offset;
};

void read_from_memory(png_structp png, png_bytep out, size_t length) {
  auto* source = static_cast<MemorySource*>(png_get_io_ptr(png));
  if (length > source->size - source->offset) png_error(png, "the data ends early (truncated file)");
  std::memcpy(out, source->data + source->offset, length);
  source->offset += length;
}

// The output type OpenCV 4.6's PngDecoder::readHeader picks for IMREAD_UNCHANGED.
int output_type(png_structp png, png_infop info) {
  const int color_type = png_get_color_type(png, info);
  int channels = 1;
  if (color_type == PNG_COLOR_TYPE_RGB || color_type == PNG_COLOR_TYPE_PALETTE) {
    channels = png_get_valid(png, info, PNG_INFO_tRNS) ? 4 : 3;
  } else if (color_type == PNG_COLOR_TYPE_GRAY_ALPHA || color_type == PNG_COLOR_TYPE_RGB_ALPHA) {
    channels = 4;
  }
  return CV_MAKETYPE(png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U, channels);
}

// Everything that can longjmp happens in this frame, which owns no C++ object: the image
// and the row pointers belong to the caller, as do the libpng structs (destroyed by it).
// Returns kLibpngError when libpng reported an error (its reason is in the PngErrorText).
enum class Outcome { kDecoded, kLibpngError, kLayoutBug };

Outcome decode_guarded(png_structp png, png_infop info, MemorySource* source, cv::Mat* image,
                    std::vector<png_bytep>* rows) {
  if (setjmp(png_jmpbuf(png))) return Outcome::kLibpngError;
  png_set_read_fn(png, source, read_from_memory);
  png_set_user_limits(png, kMaxSide, kMaxSide);
  png_read_info(png, info);

  const int type = output_type(png, info);
  const int color_type = png_get_color_type(png, info);
  if (CV_MAT_DEPTH(type) == CV_16U && host_is_little_endian()) png_set_swap(png);
  if (CV_MAT_CN(type) < 4) png_set_strip_alpha(png);
  else png_set_tRNS_to_alpha(png);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0 && png_get_bit_depth(png, info) < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  if (color_type & PNG_COLOR_MASK_COLOR) png_set_bgr(png);
  else if (CV_MAT_CN(type) > 1) png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);

  const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
  image->create(static_cast<int>(height), static_cast<int>(width), type);
  if (png_get_rowbytes(png, info) != image->cols * image->elemSize()) {
    return Outcome::kLayoutBug;
  }
  rows->resize(height);
  for (png_uint_32 y = 0; y < height; ++y) (*rows)[y] = image->ptr(static_cast<int>(y));
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  return Outcome::kDecoded;
}

}  // namespace

cv::Mat decode_png(const std::string& bytes, const std::string& file, const std::string& field) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 8 || png_sig_cmp(data, 0, 8) != 0) {
    throw InputError(file, field, "not a PNG file (no PNG signature)");
  }
  PngErrorText text{};
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &text, keep_png_error_and_jump, ignore_png_warning);
  if (png == nullptr) throw InternalError("decode_png: libpng cannot allocate a decoder");
  png_infop info = png_create_info_struct(png);
  struct Release {
    png_structp* png;
    png_infop* info;
    ~Release() { png_destroy_read_struct(png, info, nullptr); }
  } release{&png, &info};
  if (info == nullptr) throw InternalError("decode_png: libpng cannot allocate a decoder");

  MemorySource source{data, bytes.size(), 0};
  cv::Mat image;
  std::vector<png_bytep> rows;
  const Outcome outcome = decode_guarded(png, info, &source, &image, &rows);
  if (outcome == Outcome::kLibpngError) {
    throw InputError(file, field, std::string("cannot be decoded as a PNG image: ") + text.message);
  }
  if (outcome == Outcome::kLayoutBug) {
    throw InternalError("decode_png: libpng's row size does not match the " + std::to_string(image.cols) +
                        "-pixel row of type " + std::to_string(image.type()) + " (" + file + ")");
  }
  return image;
}

}  // namespace skelseg
