// Our PNG/JPEG codec (src/skelseg/io/decode_*.cpp, encode_*.cpp) against OpenCV 4.6's
// imgcodecs as the judge: the same bytes must give the same cv::Mat (type, channel order,
// every pixel) as cv::imdecode(..., IMREAD_UNCHANGED), which the pipeline used before. This
// test alone links imgcodecs. Bad and truncated bytes must be an InputError naming the file
// and field, never a crash.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstddef>
#include <cstdio>
#include <jpeglib.h>
#include <png.h>

#include <csetjmp>

#include <string>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/io/decode_image.h"
#include "skelseg/io/decode_jpeg.h"
#include "skelseg/io/decode_png.h"
#include "skelseg/io/encode_jpeg.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/io/read_image_file.h"
#include "skelseg/io/write_png_file.h"
#include "support/testing.h"

namespace {

using namespace skelseg;
using skelseg::testing::error_of;

std::string opencv_encode(const std::string& ext, const cv::Mat& m, const std::vector<int>& params = {}) {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(ext, m, buf, params));
  return std::string(buf.begin(), buf.end());
}

cv::Mat opencv_decode(const std::string& bytes) {
  const std::vector<uchar> buf(bytes.begin(), bytes.end());
  return cv::imdecode(buf, cv::IMREAD_UNCHANGED);
}

// A photo-like test image: smooth gradients (chroma upsampling matters there), sharp edges
// and noise (every DCT coefficient in play), odd sizes (partial MCUs at the borders).
cv::Mat test_image(int rows, int cols, int type, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat m(rows, cols, type);
  const int channels = CV_MAT_CN(type);
  const double top = CV_MAT_DEPTH(type) == CV_16U ? 65535.0 : 255.0;
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        double v = top * (0.5 + 0.4 * std::sin(0.07 * (x + 13 * c) + 0.05 * y * (c + 1)));
        if ((x / 9 + y / 7 + c) % 5 == 0) v = top * 0.1;  // sharp blocks
        v += rng.gaussian(top * 0.03);
        v = std::min(top, std::max(0.0, v));
        if (CV_MAT_DEPTH(type) == CV_16U) m.ptr<uint16_t>(y)[x * channels + c] = static_cast<uint16_t>(v);
        else m.ptr<uint8_t>(y)[x * channels + c] = static_cast<uint8_t>(v);
      }
    }
  }
  return m;
}

void expect_same(const cv::Mat& ours, const cv::Mat& judge, const std::string& what) {
  ASSERT_FALSE(judge.empty()) << what;
  ASSERT_EQ(ours.type(), judge.type()) << what;
  ASSERT_EQ(ours.size(), judge.size()) << what;
  EXPECT_EQ(cv::norm(ours.reshape(1), judge.reshape(1), cv::NORM_INF), 0.0) << what;
}

// A PNG written by libpng directly, in layouts OpenCV's encoder never writes. Samples are
// pseudo-random in their bit range; 16-bit samples are big-endian as the file wants them.
std::string libpng_file(int color_type, int bit_depth, int interlace, bool trns, int width, int height) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng failed writing the test file";
    return "";
  }
  png_set_write_fn(
      png, &out, [](png_structp p, png_bytep d, size_t n) { static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(d), n); },
      [](png_structp) {});
  png_set_IHDR(png, info, width, height, bit_depth, color_type, interlace, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  const int entries = 1 << std::min(bit_depth, 8);
  std::vector<png_color> palette(entries);
  std::vector<png_byte> alpha(entries);
  for (int i = 0; i < entries; ++i) {
    palette[i] = {static_cast<png_byte>(i * 37), static_cast<png_byte>(i * 91 + 5), static_cast<png_byte>(i * 53 + 9)};
    alpha[i] = static_cast<png_byte>(i * 17 + 3);
  }
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette.data(), entries);
  png_color_16 key{};
  key.gray = 40 & (entries - 1);
  key.red = 10, key.green = 20, key.blue = 30;
  if (trns) png_set_tRNS(png, info, alpha.data(), color_type == PNG_COLOR_TYPE_PALETTE ? entries : 0, &key);
  png_write_info(png, info);
  if (bit_depth < 8) png_set_packing(png);
  const int samples = color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2 : color_type == PNG_COLOR_TYPE_RGB ? 3 : 1;
  const int bytes_per_sample = bit_depth == 16 ? 2 : 1;
  std::vector<std::vector<png_byte>> rows(height, std::vector<png_byte>(width * samples * bytes_per_sample));
  uint32_t state = 12345;
  for (auto& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) {
      state = state * 1103515245u + 12345u;
      row[i] = static_cast<png_byte>(state >> 16);
      if (bit_depth < 8) row[i] &= static_cast<png_byte>(entries - 1);
      if (i % 7 == 0 && bit_depth == 8 && color_type != PNG_COLOR_TYPE_PALETTE) row[i] = 40;  // hits the tRNS key
    }
  }
  std::vector<png_bytep> pointers;
  for (auto& row : rows) pointers.push_back(row.data());
  png_write_image(png, pointers.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// A colour JPEG with the luma's horizontal sampling factor h (1: 4:4:4, 2: 4:2:2), or a CMYK
// one: layouts OpenCV's encoder does not choose. Test inputs only: libjpeg's default error
// handler (exit) is fine here.
std::string libjpeg_compress(const cv::Mat& image, J_COLOR_SPACE space, int components, int h_samp) {
  jpeg_compress_struct cinfo{};
  jpeg_error_mgr errors{};
  cinfo.err = jpeg_std_error(&errors);
  jpeg_create_compress(&cinfo);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&cinfo, &buffer, &size);
  cinfo.image_width = image.cols;
  cinfo.image_height = image.rows;
  cinfo.input_components = components;
  cinfo.in_color_space = space;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, 90, TRUE);
  if (h_samp > 0) {
    cinfo.comp_info[0].h_samp_factor = h_samp;
    cinfo.comp_info[0].v_samp_factor = 1;
  }
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image.ptr(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  std::string out(reinterpret_cast<char*>(buffer), size);
  std::free(buffer);
  return out;
}

