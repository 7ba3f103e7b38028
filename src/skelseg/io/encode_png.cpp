#include "skelseg/io/encode_png.h"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/io/png_error_text.h"

namespace skelseg {

namespace {

struct Sink {
  std::string* bytes;
  PngErrorText error;
};

void write_to_string(png_structp png, png_bytep data, size_t length) {
  auto* sink = static_cast<Sink*>(png_get_io_ptr(png));
  bool appended = true;
  try {
    sink->bytes->append(reinterpret_cast<const char*>(data), length);
  } catch (...) {  // no C++ exception may cross libpng's C frames
    appended = false;
  }
  if (!appended) png_error(png, "out of memory for the PNG bytes");
}

void flush_nothing(png_structp) {}

// Everything that can longjmp happens in this frame, which owns no C++ object (the rows and
// the libpng structs belong to the caller). Returns false on a libpng error.
bool encode_guarded(png_structp png, png_infop info, Sink* sink, const cv::Mat* image, std::vector<png_bytep>* rows,
                    int level) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, sink, write_to_string, flush_nothing);
  const int channels = image->channels();
  const int color_type = channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image->cols), static_cast<png_uint_32>(image->rows),
               image->depth() == CV_16U ? 16 : 8, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  // OpenCV 4.6's PngEncoder: by default level 1 with the SUB filter and the RLE strategy
  // (fast); an explicit level keeps libpng's adaptive filters and zlib's default strategy.
  if (level < 0) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
  } else {
    png_set_compression_level(png, level);
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
  }
  png_write_info(png, info);
  if (channels > 1) png_set_bgr(png);
  if (image->depth() == CV_16U && host_is_little_endian()) png_set_swap(png);
  for (int y = 0; y < image->rows; ++y) (*rows)[static_cast<size_t>(y)] = const_cast<png_bytep>(image->ptr(y));
  png_write_image(png, rows->data());
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

std::string encode_png(const cv::Mat& image, const PngEncodeOptions& options) {
  const int type = image.type();
  if (image.empty() || (type != CV_8UC1 && type != CV_8UC3 && type != CV_8UC4 && type != CV_16UC1)) {
    throw InternalError("encode_png: needs a non-empty CV_8UC1, CV_8UC3, CV_8UC4 or CV_16UC1 image, got type " +
                        std::to_string(type) + (image.empty() ? " (empty)" : ""));
  }
  if (options.compression_level < -1 || options.compression_level > 9) {
    throw InternalError("encode_png: compression_level " + std::to_string(options.compression_level) +
                        " is outside -1..9");
  }
  std::string bytes;
  Sink sink{&bytes, {}};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink.error, keep_png_error_and_jump, ignore_png_warning);
  if (png == nullptr) throw InternalError("encode_png: libpng cannot allocate an encoder");
  png_infop info = png_create_info_struct(png);
  struct Release {
    png_structp* png;
    png_infop* info;
    ~Release() { png_destroy_write_struct(png, info); }
  } release{&png, &info};
  if (info == nullptr) throw InternalError("encode_png: libpng cannot allocate an encoder");
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  if (!encode_guarded(png, info, &sink, &image, &rows, options.compression_level)) {
    throw InternalError(std::string("encode_png: libpng failed: ") + sink.error.message);
  }
  return bytes;
}

}  // namespace skelseg
