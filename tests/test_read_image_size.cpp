// read_image_size: the size PNG and JPEG headers claim, against what OpenCV writes and
// decodes; nullopt for other formats and broken headers.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "skelseg/io/read_image_size.h"
#include "support/testing.h"

using namespace skelseg;
using namespace skelseg::testing;

TEST(ReadImageSize, PngAndJpegHeadersGiveTheEncodedSize) {
  ScratchDir dir("read_image_size");
  struct Case {
    const char* file;
    int type, width, height;
    std::vector<int> params;
  };
  const std::vector<Case> cases = {{"depth.png", CV_16UC1, 173, 61, {}},
                                   {"color.png", CV_8UC3, 640, 480, {}},
                                   {"gray.jpg", CV_8UC1, 33, 1001, {}},
                                   {"color.jpg", CV_8UC3, 320, 240, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}},
                                   {"color_q.jpg", CV_8UC3, 1, 1, {cv::IMWRITE_JPEG_QUALITY, 20}}};
  for (const Case& c : cases) {
    cv::Mat m(c.height, c.width, c.type);
    cv::randu(m, 0, 255);
    ASSERT_TRUE(cv::imwrite((dir / c.file).string(), m, c.params)) << c.file;
    const std::optional<ImageSize> size = read_image_size(dir / c.file);
    ASSERT_TRUE(size.has_value()) << c.file;
    EXPECT_EQ(size->width, c.width) << c.file;
    EXPECT_EQ(size->height, c.height) << c.file;
  }
  cv::Mat bmp(7, 9, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(cv::imwrite((dir / "other.bmp").string(), bmp));
  EXPECT_FALSE(read_image_size(dir / "other.bmp").has_value());
  write_text(dir / "short.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16));
  EXPECT_FALSE(read_image_size(dir / "short.png").has_value());
  write_text(dir / "cut.jpg", std::string("\xff\xd8\xff\xe0\x00\x10JFIF", 10));
  EXPECT_FALSE(read_image_size(dir / "cut.jpg").has_value());
  EXPECT_FALSE(read_image_size(dir / "missing.png").has_value());
}
