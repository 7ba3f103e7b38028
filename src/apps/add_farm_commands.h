// `skelseg farm ...`: writes scheduler scripts that run skelseg (argument wiring only;
// the writers are in src/skelseg/farm/). Included once, by skelseg.cpp.
//
//   skelseg farm slurm scans (--manifest FILE | --scans DIR --out-root DIR) --farm-dir DIR ...
//   skelseg farm slurm dag   --scan DIR --annotations FILE --out DIR --cache DIR --farm-dir DIR ...
//   skelseg farm opencue     --scan DIR --annotations FILE --out DIR --cache DIR --farm-dir DIR ...
// Each prints the file to submit (submit.sh, or the OpenCue XML).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>

#include "skelseg/core/error.h"
#include "skelseg/farm/farm_files.h"
#include "skelseg/farm/opencue_job_spec.h"
#include "skelseg/farm/plan_scan_dag.h"
#include "skelseg/farm/read_farm_jobs.h"
#include "skelseg/farm/slurm_array_scripts.h"
#include "skelseg/farm/slurm_dag_scripts.h"

namespace skelseg {

namespace farm_cli {

namespace fs = std::filesystem;

// What every farm command takes, as given on the command line.
struct Args {
  std::string farm_dir, cache, config, pipeline, skelseg, job_name = "skelseg";
  std::string scan, annotations, out;  // one scan (dag, opencue)
  std::string manifest, scans, out_root;  // many scans
};

inline fs::path absolute(const std::string& p) { return fs::absolute(p).lexically_normal(); }

inline void add_common(CLI::App* sub, Args& a) {
  sub->add_option("--farm-dir", a.farm_dir, "Folder for the scripts and their logs/ (on the shared filesystem)")
      ->required();
  sub->add_option("--skelseg", a.skelseg, "The skelseg binary the tasks run (default: this one)");
  sub->add_option("--job-name", a.job_name, "Job name prefix")->capture_default_str();
  sub->add_option("--config", a.config, "Options JSON for every job (a manifest job's own config wins)");
  sub->add_option("--pipeline", a.pipeline, "Pipeline JSON for every job (a manifest job's own wins)");
}

inline void add_one_scan(CLI::App* sub, Args& a) {
  sub->add_option("--scan", a.scan, "Scan folder")->required();
  sub->add_option("--annotations", a.annotations, "annotations.json")->required();
  sub->add_option("--out", a.out, "Output folder of the last step")->required();
  sub->add_option("--cache", a.cache, "Stage cache shared by the steps (must exist on the shared filesystem)")
      ->required();
}

inline FarmCommon common_of(const Args& a) {
  FarmCommon c;
  c.farm_dir = absolute(a.farm_dir);
  c.skelseg = a.skelseg.empty() ? fs::canonical("/proc/self/exe") : absolute(a.skelseg);
  if (!a.cache.empty()) {
    c.cache = absolute(a.cache);
    std::error_code ec;
    if (!fs::is_directory(*c.cache, ec)) throw InputError(a.cache, "", "cache directory does not exist");
  }
  c.job_name = a.job_name;
  return c;
}

inline FarmJob job_of(const Args& a) {
  FarmJob j;
  j.scan = absolute(a.scan);
  j.annotations = absolute(a.annotations);
  j.out = absolute(a.out);
  if (!a.config.empty()) j.config = absolute(a.config);
  if (!a.pipeline.empty()) j.pipeline = absolute(a.pipeline);
  return j;
}

inline void add_slurm_options(CLI::App* sub, SlurmOptions& s) {
  sub->add_option("--partition", s.partition, "Slurm partition (default: the cluster's)");
  sub->add_option("--cpus-per-task", s.cpus_per_task, "CPUs per task (skelseg --threads)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--time", s.time_limit, "Time limit per task (sbatch --time)");
  sub->add_option("--mem", s.memory, "Memory per task (sbatch --mem)");
  sub->add_option("--max-parallel", s.max_parallel, "Array tasks at once (0 = no limit)")
      ->check(CLI::NonNegativeNumber);
}

inline int write_and_print(const FarmCommon& common, const FarmScripts& scripts) {
  write_farm_files(common.farm_dir, scripts);
  std::cout << (common.farm_dir / scripts.submit).string() << "\n";
  return kExitOk;
}

}  // namespace farm_cli

// `guarded` turns a body's errors into exit codes (skelseg.cpp's).
inline void add_farm_commands(CLI::App& app, int* result, const std::function<int(const std::function<int()>&)>& guarded) {
  using namespace farm_cli;
  CLI::App* farm = app.add_subcommand(
      "farm", "Write scheduler scripts (Slurm, OpenCue) that run skelseg over a shared filesystem and cache");
  farm->require_subcommand(1);
  CLI::App* slurm = farm->add_subcommand("slurm", "Write sbatch scripts");
  slurm->require_subcommand(1);

  {
    auto a = std::make_shared<Args>();
    auto s = std::make_shared<SlurmOptions>();
    CLI::App* sub = slurm->add_subcommand(
        "scans", "A job array over many scans (a manifest, or a folder of scans with annotations), one task per scan");
    add_common(sub, *a);
    add_slurm_options(sub, *s);
    sub->add_option("--manifest", a->manifest,
                    "JSON array of jobs {scan, annotations, out, config?, pipeline?}; paths relative to the file");
    sub->add_option("--scans", a->scans, "Folder whose subfolders each hold scan.json and annotations.json");
    sub->add_option("--out-root", a->out_root, "With --scans: outputs go to OUT_ROOT/<subfolder>");
    sub->add_option("--cache", a->cache, "Stage cache shared by all tasks (optional)");
    sub->callback([=] {
      *result = guarded([=] {
        if (a->manifest.empty() == a->scans.empty())
          throw InputError("--manifest", "", "give either --manifest FILE or --scans DIR (with --out-root)");
        if (!a->scans.empty() && a->out_root.empty())
          throw InputError("--out-root", "", "--scans needs --out-root DIR for the outputs");
        std::vector<FarmJob> jobs =
            a->manifest.empty() ? farm_jobs_in_folder(a->scans, a->out_root) : read_farm_manifest(a->manifest);
        for (FarmJob& j : jobs) {
          if (!j.config && !a->config.empty()) j.config = absolute(a->config);
          if (!j.pipeline && !a->pipeline.empty()) j.pipeline = absolute(a->pipeline);
        }
        FarmCommon common = common_of(*a);
        return write_and_print(common, slurm_array_scripts(jobs, common, *s));
      });
    });
  }
  {
    auto a = std::make_shared<Args>();
    auto s = std::make_shared<SlurmOptions>();
    CLI::App* sub = slurm->add_subcommand(
        "dag", "One scan as chained jobs: fuse+cleanup, a per-bone distance array, then segment+skin+export");
    add_common(sub, *a);
    add_one_scan(sub, *a);
    add_slurm_options(sub, *s);
    sub->callback([=] {
      *result = guarded([=] {
        FarmCommon common = common_of(*a);
        return write_and_print(common, slurm_dag_scripts(plan_scan_dag(job_of(*a)), common, *s));
      });
    });
  }
  {
    auto a = std::make_shared<Args>();
    auto cue = std::make_shared<OpenCueOptions>();
    CLI::App* sub = farm->add_subcommand(
        "opencue", "One scan as an OpenCue job spec (XML): a layer per step, a frame per bone");
    add_common(sub, *a);
    add_one_scan(sub, *a);
    sub->add_option("--facility", cue->facility, "OpenCue facility")->capture_default_str();
    sub->add_option("--show", cue->show, "OpenCue show")->capture_default_str();
    sub->add_option("--shot", cue->shot, "OpenCue shot")->capture_default_str();
    sub->add_option("--user", cue->user, "Submitting user")->capture_default_str();
    sub->add_option("--service", cue->service, "rqd service of the frames")->capture_default_str();
    sub->add_option("--cores", cue->cores, "Cores per frame (skelseg --threads)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    sub->add_option("--memory", cue->memory, "Memory per frame")->capture_default_str();
    sub->callback([=] {
      *result = guarded([=] {
        FarmCommon common = common_of(*a);
        return write_and_print(common, opencue_job_spec(plan_scan_dag(job_of(*a)), common, *cue));
      });
    });
  }
}

}  // namespace skelseg
