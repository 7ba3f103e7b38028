// The sanitizer stage of CI can fail: in a sanitizer build, a deliberate bug run in a child
// process (a gtest death test, re-executed from scratch) must end that process with the
// sanitizer's report. If these pass, a real bug of the same kind in any other test fails
// that test, and CI. In the release build they skip (nothing would catch the bugs).
//   ASan+UBSan build (build-asan): a heap-buffer-overflow, a use after free, a signed
//     integer overflow (UBSan), and a leak (LeakSanitizer, at exit).
//   TSan build (build-tsan): a data race between two std::threads, and one between the
//     iterations of a tbb::parallel_for (only seen with the instrumented libtbb that
//     scripts/test_sanitizers.sh puts on LD_LIBRARY_PATH; skipped on one CPU, where TBB
//     runs the loop on the calling thread alone).
#include <gtest/gtest.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <sys/wait.h>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <thread>
#include <vector>

#include "support/testing.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SKELSEG_TEST_ASAN 1
#endif
#if __has_feature(thread_sanitizer)
#define SKELSEG_TEST_TSAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SKELSEG_TEST_ASAN 1
#endif
#if defined(__SANITIZE_THREAD__)
#define SKELSEG_TEST_TSAN 1
#endif

namespace {

// Values the optimiser cannot see through, so the bugs are not folded away at -O1.
volatile int opaque_index = 3;
volatile int opaque_big = INT_MAX;

[[maybe_unused]] void write_past_the_end() {
  std::vector<int> v(3);
  v.data()[opaque_index] = 1;  // one past the end
}

[[maybe_unused]] void read_after_free() {
  int* p = new int[4];
  delete[] p;
  volatile int x = p[opaque_index - 3];
  (void)x;
}

[[maybe_unused]] void overflow_a_signed_int() {
  int a = opaque_big;
  volatile int b = a + 1;
  (void)b;
}

// A block no pointer reaches any more by the time the process exits.
int* volatile leaked = nullptr;
[[maybe_unused]] __attribute__((noinline)) void lose_a_block() {
  leaked = new int[16];
  leaked[opaque_index] = 1;
  leaked = nullptr;
}
[[maybe_unused]] void leak_and_exit() {
  lose_a_block();
  std::exit(0);  // LeakSanitizer checks at exit
}

[[maybe_unused]] void race_two_threads() {
  static int shared = 0;
  auto bump = [] {
    for (int i = 0; i < 1000; ++i) shared = shared + 1;
  };
  std::thread a(bump), b(bump);
  a.join();
  b.join();
}

[[maybe_unused]] void race_in_a_parallel_for() {
  static int shared = 0;
  tbb::parallel_for(0, 64, [](int) {
    // Long enough iterations that TBB's workers take some of them.
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    shared = shared + 1;
  });
}

// Death tests re-run this executable; with "threadsafe" the child starts from scratch, so
// no TBB or gtest threads are inherited through fork.
class SanitizersReport : public ::testing::Test {
 protected:
  void SetUp() override { GTEST_FLAG_SET(death_test_style, "threadsafe"); }
};

}  // namespace

#if defined(SKELSEG_TEST_ASAN)
TEST_F(SanitizersReport, AddressSanitizerStopsAHeapOverflow) {
  EXPECT_DEATH(write_past_the_end(), "AddressSanitizer: heap-buffer-overflow");
}
TEST_F(SanitizersReport, AddressSanitizerStopsAUseAfterFree) {
  EXPECT_DEATH(read_after_free(), "AddressSanitizer: heap-use-after-free");
}
TEST_F(SanitizersReport, UndefinedBehaviorSanitizerStopsASignedOverflow) {
  EXPECT_DEATH(overflow_a_signed_int(), "runtime error: signed integer overflow");
}
TEST_F(SanitizersReport, LeakSanitizerFailsAProcessThatLeaks) {
  auto failed = [](int status) { return !(WIFEXITED(status) && WEXITSTATUS(status) == 0); };
  EXPECT_EXIT(leak_and_exit(), failed, "LeakSanitizer: detected memory leaks");
}
#elif defined(SKELSEG_TEST_TSAN)
TEST_F(SanitizersReport, ThreadSanitizerStopsARaceBetweenThreads) {
  // halt_on_error makes the first report end the child; the script sets it, a hand run
  // may not.
  setenv("TSAN_OPTIONS", "halt_on_error=1", 0);
  EXPECT_DEATH(race_two_threads(), "ThreadSanitizer: data race");
}
TEST_F(SanitizersReport, ThreadSanitizerStopsARaceInsideAParallelFor) {
  if (tbb::info::default_concurrency() < 2) {
    GTEST_SKIP() << "one CPU: TBB runs the loop on one thread, there is no race to find";
  }
  setenv("TSAN_OPTIONS", "halt_on_error=1", 0);
  EXPECT_DEATH(race_in_a_parallel_for(), "ThreadSanitizer: data race");
}
#else
TEST(SanitizersReport, OnlyInSanitizerBuilds) {
  GTEST_SKIP() << "not a sanitizer build (scripts/test_sanitizers.sh builds build-asan and build-tsan)";
}
#endif
