// Slurm settings shared by the sbatch scripts, and the "#SBATCH" header they start with.
#pragma once

#include <string>

#include "skelseg/farm/farm_job.h"

namespace skelseg {

struct SlurmOptions {
  std::string partition;    // --partition; "" = the cluster's default partition
  int cpus_per_task = 1;    // --cpus-per-task; each task runs skelseg with as many threads
  std::string time_limit;   // --time (e.g. "01:00:00"); "" = the partition's limit
  std::string memory;       // --mem (e.g. "4G"); "" = the cluster's default
  int max_parallel = 0;     // job arrays: at most this many tasks at once (%N); 0 = no limit
};

// "#!/bin/bash" and the #SBATCH lines: job name, log file (farm_dir/logs/<log_pattern>),
// cpus, partition/time/mem when set, and --array=<array> when array is not "".
std::string slurm_sbatch_header(const FarmCommon& common, const SlurmOptions& slurm, const std::string& job_name,
                                const std::string& log_pattern, const std::string& array);

// The thread count a Slurm task gives skelseg (shell text).
inline const char* slurm_threads() { return "\"${SLURM_CPUS_PER_TASK:-1}\""; }

}  // namespace skelseg
