// The test executables' main(): GoogleTest's, with a result printer that keeps CTest
// honest about skips.
//
// Why: when SetUpTestSuite (or a global Environment's SetUp) fails, GoogleTest marks every
// test of the suite "skipped" and prints "[  SKIPPED ]" for each (exit code 1).
// gtest_discover_tests gives every test SKIP_REGULAR_EXPRESSION "\[  SKIPPED \]", and a
// matching output makes CTest report "Skipped" whatever the exit code: a broken suite
// passed CI. This printer wraps GoogleTest's own: a test "skipped" because its suite's or
// the environment's set-up failed is printed as "[  FAILED  ] ... not run", and the final
// summary of such a run never contains "[  SKIPPED ]", so CTest sees only the non-zero
// exit code: Failed. A test that skips on purpose (GTEST_SKIP, in the test or in a
// SetUpTestSuite that skipped without failing) prints exactly as before, with its reason,
// and CTest shows it as Skipped. tests/test_skip_accounting.cpp checks both through ctest.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

using testing::TestEventListener;
using testing::TestInfo;
using testing::UnitTest;

class SetUpFailureAwarePrinter : public TestEventListener {
 public:
  explicit SetUpFailureAwarePrinter(TestEventListener* inner) : inner_(inner) {}

  void OnTestProgramStart(const UnitTest& u) override { inner_->OnTestProgramStart(u); }
  void OnTestIterationStart(const UnitTest& u, int i) override { inner_->OnTestIterationStart(u, i); }
  void OnEnvironmentsSetUpStart(const UnitTest& u) override { inner_->OnEnvironmentsSetUpStart(u); }
  void OnEnvironmentsSetUpEnd(const UnitTest& u) override { inner_->OnEnvironmentsSetUpEnd(u); }
  void OnTestSuiteStart(const testing::TestSuite& s) override { inner_->OnTestSuiteStart(s); }
  void OnTestStart(const TestInfo& t) override { inner_->OnTestStart(t); }
  void OnTestPartResult(const testing::TestPartResult& r) override { inner_->OnTestPartResult(r); }
  void OnTestSuiteEnd(const testing::TestSuite& s) override { inner_->OnTestSuiteEnd(s); }
  void OnEnvironmentsTearDownStart(const UnitTest& u) override { inner_->OnEnvironmentsTearDownStart(u); }
  void OnEnvironmentsTearDownEnd(const UnitTest& u) override { inner_->OnEnvironmentsTearDownEnd(u); }
  void OnTestProgramEnd(const UnitTest& u) override { inner_->OnTestProgramEnd(u); }

  void OnTestEnd(const TestInfo& info) override {
    const char* why = set_up_failure(info);
    if (!why) {
      inner_->OnTestEnd(info);
      return;
    }
    const std::string name = std::string(info.test_suite_name()) + "." + info.name();
    std::printf("[  FAILED  ] %s not run: %s failed (this is not a skip)\n", name.c_str(), why);
    std::fflush(stdout);
    not_run_.push_back(name);
  }

  void OnTestIterationEnd(const UnitTest& unit, int iteration) override {
    if (not_run_.empty()) {
      inner_->OnTestIterationEnd(unit, iteration);
      return;
    }
    // GoogleTest's summary would list the not-run tests under "[  SKIPPED ]": our own.
    std::printf("[==========] %d tests from %d test suites ran.\n", unit.test_to_run_count(),
                unit.test_suite_to_run_count());
    std::printf("[  PASSED  ] %d tests.\n", unit.successful_test_count());
    std::vector<std::string> failed = not_run_, skipped;
    for (int s = 0; s < unit.total_test_suite_count(); ++s) {
      const testing::TestSuite& suite = *unit.GetTestSuite(s);
      for (int t = 0; t < suite.total_test_count(); ++t) {
        const TestInfo& info = *suite.GetTestInfo(t);
        const std::string name = std::string(info.test_suite_name()) + "." + info.name();
        if (info.result()->Failed()) failed.push_back(name);
        else if (info.result()->Skipped() && !set_up_failure(info, &suite)) skipped.push_back(name);
      }
    }
    for (const auto& name : skipped) std::printf("(skipped on purpose) %s\n", name.c_str());
    std::printf("[  FAILED  ] %zu tests, listed below:\n", failed.size());
    for (const auto& name : failed) std::printf("[  FAILED  ] %s\n", name.c_str());
    std::fflush(stdout);
  }

 private:
  // Why a skipped test was not run, if it was its suite's or the environment's failure.
  static const char* set_up_failure(const TestInfo& info, const testing::TestSuite* suite = nullptr) {
    if (!info.result()->Skipped()) return nullptr;
    const UnitTest& unit = *UnitTest::GetInstance();
    if (!suite) suite = unit.current_test_suite();
    if (suite && suite->ad_hoc_test_result().Failed()) return "SetUpTestSuite";
    if (unit.ad_hoc_test_result().Failed()) return "the global test environment";
    return nullptr;
  }

  std::unique_ptr<TestEventListener> inner_;
  std::vector<std::string> not_run_;
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  testing::TestEventListeners& listeners = UnitTest::GetInstance()->listeners();
  TestEventListener* printer = listeners.Release(listeners.default_result_printer());
  if (printer) listeners.Append(new SetUpFailureAwarePrinter(printer));
  return RUN_ALL_TESTS();
}
