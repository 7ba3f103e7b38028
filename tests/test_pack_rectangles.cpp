// pack_rectangles against its contract: every rectangle inside the atlas, none
// overlapping, nullopt exactly when one cannot fit, the same answer every time.
#include "skelseg/texture/pack_rectangles.h"

#include <gtest/gtest.h>

#include <random>

namespace skelseg {
namespace {

bool overlap(const Eigen::Vector2i& a, const Eigen::Vector2i& sa, const Eigen::Vector2i& b, const Eigen::Vector2i& sb) {
  return a.x() < b.x() + sb.x() && b.x() < a.x() + sa.x() && a.y() < b.y() + sb.y() && b.y() < a.y() + sa.y();
}

TEST(PackRectangles, ManyRandomRectanglesNeverOverlapAndStayInside) {
  std::mt19937 random(3);
  std::uniform_int_distribution<int> side(1, 60);
  std::vector<Eigen::Vector2i> sizes;
  for (int i = 0; i < 400; ++i) sizes.emplace_back(side(random), side(random));
  const auto corners = pack_rectangles(sizes, 1024);
  ASSERT_TRUE(corners.has_value());
  ASSERT_EQ(corners->size(), sizes.size());
  for (size_t i = 0; i < sizes.size(); ++i) {
    const Eigen::Vector2i c = (*corners)[i];
    EXPECT_GE(c.minCoeff(), 0);
    EXPECT_LE(c.x() + sizes[i].x(), 1024);
    EXPECT_LE(c.y() + sizes[i].y(), 1024);
    for (size_t j = 0; j < i; ++j) ASSERT_FALSE(overlap(c, sizes[i], (*corners)[j], sizes[j])) << i << " and " << j;
  }
  EXPECT_EQ(*corners, *pack_rectangles(sizes, 1024));
}

TEST(PackRectangles, TooMuchOrTooLargeDoesNotFit) {
  EXPECT_FALSE(pack_rectangles({Eigen::Vector2i(65, 1)}, 64).has_value());
  // 17 squares of a quarter of the atlas's area each cannot fit; 4 can, exactly.
  EXPECT_TRUE(pack_rectangles(std::vector<Eigen::Vector2i>(4, Eigen::Vector2i(32, 32)), 64).has_value());
  EXPECT_FALSE(pack_rectangles(std::vector<Eigen::Vector2i>(5, Eigen::Vector2i(32, 32)), 64).has_value());
  EXPECT_TRUE(pack_rectangles({}, 64).has_value());
}

}  // namespace
}  // namespace skelseg
