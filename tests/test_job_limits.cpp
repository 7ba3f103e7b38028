// Limits (issue 9 item 4): a job estimates its memory before it allocates and refuses,
// with exit code 4 and a message naming the input that asks for too much, when the
// estimate exceeds its budget; the estimate stays above what a run really uses (peak
// RSS of the child, from wait4); a skeleton of 10,000 nodes is refused by the bone
// fields' check once the solid is known; 10,000 frames run in memory that does not
// grow with the frame count; an image larger than its intrinsics say is refused from
// its header, before it is decoded.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <fstream>
#include <nlohmann/json.hpp>

#include "skelseg/core/memory_budget.h"
#include "skelseg/synth/synth_scan.h"
#include "support/child_process.h"
#include "support/small_synth_scan.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

// Sanitizer builds keep shadow memory and quarantines: their peak RSS says nothing about
// the estimate, which models the release build.
// (SKELSEG_SANITIZER_BUILD: cmake/sanitizers.cmake; clang defines no __SANITIZE_*__.)
#if defined(SKELSEG_SANITIZER_BUILD) || defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

struct MeasuredRun {
  int exit_code = -1;
  uint64_t peak_rss_bytes = 0;
  std::string output;
};

// Runs skelseg with args, waiting for it with wait4 to read its peak resident memory.
MeasuredRun run_measured(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv = {skelseg_binary().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  fs::remove(log);
  const pid_t pid = spawn_process(argv, log);
  int status = 0;
  struct rusage usage {};
  MeasuredRun r;
  if (::wait4(pid, &status, 0, &usage) != pid) return r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peak_rss_bytes = static_cast<uint64_t>(usage.ru_maxrss) * 1024;
  r.output = read_text(log);
  return r;
}

fs::path write_config(const fs::path& path, int resolution, double size_m = 0.3) {
  write_text(path, nlohmann::json{{"format", "skelseg-config/1"},
                                  {"fusion", {{"volume", {{"resolution", resolution}, {"size_m", size_m},
                                                          {"use_scan_hint", false}}}}}}
                       .dump());
  return path;
}

class JobLimits : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("job_limits");
    small_synth_scan(dir_->path() / "scan");
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static fs::path scan() { return dir_->path() / "scan"; }
  static fs::path annotations() { return dir_->path() / "scan" / "annotations.json"; }
  static std::vector<std::string> run_args(const fs::path& config, const std::string& out) {
    return {"run", "--scan", scan().string(), "--annotations", annotations().string(), "--config", config.string(),
            "--out", (dir_->path() / out).string()};
  }
  static std::unique_ptr<ScratchDir> dir_;
};
std::unique_ptr<ScratchDir> JobLimits::dir_;

