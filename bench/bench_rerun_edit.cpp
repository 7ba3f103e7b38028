// One-node edit against a cold run (issue 6 item 1), in process (run_job, as skelsegd
// runs jobs; the executable's own start-up, about 0.15 s of dynamic loading, is not in
// it). A synthetic humanoid scan is run cold into an empty cache; then l_elbow's radius
// is scaled in annotations.json (edit k by 1.05, 0.95, 1.10, 0.90, ...: each of the first 26
// edits new, and none growing the node out of the fusion volume) and the job rerun with the
// same cache (only shoulder->elbow and elbow->wrist fields should rerun, plus the stages
// that depend on every bone); then rerun unchanged (every stage a hit). Prints one JSON line: solid
// voxels, the three wall times, edit / cold, and the edit run's stages that took over
// 5 ms, with their cache status; output writes too.
// girth 1.55 is the paper's Bear_white2 size (about 265k solid voxels at 128^3).
// Usage: bench_rerun_edit [girth=1.55] [threads=2] [work_dir=/tmp/skelseg-bench-edit] [edits=5]
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "skelseg/core/log.h"
#include "skelseg/job/run_job.h"
#include "skelseg/synth/synth_scan.h"

namespace fs = std::filesystem;
using namespace skelseg;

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
    nlohmann::json report = run_job(spec).report;
    report["bench_cpu_s"] = cpu_seconds() - cpu0;
    return report;
  };
  const nlohmann::json cold = run(scan.annotations, "out-cold");

  nlohmann::json ann;
  std::ifstream(scan.annotations) >> ann;
  const double radius0 = ann["skeleton"]["nodes"]["l_elbow"]["radius"].get<double>();
  std::vector<nlohmann::json> edit_reports;
  fs::path edited;
  for (int k = 0; k < edits; ++k) {
    const double step = 0.05 * (k / 2 + 1);
    const double factor = k % 2 == 0 ? 1 + step : std::max(0.3, 1 - step);
    ann["skeleton"]["nodes"]["l_elbow"]["radius"] = radius0 * factor;
    edited = work / ("edited-" + std::to_string(k) + ".json");
    std::ofstream(edited) << ann.dump(1);
    edit_reports.push_back(run(edited, "out-edit"));
  }
  const nlohmann::json again = run(edited, "out-again");
  std::vector<double> each, each_cpu;
  for (const auto& r : edit_reports) {
    each.push_back(r["wall_s"].get<double>());
    each_cpu.push_back(r["bench_cpu_s"].get<double>());
  }
  std::vector<double> sorted_cpu = each_cpu;
  std::sort(sorted_cpu.begin(), sorted_cpu.end());
  std::vector<size_t> order(each.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return each[a] < each[b]; });
  const nlohmann::json& edit = edit_reports[order[order.size() / 2]];

  nlohmann::json slow = nlohmann::json::array();
  int bones_rerun = 0;
  for (const auto& s : edit["stages"]) {
    if (s["name"] == "distance" && s["cache"] == "miss") ++bones_rerun;
    if (s["wall_s"].get<double>() > 0.005)
      slow.push_back({{"stage", s["name"]}, {"item", s["item"]}, {"cache", s["cache"]}, {"ms", 1e3 * s["wall_s"].get<double>()}});
  }
  const double c = cold["wall_s"], e = edit["wall_s"], a = again["wall_s"];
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
                         {"bones_rerun", bones_rerun},
                         {"edit_stages_over_5ms", slow},
                         {"edit_output_writes", edit["output_writes"]}};
  std::printf("%s\n", line.dump().c_str());
  if (!std::getenv("SKELSEG_BENCH_KEEP")) fs::remove_all(work);
  return 0;
}
