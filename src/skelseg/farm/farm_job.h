// What the farm writers (Slurm, OpenCue) are given: jobs, where things live, and the
// plan of one scan split into steps that share a stage cache.
//
// Paths are absolute once they reach a writer (farm nodes run from other folders).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace skelseg {

// One `skelseg run`: the fields of a job manifest (scan, annotations, out, optional
// config and pipeline).
struct FarmJob {
  std::filesystem::path scan;
  std::filesystem::path annotations;
  std::filesystem::path out;
  std::optional<std::filesystem::path> config;
  std::optional<std::filesystem::path> pipeline;
};

// Settings every farm script shares.
struct FarmCommon {
  std::filesystem::path skelseg;     // the binary the tasks run (absolute)
  std::filesystem::path farm_dir;    // where the scripts and their logs/ go
  std::optional<std::filesystem::path> cache;  // shared stage cache (required for a DAG)
  std::string job_name = "skelseg";  // scheduler job name prefix ([A-Za-z0-9_.-])
};

// One scan as three steps over a shared cache (plan_scan_dag.h):
//   1. prepare:  `run --until <prepare_nodes>` (fusion, cleanup, the fan-out's inputs)
//   2. per item: `run --until <fan_out_node> --item <items[k]>` (a bone's distance field)
//   3. finish:   the whole `run`, every upstream result a cache hit.
struct ScanDag {
  FarmJob job;
  std::vector<std::string> prepare_nodes;  // pipeline ids, the fan-out node's node inputs
  std::string fan_out_node;                // e.g. "distance"
  std::vector<std::string> items;          // e.g. bone names "parent->child", in stage order
};

}  // namespace skelseg