TEST(MemoryBudget, SizesParseAndPrint) {
  EXPECT_EQ(parse_byte_size("0", "x"), 0u);
  EXPECT_EQ(parse_byte_size("512M", "x"), 512'000'000u);
  EXPECT_EQ(parse_byte_size("1.5GB", "x"), 1'500'000'000u);
  EXPECT_EQ(parse_byte_size("2Gi", "x"), 2ull << 30);
  EXPECT_EQ(parse_byte_size("123", "x"), 123u);
  for (const char* bad : {"", "G", "-1G", "12 parsecs", "1e30", "nan"})
    EXPECT_NE(error_of([&] { parse_byte_size(bad, "--memory-budget"); }).find("--memory-budget"), std::string::npos)
        << bad;
  EXPECT_EQ(format_bytes(1'500'000'000), "1.5 GB");
  EXPECT_EQ(format_bytes(310'000'000), "310 MB");
  EXPECT_GT(available_memory_bytes(), 0u) << "this machine's /proc/meminfo should be readable";
}

TEST_F(JobLimits, AVolumeOverTheBudgetIsRefusedBeforeAnyWork) {
  // 2048^3 is within the resolution's range but needs ~340 GB: refused at once by the
  // default budget (the memory available), naming the config field.
  const fs::path config = write_config(dir_->path() / "huge.json", 2048);
  CommandResult r = run_skelseg(run_args(config, "huge_out"));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find(config.string() + ":/fusion/volume/resolution"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2048^3 volume"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the memory available"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("stage fuse"), std::string::npos) << "a stage ran: " << r.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "huge_out"));

  // 4096^3 (2.7 TB) is refused the same way, before its resolution is range-checked.
  r = run_skelseg(run_args(write_config(dir_->path() / "huger.json", 4096), "huger_out"));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("huger.json:/fusion/volume/resolution"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("4096^3 volume: 3.0 TB"), std::string::npos) << r.output;

  // A resolution beyond int's range (2^32 + 128) must not wrap to a small volume.
  nlohmann::json wrap = nlohmann::json::parse(read_text(write_config(dir_->path() / "wrap.json", 0)));
  wrap["fusion"]["volume"]["resolution"] = 4294967424ull;
  write_text(dir_->path() / "wrap.json", wrap.dump());
  r = run_skelseg(run_args(dir_->path() / "wrap.json", "wrap_out"));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("wrap.json:/fusion/volume/resolution"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a 4294967424^3 volume"), std::string::npos) << "named as written: " << r.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "wrap_out"));

  // 2048.0 is the same request as 2048 (the stage's range check takes both).
  wrap["fusion"]["volume"]["resolution"] = 2048.0;
  write_text(dir_->path() / "wrap.json", wrap.dump());
  r = run_skelseg(run_args(dir_->path() / "wrap.json", "wrap_out"));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("2048^3 volume"), std::string::npos) << r.output;

  // An explicit budget refuses a job that would otherwise run, and names its source.
  std::vector<std::string> args = run_args(write_config(dir_->path() / "r96.json", 96), "small_budget_out");
  args.push_back("--memory-budget");
  args.push_back("100M");
  r = run_skelseg(args);
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("--memory-budget"), std::string::npos) << r.output;
  args.back() = "lots";
  r = run_skelseg(args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST_F(JobLimits, EstimateStaysAboveTheMeasuredPeak) {
  if (kSanitized) GTEST_SKIP() << "a sanitizer build's memory is not the release build's";
  // Volumes of 64^3 to 192^3 over the small scan: the estimate must cover the run's peak
  // RSS (it is what the budget is compared with) without being wildly above it.
  for (int resolution : {64, 128, 192}) {
    SCOPED_TRACE("resolution " + std::to_string(resolution));
    const fs::path config = write_config(dir_->path() / ("r" + std::to_string(resolution) + ".json"), resolution);
    const std::string out = "measured_" + std::to_string(resolution);
    MeasuredRun r = run_measured(run_args(config, out), dir_->path() / (out + ".log"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json report = nlohmann::json::parse(read_text(dir_->path() / out / "report.json"));
    const uint64_t estimate = report.at("memory").at("estimated_bytes").get<uint64_t>();
    std::cout << resolution << "^3: estimated " << format_bytes(estimate) << ", peak RSS "
              << format_bytes(r.peak_rss_bytes) << "\n";
    EXPECT_GE(estimate, r.peak_rss_bytes);
    EXPECT_LE(estimate, 3 * r.peak_rss_bytes);
  }
}

TEST_F(JobLimits, TenThousandNodesAreRefusedByTheBoneFieldsCheck) {
  // A chain of 10,000 nodes from the pelvis to the head: 9,999 bone fields over the solid.
  const nlohmann::json truth = nlohmann::json::parse(read_text(scan() / "truth.json"));
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  for (const auto& n : truth.at("nodes")) {
    const auto p = n.at("position_world");
    const Eigen::Vector3d position(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    if (n.at("name") == "pelvis") from = position;
    if (n.at("name") == "head") to = position;
  }
  nlohmann::json chain = nlohmann::json::parse(read_text(annotations()));
  nlohmann::json nodes = nlohmann::json::object(), tree = nlohmann::json::array();
  const int count = 10000;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d p = from + (to - from) * (double(i) / (count - 1));
    const std::string name = "n" + std::to_string(i);
    nodes[name] = {{"position", nlohmann::json::array({p.x(), p.y(), p.z()})}, {"radius", 0.01}};
    tree.push_back({name, i == 0 ? nlohmann::json(nullptr) : nlohmann::json("n" + std::to_string(i - 1))});
  }
  chain["skeleton"] = {{"nodes", nodes}, {"tree", tree}};
  const fs::path file = dir_->path() / "chain.json";
  write_text(file, chain.dump());
  std::vector<std::string> args = run_args(write_config(dir_->path() / "r96.json", 96), "chain_out");
  args[4] = file.string();
  args.push_back("--memory-budget");
  args.push_back("1G");
  MeasuredRun r = run_measured(args, dir_->path() / "chain.log");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find(file.string() + ":/skeleton"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("distance fields of 9999 bones"), std::string::npos) << r.output;
  if (!kSanitized) {
    EXPECT_LT(r.peak_rss_bytes, 1'000'000'000u) << "the refusal itself stayed within the budget";
  }
  EXPECT_FALSE(fs::exists(dir_->path() / "chain_out"));
}

TEST_F(JobLimits, TenThousandFramesRunInMemoryThatDoesNotGrowWithThem) {
  // The small scan's 24 frames listed over and over, 10,000 times, fused into a 32^3
  // volume: frames are decoded a few at a time, so the peak stays under the estimate.
  nlohmann::json scan_json = nlohmann::json::parse(read_text(scan() / "scan.json"));
  const nlohmann::json frames = scan_json.at("frames");
  nlohmann::json many = nlohmann::json::array();
  for (int i = 0; i < 10000; ++i) many.push_back(frames[i % frames.size()]);
  scan_json["frames"] = many;
  write_text(scan() / "scan_10000.json", scan_json.dump());
  std::vector<std::string> args = run_args(write_config(dir_->path() / "r32.json", 32), "frames_out");
  args[2] = (scan() / "scan_10000.json").string();
  MeasuredRun r = run_measured(args, dir_->path() / "frames.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(dir_->path() / "frames_out" / "report.json"));
  EXPECT_EQ(report.at("scan").at("frames"), 10000);
  const uint64_t estimate = report.at("memory").at("estimated_bytes").get<uint64_t>();
  if (kSanitized) return;  // its memory is not the release build's
  std::cout << "10,000 frames: estimated " << format_bytes(estimate) << ", peak RSS " << format_bytes(r.peak_rss_bytes)
            << "\n";
  EXPECT_GE(estimate, r.peak_rss_bytes);
}

TEST_F(JobLimits, AnImageLargerThanItsIntrinsicsIsRefusedFromItsHeader) {
  // A depth PNG that claims 40000x40000 pixels (3.2 GB decoded): only its header is real.
  // The size is refused from the header: decoding would have failed differently.
  const fs::path copy = dir_->path() / "big_image_scan";
  fs::copy(scan(), copy, fs::copy_options::recursive);
  nlohmann::json scan_json = nlohmann::json::parse(read_text(copy / "scan.json"));
  const fs::path depth = copy / scan_json.at("frames")[0].at("depth").get<std::string>();
  std::string png = read_text(depth);
  ASSERT_GT(png.size(), 24u);
  ASSERT_EQ(png.substr(12, 4), "IHDR");
  for (int k = 0; k < 2; ++k) {  // width, then height: big-endian 40000
    const uint32_t v = 40000;
    for (int b = 0; b < 4; ++b) png[16 + 4 * k + b] = static_cast<char>((v >> (24 - 8 * b)) & 0xff);
  }
  write_text(depth, png.substr(0, 64));
  std::vector<std::string> args = run_args(write_config(dir_->path() / "r64.json", 64), "big_image_out");
  args[2] = copy.string();
  CommandResult r = run_skelseg(args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(depth.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("got 40000x40000"), std::string::npos) << r.output;
}

}  // namespace
