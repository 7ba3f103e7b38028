// One scan as a Slurm DAG over a shared cache (ScanDag, farm_job.h):
//
//   1-prepare.sbatch   skelseg run --until <prepare nodes>            (fusion, cleanup, ...)
//   2-distance.sbatch  --array=1-B: task k runs bone k, --until <fan-out> --item <bone>
//   3-finish.sbatch    skelseg run --out ...                           (segment, mesh, skin, export)
//   submit.sh          submits them chained with --dependency=afterok:<previous job>
//                      (--kill-on-invalid-dep=yes: a failed step cancels the rest) and
//                      prints the last job's id
//
// Every step reads and writes the same --cache, so step 3 finds steps 1 and 2 there
// (cache writes are atomic renames: concurrent tasks are safe).
// Errors: InputError when common.cache is unset or Slurm options are bad.
#pragma once

#include "skelseg/farm/farm_files.h"
#include "skelseg/farm/farm_job.h"
#include "skelseg/farm/slurm_sbatch_header.h"

namespace skelseg {

FarmScripts slurm_dag_scripts(const ScanDag& dag, const FarmCommon& common, const SlurmOptions& slurm);

}  // namespace skelseg
