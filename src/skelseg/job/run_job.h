// One job: a scan and its annotations through a pipeline, to the output folder.
//
// In : JobSpec (paths as the user gave them; config, cache and pipeline optional).
// Out: the outputs named by the pipeline's "outputs" (e.g. <name>.tsdf.vdb) and
//      report.json (FORMATS.md section 3), in spec.out; JobResult with the report.
// Order: every input is read and checked before any work starts (scan, annotations
// against the scan, config, pipeline, cache directory), so bad input fails fast with
// an InputError (exit code 2). Outputs are written to a sibling temp folder and swapped
// in by rename: a killed job leaves the previous outputs or none, never half of them.
// A partial run (spec.until, for farm steps that share a cache: docs in README "Farm")
// runs only the named stage ids and what they need, storing every result in the cache;
// it writes no outputs and needs a cache (no cache, or an out folder, is an InputError).
// A later whole run with the same cache finds those results there.
// Memory: before any work the job estimates what it needs (estimate_job_memory.h) and
// refuses, naming the input that asks for too much, when that exceeds spec.memory_budget.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "skelseg/core/memory_budget.h"
#include "skelseg/pipeline/run_pipeline.h"

namespace skelseg {

struct JobSpec {
  std::filesystem::path scan;         // skelseg-scan/1 folder or scan.json, TUM or 7-Scenes folder
  std::filesystem::path annotations;  // annotations.json
  std::filesystem::path out;          // output folder (created; replaced as a whole)
  std::optional<std::filesystem::path> config;    // options JSON (configs/default.json's shape)
  // Merged over the config's content (a JSON merge patch, RFC 7386) after it is read and
  // checked, before the stages' options are resolved: for a caller that changes a few
  // options of its own (skelseg annotate's previews). Errors still name `config`. Null:
  // none.
  nlohmann::json config_patch = nullptr;
  std::optional<std::filesystem::path> cache;     // stage cache folder (must exist)
  std::optional<std::filesystem::path> pipeline;  // pipeline JSON; default: the built-in scan_to_rig
  // Also write the pipeline's tsdf_vdb output (<name>.tsdf.vdb, the fused volume). Off by
  // default: the file is not part of a job's outputs (FORMATS.md section 3), and writing
  // it makes every cached rerun read the whole TSDF back (0.8 s of a 2 s warm rerun).
  bool write_volume = false;
  // For a caller running many jobs at once (skelsegd): fields added to every log line
  // this job writes (e.g. {"job": name}), and a hook called on every stage (item) start
  // and finish, after the job's own log line, never concurrently with itself.
  nlohmann::json log_fields = nlohmann::json::object();
  std::function<void(const StageEvent&)> on_stage_event;
  // Partial run: only these stage ids (and their upstream); `item` restricts a per-item
  // stage among them to that item (a bone "parent->child"). See RunSettings.
  std::vector<std::string> until;
  std::string item;
  // What the job may use (bytes 0 = unlimited); empty: the memory available
  // (default_memory_budget). A job whose estimate (estimate_job_memory.h) exceeds it is
  // refused before any work with an OverBudgetError (exit code 4), and so is a stage
  // that would exceed what is left of it (the bone fields).
  std::optional<MemoryBudget> memory_budget;
};

struct JobResult {
  nlohmann::json report;
  std::map<std::string, std::filesystem::path> outputs;  // kind -> final path (report included)
};

JobResult run_job(const JobSpec& spec);

// The options every stage reads, with their defaults, as a config file holds them
// (configs/default.json is this, verbatim).
nlohmann::json default_config();

// A config file checked as run_job checks it before any work (an object of option
// sections, its format, known sections and keys, each value of its default's kind): an
// InputError naming the file and the field. Values are checked by the stages that read
// them, when they run.
void check_config_file(const std::filesystem::path& config);

}  // namespace skelseg
