// The `skelseg run` command line a farm task executes, as one line of shell text.
//
// In : common (binary, cache), the job (scan, annotations, config, pipeline; out only
//      when with_out), `threads`: shell text for the --threads value or "" for none
//      (e.g. "\"${SLURM_CPUS_PER_TASK:-1}\""), `extra`: shell text appended verbatim
//      (already quoted), e.g. "--until index,radii".
// Out: e.g. "/usr/bin/skelseg --log-format json --threads 2 run --scan /s --annotations
//      /s/annotations.json --cache /c --out /o". Paths are shell-quoted when needed.
#pragma once

#include <string>

#include "skelseg/farm/farm_job.h"

namespace skelseg {

std::string skelseg_run_command(const FarmCommon& common, const FarmJob& job, bool with_out,
                                const std::string& threads, const std::string& extra);

// The bash lines of one per-bone task: the bone list, the 1-based bone number from
// `number` (shell text, e.g. "$SLURM_ARRAY_TASK_ID" or "$1") checked against it, and
// `exec skelseg run --until <fan-out> --item <bone>`.
std::string bone_task_lines(const ScanDag& dag, const FarmCommon& common, const std::string& number,
                            const std::string& threads);

// [A-Za-z0-9_.-] of a name, the rest as '_': a job name schedulers accept.
std::string farm_safe_name(const std::string& name);

// A name for a scan's jobs: its folder's name (or the folder above scan.json).
std::string farm_scan_name(const FarmJob& job);

}  // namespace skelseg