std::string libjpeg_file(const cv::Mat& bgr, int h_samp) { return libjpeg_compress(bgr, JCS_EXT_BGR, 3, h_samp); }

std::string libjpeg_cmyk_file() {
  return libjpeg_compress(cv::Mat(8, 8, CV_8UC4, cv::Scalar(10, 20, 30, 40)), JCS_CMYK, 4, 0);
}

TEST(DecodeImage, PngMatchesOpenCvForEveryLayoutTheScansUse) {
  for (int type : {CV_8UC3, CV_8UC1, CV_16UC1, CV_8UC4, CV_16UC3}) {
    for (auto [rows, cols] : {std::pair{48, 64}, {23, 37}, {1, 1}}) {
      const cv::Mat image = test_image(rows, cols, type, 7 + type);
      const std::string what = "type " + std::to_string(type) + " " + std::to_string(cols) + "x" + std::to_string(rows);
      for (int level : {-1, 0, 9}) {
        std::vector<int> params;
        if (level >= 0) params = {cv::IMWRITE_PNG_COMPRESSION, level};
        const std::string bytes = opencv_encode(".png", image, params);
        const cv::Mat ours = decode_png(bytes, "f.png", "");
        expect_same(ours, opencv_decode(bytes), what + " level " + std::to_string(level));
        expect_same(ours, image, what + " (lossless)");
        expect_same(decode_image(bytes, "f.png", ""), ours, what + " via decode_image");
      }
    }
  }
}

TEST(DecodeImage, EncodePngRoundTripsAndOpenCvReadsTheSamePixels) {
  for (int type : {CV_8UC3, CV_8UC1, CV_16UC1, CV_8UC4}) {
    const cv::Mat image = test_image(31, 45, type, 99);
    for (int level : {-1, 1, 3, 9}) {
      PngEncodeOptions o;
      o.compression_level = level;
      const std::string bytes = encode_png(image, o);
      const std::string what = "type " + std::to_string(type) + " level " + std::to_string(level);
      expect_same(decode_png(bytes, "f.png", ""), image, what);
      expect_same(opencv_decode(bytes), image, what + " (OpenCV reads it)");
    }
  }
  // A non-continuous ROI is encoded row by row.
  const cv::Mat big = test_image(40, 50, CV_8UC3, 5);
  const cv::Mat roi = big(cv::Rect(3, 4, 20, 10));
  expect_same(decode_png(encode_png(roi), "roi.png", ""), roi, "roi");
  EXPECT_THROW(encode_png(cv::Mat()), InternalError);
  EXPECT_THROW(encode_png(cv::Mat(2, 2, CV_32FC1, cv::Scalar(0))), InternalError);
  PngEncodeOptions bad;
  bad.compression_level = 10;
  EXPECT_THROW(encode_png(cv::Mat(1, 1, CV_8UC1, cv::Scalar(1)), bad), InternalError);
}

