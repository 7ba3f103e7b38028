// Faults (issue 9 item 3): a full disk or a file-size limit during an output write or a
// cache write. An output that cannot be written is an error (exit code 3, the file and
// the system's reason named) that leaves the previous outputs whole and nothing half
// written beside them; a cache entry that cannot be written is a warning, the job goes
// on (the cache only saves time), and the cache stays consistent: what was stored is
// whole and found again, the rest is recomputed.
//
// The file-size limit (RLIMIT_FSIZE, set with util-linux's prlimit) runs everywhere;
// the full file system is a small tmpfs, which needs the right to mount one (root, as
// in CI): without it those tests report themselves skipped with the reason.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "skelseg/synth/synth_scan.h"
#include "support/small_synth_scan.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// A tmpfs of `megabytes` at `where`, unmounted at destruction; mounted() false (with
// the reason) when this process may not mount.
class SmallFileSystem {
 public:
  SmallFileSystem(const fs::path& where, int kilobytes) : where_(where) {
    fs::create_directories(where_);
    CommandResult r = run_shell("mount -t tmpfs -o size=" + std::to_string(kilobytes) + "k tmpfs '" +
                                where_.string() + "' 2>&1");
    mounted_ = r.exit_code == 0;
    if (!mounted_) reason_ = "cannot mount a small tmpfs here (" + r.output + ")";
  }
  ~SmallFileSystem() {
    if (mounted_) run_shell("umount -l '" + where_.string() + "'");
  }
  bool mounted() const { return mounted_; }
  const std::string& reason() const { return reason_; }

 private:
  fs::path where_;
  bool mounted_ = false;
  std::string reason_;
};

class DiskFull : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("disk_full");
    small_synth_scan(dir_->path() / "scan");
    for (int resolution : {32, 64}) {
      write_text(dir_->path() / ("r" + std::to_string(resolution) + ".json"),
                 nlohmann::json{{"format", "skelseg-config/1"},
                                {"fusion", {{"volume", {{"resolution", resolution}, {"size_m", 0.3},
                                                        {"use_scan_hint", false}}}}}}
                     .dump());
    }
    // The outputs at 64^3, computed without limits: what every later run must give.
    CommandResult r = run_skelseg(args("reference", "r64"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }

  static std::vector<std::string> args(const std::string& out, const std::string& config,
                                       const std::string& cache = "") {
    const fs::path o = fs::path(out).is_absolute() ? fs::path(out) : dir_->path() / out;
    std::vector<std::string> a = {"run", "--scan", (dir_->path() / "scan").string(),
                                  "--annotations", (dir_->path() / "scan" / "annotations.json").string(),
                                  "--config", (dir_->path() / (config + ".json")).string(), "--out", o.string()};
    if (!cache.empty()) a.insert(a.end(), {"--cache", cache});
    return a;
  }
  static std::string shell_line(const std::vector<std::string>& a) {
    std::string line = "'" + skelseg_binary().string() + "'";
    for (const std::string& s : a) line += " '" + s + "'";
    return line + " 2>&1";
  }
  static std::string bytes(const fs::path& p) { return read_text(p); }
  static fs::path reference() { return dir_->path() / "reference"; }
  static std::string name() { return "synth_humanoid_s1"; }

  // The outputs in `out` are the reference's, byte for byte (the rig files).
  static void expect_reference_outputs(const fs::path& out) {
    for (const std::string ext : {".glb", ".fbx"})
      EXPECT_TRUE(bytes(out / (name() + ext)) == bytes(reference() / (name() + ext))) << out << " " << ext;
  }
  // Nothing but `keep` in the folder holding an output folder: no staging leftovers.
  static void expect_no_leftovers(const fs::path& parent, const std::set<std::string>& keep) {
    for (const std::string& n : names_in(parent)) EXPECT_TRUE(keep.count(n)) << "left behind: " << n;
  }

  static std::unique_ptr<ScratchDir> dir_;
};
std::unique_ptr<ScratchDir> DiskFull::dir_;

