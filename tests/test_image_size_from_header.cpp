// image_size_from_header against images OpenCV writes (their true size), and load_frame's
// use of it: a frame whose header claims another size than the intrinsics is refused
// before decoding (no allocation of the claimed size), and non-PNG/JPEG files are refused.
#include "skelseg/io/image_size_from_header.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>


#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/encode_jpeg.h"
#include "skelseg/io/encode_png.h"
#include "support/testing.h"

namespace {

using skelseg::image_size_from_header;
using skelseg::testing::error_of;

// PNG and JPEG by our encoders; TIFF and BMP as their first bytes (the signature is all
// image_size_from_header looks at before refusing them).
std::string encoded(const std::string& ext, const cv::Mat& m) {
  if (ext == ".png") return skelseg::encode_png(m);
  if (ext == ".jpg") return skelseg::encode_jpeg(m);
  if (ext == ".tiff") return std::string("II*\0\x08\0\0\0", 8) + std::string(64, '\0');
  if (ext == ".bmp") return std::string("BM\x46\0\0\0\0\0\0\0\x36\0\0\0", 14) + std::string(64, '\0');
  ADD_FAILURE() << "no test encoder for " << ext;
  return "";
}

TEST(ImageSizeFromHeader, ReadsPngAndJpegSizes) {
  for (auto [w, h] : {std::pair{4, 3}, {640, 480}, {1, 1}, {1023, 77}}) {
    EXPECT_EQ(image_size_from_header(encoded(".png", cv::Mat(h, w, CV_16UC1, cv::Scalar(7))), "f", ""),
              cv::Size(w, h));
    EXPECT_EQ(image_size_from_header(encoded(".png", cv::Mat(h, w, CV_8UC3, cv::Scalar(1, 2, 3))), "f", ""),
              cv::Size(w, h));
    EXPECT_EQ(image_size_from_header(encoded(".jpg", cv::Mat(h, w, CV_8UC3, cv::Scalar(1, 2, 3))), "f", ""),
              cv::Size(w, h));
    EXPECT_EQ(image_size_from_header(encoded(".jpg", cv::Mat(h, w, CV_8UC1, cv::Scalar(9))), "f", ""),
              cv::Size(w, h));
  }
}

TEST(ImageSizeFromHeader, RefusesOtherFormatsAndTruncatedHeaders) {
  const cv::Mat m(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_NE(error_of([&] { image_size_from_header(encoded(".tiff", m), "x.png", "frame 2"); })
                .find("x.png:frame 2: cannot be decoded as an image: not a PNG or JPEG file"),
            std::string::npos);
  EXPECT_NE(error_of([&] { image_size_from_header(encoded(".bmp", m), "x.png", ""); }).find("not a PNG or JPEG"),
            std::string::npos);
  const std::string png = encoded(".png", m), jpg = encoded(".jpg", m);
  EXPECT_NE(error_of([&] { image_size_from_header(png.substr(0, 20), "p", ""); }).find("IHDR"), std::string::npos);
  EXPECT_NE(error_of([&] { image_size_from_header(jpg.substr(0, 40), "j", ""); }).find("JPEG"), std::string::npos);
  EXPECT_NE(error_of([&] { image_size_from_header("", "e", ""); }).find("not a PNG or JPEG"), std::string::npos);
}

// A JPEG whose frame header claims 30000x30000 (2.7 GB decoded) but holds 4x3 pixels' data.
std::string jpeg_claiming(int width, int height) {
  std::string jpg = encoded(".jpg", cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  for (size_t i = 2; i + 9 < jpg.size(); ++i) {
    if (static_cast<uint8_t>(jpg[i]) == 0xFF && static_cast<uint8_t>(jpg[i + 1]) == 0xC0) {
      jpg[i + 5] = static_cast<char>(height >> 8), jpg[i + 6] = static_cast<char>(height & 0xFF);
      jpg[i + 7] = static_cast<char>(width >> 8), jpg[i + 8] = static_cast<char>(width & 0xFF);
      return jpg;
    }
  }
  ADD_FAILURE() << "no SOF0 in OpenCV's JPEG";
  return jpg;
}

TEST(ImageSizeFromHeader, LoadFrameRefusesAClaimedSizeBeforeDecoding) {
  skelseg::testing::ScratchDir dir("image_header");
  skelseg::Scan scan;
  scan.depth_intrinsics = {4, 3, 5, 5, 1.5, 1, {}};
  scan.color_intrinsics = scan.depth_intrinsics;
  skelseg::ScanFrame frame;
  frame.depth = dir / "d.png";
  frame.color = dir / "c.jpg";
  skelseg::testing::write_text(frame.depth, encoded(".png", cv::Mat(3, 4, CV_16UC1, cv::Scalar(500))));
  skelseg::testing::write_text(frame.color, jpeg_claiming(30000, 30000));
  scan.frames.push_back(frame);
  EXPECT_EQ(skelseg::load_depth(scan, 0).size(), cv::Size(4, 3));
  EXPECT_NE(error_of([&] { skelseg::load_color(scan, 0); })
                .find("c.jpg:frame 0: expected 4x3 pixels (color_intrinsics), got 30000x30000"),
            std::string::npos);
#ifndef SKELSEG_SANITIZER_BUILD  // sanitizers reserve terabytes of address space themselves
  // In a child limited to 512 MB of address space: decoding the claimed size would fail.
  pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    rlimit limit{512u << 20, 512u << 20};
    ::setrlimit(RLIMIT_AS, &limit);
    try {
      skelseg::load_color(scan, 0);
    } catch (const skelseg::InputError&) {
      ::_exit(0);
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(1);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
#endif
}

}  // namespace
