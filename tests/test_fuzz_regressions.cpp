// Every committed fuzz finding (fuzz/regressions/<target>/*) and seed (fuzz/seeds/<target>/*)
// replayed through the same entry point as the fuzzer's (fuzz/fuzz_support.h), in the
// normal build: the entry point must return (bad input = InputError, caught inside it);
// any other exception fails here, a crash kills the test. A target with no regression
// inputs must still have seeds, so a renamed folder cannot silently test nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz_support.h"
#include "support/testing.h"

namespace fs = std::filesystem;

namespace skelseg::fuzz {
// Test names show the target, not the entry's bytes.
void PrintTo(const FuzzEntry& entry, std::ostream* os) { *os << entry.name; }
}  // namespace skelseg::fuzz

namespace {

std::vector<fs::path> inputs_of(const std::string& kind, const std::string& target) {
  std::vector<fs::path> files;
  const fs::path dir = skelseg::testing::repo_dir() / "fuzz" / kind / target;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename().string() != "README.md") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void replay(const skelseg::fuzz::FuzzEntry& entry, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    entry.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  } catch (const std::exception& e) {
    ADD_FAILURE() << entry.name << " on " << file << " threw (not an InputError): " << e.what();
  }
}

class FuzzReplay : public testing::TestWithParam<skelseg::fuzz::FuzzEntry> {};

TEST_P(FuzzReplay, RegressionInputsAndSeedsAreHandled) {
  const auto& entry = GetParam();
  const auto regressions = inputs_of("regressions", entry.name);
  const auto seeds = inputs_of("seeds", entry.name);
  EXPECT_FALSE(seeds.empty()) << "no seeds in fuzz/seeds/" << entry.name;
  for (const auto& f : regressions) replay(entry, f);
  for (const auto& f : seeds) replay(entry, f);
  RecordProperty("regressions", static_cast<int>(regressions.size()));
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, testing::ValuesIn(skelseg::fuzz::fuzz_entries()),
                         [](const testing::TestParamInfo<skelseg::fuzz::FuzzEntry>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