TEST(DecodeImage, PngPaletteGrayAlphaAndLowBitDepthsAsOpenCv) {
  // OpenCV cannot write these; libpng can. Palette with and without tRNS, gray + alpha,
  // 1/2/4-bit gray, and an interlaced file.
  struct Case {
    int color_type, bit_depth, interlace;
    bool trns;
  };
  for (const Case c : {Case{PNG_COLOR_TYPE_PALETTE, 8, PNG_INTERLACE_NONE, false},
                       Case{PNG_COLOR_TYPE_PALETTE, 4, PNG_INTERLACE_NONE, true},
                       Case{PNG_COLOR_TYPE_GRAY_ALPHA, 8, PNG_INTERLACE_NONE, false},
                       Case{PNG_COLOR_TYPE_GRAY_ALPHA, 16, PNG_INTERLACE_NONE, false},
                       Case{PNG_COLOR_TYPE_GRAY, 1, PNG_INTERLACE_NONE, false},
                       Case{PNG_COLOR_TYPE_GRAY, 2, PNG_INTERLACE_NONE, false},
                       Case{PNG_COLOR_TYPE_GRAY, 4, PNG_INTERLACE_NONE, false},
                       Case{PNG_COLOR_TYPE_GRAY, 8, PNG_INTERLACE_NONE, true},
                       Case{PNG_COLOR_TYPE_RGB, 8, PNG_INTERLACE_NONE, true},
                       Case{PNG_COLOR_TYPE_RGB, 8, PNG_INTERLACE_ADAM7, false},
                       Case{PNG_COLOR_TYPE_GRAY, 16, PNG_INTERLACE_ADAM7, false}}) {
    const std::string bytes = libpng_file(c.color_type, c.bit_depth, c.interlace, c.trns, 19, 13);
    const std::string what = "color type " + std::to_string(c.color_type) + " depth " + std::to_string(c.bit_depth) +
                             (c.trns ? " tRNS" : "") + (c.interlace ? " interlaced" : "");
    expect_same(decode_png(bytes, "f.png", ""), opencv_decode(bytes), what);
  }
}

TEST(DecodeImage, JpegMatchesOpenCvPixelForPixel) {
  std::vector<std::pair<std::string, std::string>> files;
  for (auto [rows, cols] : {std::pair{48, 64}, {23, 37}, {1, 1}, {17, 250}}) {
    const std::string size = std::to_string(cols) + "x" + std::to_string(rows);
    const cv::Mat color = test_image(rows, cols, CV_8UC3, 11), gray = test_image(rows, cols, CV_8UC1, 12);
    files.push_back({"opencv colour q95 4:2:0 " + size, opencv_encode(".jpg", color)});
    files.push_back({"opencv colour q60 progressive " + size,
                     opencv_encode(".jpg", color, {cv::IMWRITE_JPEG_QUALITY, 60, cv::IMWRITE_JPEG_PROGRESSIVE, 1})});
    files.push_back({"opencv colour restart intervals " + size,
                     opencv_encode(".jpg", color, {cv::IMWRITE_JPEG_RST_INTERVAL, 2})});
    files.push_back({"opencv gray " + size, opencv_encode(".jpg", gray)});
    files.push_back({"ours colour " + size, encode_jpeg(color)});
    files.push_back({"ours gray q30 " + size, encode_jpeg(gray, JpegEncodeOptions{30})});
    files.push_back({"4:4:4 " + size, libjpeg_file(color, 1)});
    files.push_back({"4:2:2 " + size, libjpeg_file(color, 2)});
  }
  for (const auto& [what, bytes] : files) {
    const cv::Mat ours = decode_jpeg(bytes, "f.jpg", "");
    expect_same(ours, opencv_decode(bytes), what);
    expect_same(decode_image(bytes, "f.jpg", ""), ours, what + " via decode_image");
  }
  // Our encoder loses no more than OpenCV's at the same quality (95, 4:2:0), and not nothing.
  const cv::Mat color = test_image(48, 64, CV_8UC3, 11);
  const double ours = cv::norm(decode_jpeg(encode_jpeg(color), "f.jpg", ""), color, cv::NORM_L1);
  const double judge = cv::norm(opencv_decode(opencv_encode(".jpg", color)), color, cv::NORM_L1);
  EXPECT_GT(ours, 0.0);
  EXPECT_LE(ours, 1.05 * judge) << ours / color.total() << " vs " << judge / color.total() << " per pixel";
}

