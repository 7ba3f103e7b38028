// level_chart_seams against the quadratic it minimises: two charts that see one colour
// with an exposure step between them meet at their seam after levelling; fixed nodes keep
// their offsets and pull the free ones; nothing moves without a seam.
#include "skelseg/texture/level_chart_seams.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace skelseg {
namespace {

// Two charts, each a chain of `n` nodes; node 0 of both is one vertex (a seam). Chart B
// sees everything 30 units brighter.
struct TwoCharts {
  std::vector<Eigen::Vector3f> sample;
  std::vector<std::pair<int32_t, int32_t>> seams, edges;
};

TwoCharts two_charts(int n) {
  TwoCharts c;
  for (int i = 0; i < n; ++i) c.sample.emplace_back(100 + i, 50, 20);
  for (int i = 0; i < n; ++i) c.sample.emplace_back(130 + i, 80, 50);
  c.seams.emplace_back(0, n);
  for (int i = 0; i + 1 < n; ++i) {
    c.edges.emplace_back(i, i + 1);
    c.edges.emplace_back(n + i, n + i + 1);
  }
  return c;
}

TEST(LevelChartSeams, AnExposureStepIsLevelledAcrossTheSeam) {
  const TwoCharts c = two_charts(20);
  const auto g = level_chart_seams(c.sample, c.seams, c.edges);
  const Eigen::Vector3f a = c.sample[0] + g[0], b = c.sample[20] + g[20];
  EXPECT_LT((a - b).norm(), 1.0f) << "before: " << (c.sample[0] - c.sample[20]).norm();
  // The step is shared and spread over each chart almost evenly (smoothness >> seam).
  EXPECT_NEAR(g[0].x(), 15.0f, 1.0f);
  EXPECT_NEAR(g[20].x(), -15.0f, 1.0f);
  EXPECT_NEAR(g[19].x(), g[0].x(), 1.0f);
}

TEST(LevelChartSeams, FixedNodesStayAndPullTheFreeOnes) {
  const TwoCharts c = two_charts(10);
  std::vector<uint8_t> fixed(c.sample.size(), 0);
  std::vector<Eigen::Vector3f> given(c.sample.size(), Eigen::Vector3f::Zero());
  for (int i = 0; i < 10; ++i) fixed[size_t(i)] = 1;  // chart A is fixed at offset 0
  const auto g = level_chart_seams(c.sample, c.seams, c.edges, {}, &fixed, &given);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(g[size_t(i)], Eigen::Vector3f::Zero());
  EXPECT_LT((c.sample[0] - (c.sample[10] + g[10])).norm(), 0.5f);  // B came down to A
}

TEST(LevelChartSeams, NoSeamNoOffsetAndBadIndicesAreCallerBugs) {
  const TwoCharts c = two_charts(5);
  for (const Eigen::Vector3f& g : level_chart_seams(c.sample, {}, c.edges)) EXPECT_EQ(g, Eigen::Vector3f::Zero());
  EXPECT_THROW(level_chart_seams(c.sample, {{0, 99}}, c.edges), std::invalid_argument);
}

}  // namespace
}  // namespace skelseg
