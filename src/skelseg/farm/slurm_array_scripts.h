// Slurm job array over many scans: one array task per job, each a whole `skelseg run`.
//
// In : the jobs (read_farm_jobs.h), common settings (binary, farm folder, optional
//      shared cache), Slurm options.
// Out: FarmScripts with
//        scans.sbatch  --array=1-N: task k runs job k, 1-based like the DAG's bone tasks
//                      (bash arrays of the paths)
//        submit.sh     sbatch's it and prints the array's job id
// Errors: InputError for no jobs or bad Slurm options (slurm_sbatch_header.h).
#pragma once

#include <vector>

#include "skelseg/farm/farm_files.h"
#include "skelseg/farm/farm_job.h"
#include "skelseg/farm/slurm_sbatch_header.h"

namespace skelseg {

FarmScripts slurm_array_scripts(const std::vector<FarmJob>& jobs, const FarmCommon& common,
                                const SlurmOptions& slurm);

}  // namespace skelseg