// Some cameras leave stray bytes between a JPEG's segments: libjpeg warns and reads on
// (JWRN_EXTRANEOUS_DATA), OpenCV read such files, and so do we, with the same pixels.
TEST(DecodeImage, JpegWithStrayBytesBetweenSegmentsReadsAsOpenCv) {
  const std::string clean = encode_jpeg(test_image(23, 37, CV_8UC3, 5));
  const size_t dqt = clean.find("\xFF\xDB", 2);  // the first quantisation table
  ASSERT_NE(dqt, std::string::npos);
  const std::string stray = clean.substr(0, dqt) + std::string("\x00\x17\x2a", 3) + clean.substr(dqt);
  expect_same(decode_jpeg(stray, "f.jpg", ""), decode_jpeg(clean, "f.jpg", ""), "stray bytes");
  expect_same(decode_jpeg(stray, "f.jpg", ""), opencv_decode(stray), "stray bytes vs OpenCV");
}

TEST(DecodeImage, TruncatedPngAndJpegAreInputErrorsAtEveryLength) {
  const std::string png = encode_png(test_image(9, 14, CV_8UC3, 3));
  const std::string depth = encode_png(test_image(9, 14, CV_16UC1, 4));
  const std::string jpg = encode_jpeg(test_image(20, 30, CV_8UC3, 5));
  for (const std::string* bytes : {&png, &depth, &jpg}) {
    for (size_t n = 0; n < bytes->size(); ++n) {
      const std::string cut = bytes->substr(0, n);
      const std::string e = error_of([&] { decode_image(cut, "depth/000003.png", "frame 3"); });
      EXPECT_EQ(e.rfind("depth/000003.png:frame 3: ", 0), 0u) << "cut at " << n << " of " << bytes->size() << ": " << e;
    }
  }
  EXPECT_NE(error_of([&] { decode_jpeg(jpg.substr(0, jpg.size() / 2), "c.jpg", "frame 1"); }).find("JPEG"),
            std::string::npos);
  EXPECT_NE(error_of([&] { decode_png(png.substr(0, png.size() - 5), "d.png", "frame 1"); }).find("PNG"),
            std::string::npos);
}

TEST(DecodeImage, CorruptBytesNeverCrash) {
  // Any flipped byte: an InputError or an image of the file's size, nothing else.
  const std::string png = encode_png(test_image(9, 14, CV_8UC4, 6));
  const std::string jpg = opencv_encode(".jpg", test_image(20, 30, CV_8UC3, 7));
  int refused = 0;
  for (const std::string* bytes : {&png, &jpg}) {
    for (size_t i = 0; i < bytes->size(); ++i) {
      for (unsigned char flip : {0x01, 0x80, 0xFF}) {
        std::string bad = *bytes;
        bad[i] = static_cast<char>(bad[i] ^ flip);
        try {
          const cv::Mat m = decode_image(bad, "f", "frame 0");
          EXPECT_FALSE(m.empty());
        } catch (const InputError& e) {
          ++refused;
          EXPECT_EQ(std::string(e.what()).rfind("f:frame 0: ", 0), 0u) << e.what();
        }
      }
    }
  }
  EXPECT_GT(refused, 100);  // the PNG's CRCs alone catch nearly every flip
}

TEST(DecodeImage, OtherFormatsAndCmykAreRefused) {
  const cv::Mat m = test_image(5, 6, CV_8UC3, 8);
  for (const char* ext : {".bmp", ".tiff", ".webp"}) {
    if (!cv::haveImageWriter(ext)) continue;
    EXPECT_NE(error_of([&] { decode_image(opencv_encode(ext, m), "x.img", "frame 2"); })
                  .find("x.img:frame 2: neither a PNG nor a JPEG"),
              std::string::npos)
        << ext;
  }
  EXPECT_NE(error_of([&] { decode_image("", "x.img", ""); }).find("neither a PNG nor a JPEG"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_png(encode_jpeg(m), "x.png", ""); }).find("not a PNG"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_jpeg(encode_png(m), "x.jpg", ""); }).find("not a JPEG"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_jpeg(libjpeg_cmyk_file(), "k.jpg", "frame 4"); }).find("k.jpg:frame 4: a CMYK"),
            std::string::npos);
}

TEST(DecodeImage, FilesWrittenAndReadBack) {
  skelseg::testing::ScratchDir dir("decode_image");
  const cv::Mat depth = test_image(12, 16, CV_16UC1, 9);
  write_png_file(dir.path() / "d.png", depth);
  expect_same(read_image_file(dir.path() / "d.png"), depth, "depth file");
  expect_same(opencv_decode(skelseg::testing::read_text(dir.path() / "d.png")), depth, "depth file (OpenCV)");
  EXPECT_NE(error_of([&] { read_image_file(dir.path() / "missing.png", "frame 0"); }).find("does not exist"),
            std::string::npos);
  EXPECT_THROW(write_png_file(dir.path() / "no" / "such" / "d.png", depth), InternalError);
}

}  // namespace
