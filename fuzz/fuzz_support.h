// Shared pieces of the fuzz entry points (fuzz/fuzz_*.cpp).
//
// Each entry point `int fuzz_<reader>(const uint8_t* data, size_t size)` feeds the bytes to
// one reader of outside data. Bad input must end in an InputError (or, for cache entries,
// the exception the cache documents as "unreadable, recompute"): the entry point catches
// exactly those and returns 0. Anything else (another exception, a crash, a sanitizer
// report, a hang, a huge allocation) escapes and is a finding. The same entry points run in
// the libFuzzer executables (fuzz/libfuzzer_main.cpp) and in the normal GoogleTest build
// (tests/test_fuzz_regressions.cpp replays fuzz/regressions/<target>/*).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace skelseg::fuzz {

// A private folder for this process, made once (under $TMPDIR or /tmp), removed at exit.
const std::filesystem::path& scratch_dir();

// Writes bytes to scratch_dir()/relative (creating folders), replacing any old file.
std::filesystem::path write_scratch(const std::string& relative, const std::string& bytes);

// write_scratch when `bytes` is not empty, else removes the file (a part left empty means
// "the file is absent"). Lets a target keep its folder between executions.
void write_or_remove_scratch(const std::string& relative, const std::string& bytes);

// Removes and recreates scratch_dir()/relative as an empty folder.
std::filesystem::path fresh_scratch_folder(const std::string& relative);

// Splits a fuzz input into `parts` files' contents at the separator line "--8<--\n"
// (seeds hold it, so mutations keep the structure); missing parts are empty strings.
std::vector<std::string> split_parts(const uint8_t* data, size_t size, size_t parts);
inline constexpr const char* kPartSeparator = "--8<--\n";

// One fuzz entry point.
struct FuzzEntry {
  const char* name;  // the fuzz target, e.g. "fuzz_read_scan"
  int (*run)(const uint8_t* data, size_t size);
};
// Every entry point, for the regression test.
const std::vector<FuzzEntry>& fuzz_entries();

int fuzz_read_scan(const uint8_t* data, size_t size);
int fuzz_read_annotations(const uint8_t* data, size_t size);
int fuzz_read_tum(const uint8_t* data, size_t size);
int fuzz_read_7scenes(const uint8_t* data, size_t size);
int fuzz_load_frame(const uint8_t* data, size_t size);
int fuzz_read_job_manifest(const uint8_t* data, size_t size);
int fuzz_read_farm_jobs(const uint8_t* data, size_t size);
int fuzz_read_calibration(const uint8_t* data, size_t size);
int fuzz_read_marker_board(const uint8_t* data, size_t size);
int fuzz_read_model_pose(const uint8_t* data, size_t size);
int fuzz_cache_manifest(const uint8_t* data, size_t size);
int fuzz_cache_entry(const uint8_t* data, size_t size);

}  // namespace skelseg::fuzz