TEST_F(DiskFull, OutputsPastAFileSizeLimitFailCleanlyAndKeepThePreviousOnes) {
  const fs::path parent = dir_->path() / "limited";
  fs::create_directories(parent);
  fs::copy(reference(), parent / "out");  // the previous outputs
  // 64 KiB per file: the .glb and .fbx are larger.
  CommandResult r = run_shell("prlimit --fsize=65536 " + shell_line(args((parent / "out").string(), "r32")));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cannot write " + parent.string()), std::string::npos) << r.output;
  expect_reference_outputs(parent / "out");
  EXPECT_EQ(names_in(parent / "out"), names_in(reference()));
  expect_no_leftovers(parent, {"out"});
}

TEST_F(DiskFull, OutputsOnAFullFileSystemFailCleanlyAndKeepThePreviousOnes) {
  const fs::path parent = dir_->path() / "full_outputs";
  SmallFileSystem small(parent, 12288);  // room for the previous and the new outputs at once (the swap), not more
  if (!small.mounted()) GTEST_SKIP() << small.reason();
  // Previous outputs from a 32^3 run fill part of it; the 64^3 outputs do not fit beside.
  CommandResult r = run_skelseg(args((parent / "out").string(), "r32"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path previous = dir_->path() / "previous_32";
  fs::copy(parent / "out", previous);
  run_shell("head -c $(( $(df --output=avail -B1 '" + parent.string() + "' | tail -1) - 600000 )) /dev/zero > '" +
            (parent / "filler").string() + "'");
  r = run_skelseg(args((parent / "out").string(), "r64"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  for (const std::string& n : names_in(previous))
    EXPECT_TRUE(bytes(parent / "out" / n) == bytes(previous / n)) << n << " changed";
  expect_no_leftovers(parent, {"out", "filler"});

  // With room again, the same command succeeds.
  fs::remove(parent / "filler");
  r = run_skelseg(args((parent / "out").string(), "r64"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_reference_outputs(parent / "out");
}

TEST_F(DiskFull, ACacheOnAFullFileSystemWarnsAndStaysConsistent) {
  const fs::path cache = dir_->path() / "small_cache";
  SmallFileSystem small(cache, 1024);  // 1 MB: the fused volume (~4 MB at 64^3) does not fit
  if (!small.mounted()) GTEST_SKIP() << small.reason();
  CommandResult r = run_skelseg(args("full_cache_out", "r64", cache.string()));
  ASSERT_EQ(r.exit_code, 0) << "a cache write that fails must not fail the job: " << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  expect_reference_outputs(dir_->path() / "full_cache_out");
  EXPECT_TRUE(names_in(cache / "tmp").empty()) << "temporary files left in the cache";

  // The next run finds whole entries (hits) and recomputes the missing ones: none is corrupt.
  r = run_skelseg(args("full_cache_out", "r64", cache.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_reference_outputs(dir_->path() / "full_cache_out");
  const nlohmann::json report = nlohmann::json::parse(read_text(dir_->path() / "full_cache_out" / "report.json"));
  int hits = 0, misses = 0;
  for (const auto& stage : report.at("stages")) {
    EXPECT_NE(stage.value("why", ""), "corrupt") << stage.dump();
    (stage.at("cache") == "hit" ? hits : misses) += 1;
  }
  EXPECT_GT(hits, 0) << "the small entries fit and should be found";
  EXPECT_GT(misses, 0) << "the fused volume cannot fit in 1 MB";
}

TEST_F(DiskFull, ACachePastAFileSizeLimitWarnsAndStaysConsistent) {
  const fs::path cache = dir_->path() / "limited_cache";
  fs::create_directories(cache);
  // 3 MiB per file: the fused volume (3.9 MB at 64^3) fails with EFBIG, the outputs (at most 2.7 MB) fit.
  CommandResult r =
      run_shell("prlimit --fsize=3145728 " + shell_line(args("limited_cache_out", "r64", cache.string())));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  expect_reference_outputs(dir_->path() / "limited_cache_out");
  r = run_skelseg(args("limited_cache_out", "r64", cache.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_reference_outputs(dir_->path() / "limited_cache_out");
  EXPECT_EQ(r.output.find("corrupt"), std::string::npos) << r.output;
}

}  // namespace
