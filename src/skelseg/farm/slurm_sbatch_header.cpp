#include "skelseg/farm/slurm_sbatch_header.h"

#include "skelseg/core/error.h"
#include "skelseg/farm/skelseg_run_command.h"

namespace skelseg {

namespace {

// An #SBATCH value as given, refusing what the line could not hold.
std::string sbatch_value(const std::string& option, const std::string& value) {
  if (value.find_first_of(" \t\n'\"#") != std::string::npos)
    throw InputError(option, "", "\"" + value + "\" cannot be an #SBATCH value (spaces, quotes or #)");
  return value;
}

}  // namespace

std::string slurm_sbatch_header(const FarmCommon& common, const SlurmOptions& slurm, const std::string& job_name,
                                const std::string& log_pattern, const std::string& array) {
  if (slurm.cpus_per_task < 1) throw InputError("--cpus-per-task", "", "expected a whole number >= 1");
  // #SBATCH lines are not shell: no quoting there, so a path with a space cannot be a log path.
  const std::string log = (common.farm_dir / "logs" / log_pattern).string();
  if (log.find_first_of(" \t\n'\"") != std::string::npos)
    throw InputError(common.farm_dir.string(), "", "the farm folder's path must not hold spaces or quotes (sbatch --output)");
  std::string s = "#!/bin/bash\n";
  s += "#SBATCH --job-name=" + farm_safe_name(job_name) + "\n";
  s += "#SBATCH --output=" + log + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(slurm.cpus_per_task) + "\n";
  s += "#SBATCH --ntasks=1\n";
  if (!slurm.partition.empty()) s += "#SBATCH --partition=" + sbatch_value("--partition", slurm.partition) + "\n";
  if (!slurm.time_limit.empty()) s += "#SBATCH --time=" + sbatch_value("--time", slurm.time_limit) + "\n";
  if (!slurm.memory.empty()) s += "#SBATCH --mem=" + sbatch_value("--mem", slurm.memory) + "\n";
  if (!array.empty()) {
    s += "#SBATCH --array=" + array;
    if (slurm.max_parallel > 0) s += "%" + std::to_string(slurm.max_parallel);
    s += "\n";
  }
  return s;
}

}  // namespace skelseg
