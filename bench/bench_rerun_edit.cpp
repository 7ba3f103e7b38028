// One-node edit against a cold run (issue 6 item 1), in process (run_job, as skelsegd
// runs jobs; the executable's own start-up, 70-100 ms of dynamic loading here for
// `skelseg --version`, is not in it). A synthetic humanoid scan is run cold into an empty
// cache; then l_elbow's radius is scaled in annotations.json (edit k by 1.05, 0.95, 1.10,
// 0.90, ...: each of the first 26 edits new, and none growing the node out of the fusion
// volume) and the job rerun with the same cache (only shoulder->elbow and elbow->wrist
// fields should rerun, plus the stages that depend on every bone); then rerun unchanged
// (every stage a hit). Each time is the whole run_job call, report.html and the output
// folder's commit included (report.json's own wall_s, also printed, stops before them).
// Prints one JSON line: solid voxels, the three wall times, edit / cold, the edit run's
// stages that took over 5 ms with their cache status, its output writes, and its I/O
// floor: the files the median edit wrote (its new cache entries and its outputs), written
// again from memory with nothing computed (io_floor_s), and edit / floor.
// girth 1.55 is the paper's Bear_white2 size (about 265k solid voxels at 128^3).
// Usage: bench_rerun_edit [girth=1.55] [threads=2] [work_dir=/tmp/skelseg-bench-edit] [edits=5]
#include <fcntl.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>
#include <nlohmann/json.hpp>

#include "skelseg/core/log.h"
#include "skelseg/job/run_job.h"
#include "skelseg/synth/synth_scan.h"

namespace fs = std::filesystem;
using namespace skelseg;

