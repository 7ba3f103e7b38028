// A deliberately broken GoogleTest executable (not part of CTest's list), run by
// tests/test_skip_accounting.cpp through ctest to prove that a failed SetUpTestSuite or
// global environment is a failure in CTest, and that a real skip is still a skip.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace {

class BrokenSetUp : public testing::Test {
 protected:
  static void SetUpTestSuite() { FAIL() << "probe: the suite's fixture could not be built"; }
};
TEST_F(BrokenSetUp, NeverRuns) { SUCCEED(); }

class ThrowingSetUp : public testing::Test {
 protected:
  static void SetUpTestSuite() { throw std::runtime_error("probe: SetUpTestSuite threw"); }
};
TEST_F(ThrowingSetUp, NeverRuns) { SUCCEED(); }

TEST(RealSkip, Skipped) { GTEST_SKIP() << "probe: a tool is missing"; }
TEST(Passing, Passes) { EXPECT_EQ(1 + 1, 2); }

class BrokenEnvironment : public testing::Environment {
  void SetUp() override { FAIL() << "probe: the global environment failed"; }
};
// Only when asked: the other probes need a working environment.
const bool environment_added = [] {
  if (std::getenv("SKELSEG_PROBE_BROKEN_ENVIRONMENT")) testing::AddGlobalTestEnvironment(new BrokenEnvironment);
  return true;
}();

}  // namespace