namespace {

// Every regular file under `dir`, with its size.
std::map<std::string, uintmax_t> files_under(const fs::path& dir) {
  std::map<std::string, uintmax_t> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[e.path().string()] = e.file_size();
  return files;
}

// The I/O floor of a run that writes files of these sizes: each made in fresh memory,
// written with write(), fsync()ed (sync = true, as run_job writes the outputs; the cache
// writes its entries without) and renamed into place, nothing computed. A run that must write
// these bytes can be no faster than this on this machine. Best of `repeats` for each of two
// schedules (every file on its own thread; two threads taking the files in turn).
double io_floor_s(const std::vector<uintmax_t>& sizes, const fs::path& dir, int repeats, bool sync) {
  double best = 1e9;
  for (int r = 0; r < 2 * repeats; ++r) {
    const size_t writers = r % 2 == 0 ? std::max<size_t>(1, sizes.size()) : 2;
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto t0 = std::chrono::steady_clock::now();
    // `writers` threads take the files in turn: all at once lets the disk see every
    // fsync together; two at a time reuses the freed memory (fresh memory is dear here).
    std::atomic<bool> failed{false};
    std::atomic<size_t> next{0};
    std::vector<std::thread> pool;
    for (size_t w = 0; w < writers; ++w)
      pool.emplace_back([&] {
        for (size_t k = next++; k < sizes.size() && !failed; k = next++) {
          const std::string bytes(sizes[k], char('a' + k % 26));
          const fs::path tmp = dir / (std::to_string(k) + ".tmp");
          const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
          if (fd < 0) return failed.store(true);
          bool ok = true;
          for (size_t done = 0; ok && done < bytes.size();) {
            const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
            ok = n > 0;
            if (ok) done += size_t(n);
          }
          if (ok && sync) ok = ::fsync(fd) == 0;
          if (::close(fd) != 0 || !ok) return failed.store(true);
          std::error_code ec;
          fs::rename(tmp, dir / std::to_string(k), ec);
          if (ec) failed.store(true);
        }
      });
    for (std::thread& t : pool) t.join();
    if (failed) throw std::runtime_error("io_floor: cannot write the files in " + dir.string());
    if (sync) {
      const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
      ::fsync(d);
      ::close(d);
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  fs::remove_all(dir);
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const double girth = argc > 1 ? std::atof(argv[1]) : 1.55;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const fs::path work = argc > 3 ? fs::path(argv[3]) : fs::path("/tmp/skelseg-bench-edit");
  const int edits = argc > 4 ? std::max(1, std::atoi(argv[4])) : 5;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  setup_logging(LogFormat::kHuman, LogLevel::kWarn);
  fs::remove_all(work);
  fs::create_directories(work / "cache");

  SynthOptions o;
  o.toy = "humanoid";
  o.seed = 7;
  o.girth = girth;
  const SynthResult scan = synth_scan(o, work / "scan");

  // CPU seconds (user + system, every thread) of each run beside its wall time: on a
  // shared 2-core machine the work done is steadier than the wall clock.
  auto cpu_seconds = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  auto run = [&](const fs::path& annotations, const char* out) {
    JobSpec spec;
    spec.scan = scan.scan_dir;
    spec.annotations = annotations;
    spec.out = work / out;
    spec.cache = work / "cache";
    const double cpu0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    nlohmann::json report = run_job(spec).report;
    // The whole call: report.json's wall_s stops before report.json, report.html and the
    // folder's commit (fsync, rename) are written.
    report["bench_total_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report["bench_cpu_s"] = cpu_seconds() - cpu0;
    return report;
  };
  const nlohmann::json cold = run(scan.annotations, "out-cold");

  nlohmann::json ann;
  std::ifstream(scan.annotations) >> ann;
  const double radius0 = ann["skeleton"]["nodes"]["l_elbow"]["radius"].get<double>();
  std::vector<nlohmann::json> edit_reports;
  std::vector<std::vector<uintmax_t>> edit_cache_files, edit_output_files;
  fs::path edited;
  for (int k = 0; k < edits; ++k) {
    const double step = 0.05 * (k / 2 + 1);
    const double factor = k % 2 == 0 ? 1 + step : std::max(0.3, 1 - step);
    ann["skeleton"]["nodes"]["l_elbow"]["radius"] = radius0 * factor;
    edited = work / ("edited-" + std::to_string(k) + ".json");
    std::ofstream(edited) << ann.dump(1);
    const auto cache_before = files_under(work / "cache");
    edit_reports.push_back(run(edited, "out-edit"));
    std::vector<uintmax_t> cache_files, output_files;  // the files this edit wrote
    for (const auto& [path, size] : files_under(work / "cache"))
      if (!cache_before.count(path)) cache_files.push_back(size);
    for (const auto& [path, size] : files_under(work / "out-edit")) output_files.push_back(size);
    edit_cache_files.push_back(cache_files);
    edit_output_files.push_back(output_files);
  }
  const nlohmann::json again = run(edited, "out-again");
  std::vector<double> each, each_cpu;
  for (const auto& r : edit_reports) {
    each.push_back(r["bench_total_s"].get<double>());
    each_cpu.push_back(r["bench_cpu_s"].get<double>());
  }
  std::vector<double> sorted_cpu = each_cpu;
  std::sort(sorted_cpu.begin(), sorted_cpu.end());
  std::vector<size_t> order(each.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return each[a] < each[b]; });
  const size_t median = order[order.size() / 2];
  const nlohmann::json& edit = edit_reports[median];
  const std::vector<uintmax_t>& cache_files = edit_cache_files[median];
  const std::vector<uintmax_t>& output_files = edit_output_files[median];
  std::vector<uintmax_t> all_files = cache_files;
  all_files.insert(all_files.end(), output_files.begin(), output_files.end());
  auto total = [](const std::vector<uintmax_t>& sizes) {
    uintmax_t sum = 0;
    for (uintmax_t b : sizes) sum += b;
    return sum;
  };
  const fs::path floor_dir = work / "io-floor";
  // The outputs are fsynced (run_job), the cache entries not (pipeline/cache.h, since issue
  // 26 item 7): the edit's floor is the two written as they are.
  const double floor_outputs_s = io_floor_s(output_files, floor_dir, 5, true);
  const double floor_cache_s = io_floor_s(cache_files, floor_dir, 5, false);
  const double floor_s = floor_outputs_s + floor_cache_s;
  const double floor_nosync_s = io_floor_s(all_files, floor_dir, 5, false);

  nlohmann::json slow = nlohmann::json::array();
  int bones_rerun = 0;
  for (const auto& s : edit["stages"]) {
    if (s["name"] == "distance" && s["cache"] == "miss") ++bones_rerun;
    if (s["wall_s"].get<double>() > 0.005)
      slow.push_back({{"stage", s["name"]}, {"item", s["item"]}, {"cache", s["cache"]}, {"ms", 1e3 * s["wall_s"].get<double>()}});
  }
  const double c = cold["bench_total_s"], e = edit["bench_total_s"], a = again["bench_total_s"];
  nlohmann::json line = {{"tool", "skelseg"},
                         {"girth", girth},
                         {"threads", threads},
                         {"solid_voxels", cold["cleanup"]["solid_voxels"]},
                         {"mesh_vertices", cold["mesh"]["vertices"]},
                         {"cold_s", c},
                         {"edit_s", e},
                         {"edit_s_each", each},
                         {"cold_cpu_s", cold["bench_cpu_s"]},
                         {"edit_cpu_s", sorted_cpu[sorted_cpu.size() / 2]},
                         {"edit_cpu_s_each", each_cpu},
                         {"all_hits_s", a},
                         {"edit_over_cold", e / c},
                         {"edit_report_wall_s", edit["wall_s"]},
                         {"edit_cache_files", cache_files.size()},
                         {"edit_cache_bytes", total(cache_files)},
                         {"edit_output_files", output_files.size()},
                         {"edit_output_bytes", total(output_files)},
                         {"edit_io_floor_s", floor_s},
                         {"edit_io_floor_outputs_s", floor_outputs_s},
                         {"edit_io_floor_cache_s", floor_cache_s},
                         {"edit_io_floor_without_fsync_s", floor_nosync_s},
                         {"edit_over_io_floor", e / floor_s},
                         {"bones_rerun", bones_rerun},
                         {"edit_stages_over_5ms", slow},
                         {"edit_output_writes", edit["output_writes"]}};
  std::printf("%s\n", line.dump().c_str());
  if (!std::getenv("SKELSEG_BENCH_KEEP")) fs::remove_all(work);
  return 0;
}
