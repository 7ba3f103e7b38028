#include "skelseg/farm/slurm_dag_scripts.h"

#include "skelseg/core/error.h"
#include "skelseg/farm/shell_quote.h"
#include "skelseg/farm/skelseg_run_command.h"

namespace skelseg {

FarmScripts slurm_dag_scripts(const ScanDag& dag, const FarmCommon& common, const SlurmOptions& slurm) {
  if (!common.cache) throw InputError("--cache", "", "a DAG's steps share results through a cache; give --cache DIR");
  const std::string name = common.job_name + "-" + farm_scan_name(dag.job);
  const std::string scan = dag.job.scan.string();
  const std::string bones = std::to_string(dag.items.size());
  std::string until;
  for (const auto& id : dag.prepare_nodes) until += (until.empty() ? "" : ",") + id;

  std::string prepare = slurm_sbatch_header(common, slurm, name + "-prepare", "%x-%j.out", "");
  prepare += "# Step 1 of 3 for " + scan + ": everything the per-bone step reads, into the cache.\n";
  prepare += "set -euo pipefail\n";
  prepare += "exec " + skelseg_run_command(common, dag.job, false, slurm_threads(), "--until " + shell_quote(until)) + "\n";

  std::string distance =
      slurm_sbatch_header(common, slurm, name + "-" + dag.fan_out_node, "%x-%A_%a.out", "1-" + bones);
  distance += "# Step 2 of 3 for " + scan + ": stage '" + dag.fan_out_node + "', one array task per bone (" + bones +
              "), task k = bone k.\n";
  distance += "set -euo pipefail\n";
  distance += bone_task_lines(dag, common, "${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}", slurm_threads());

  std::string finish = slurm_sbatch_header(common, slurm, name + "-finish", "%x-%j.out", "");
  finish += "# Step 3 of 3 for " + scan + ": the whole job; steps 1 and 2 are cache hits.\n";
  finish += "set -euo pipefail\n";
  finish += "exec " + skelseg_run_command(common, dag.job, true, slurm_threads(), "") + "\n";

  std::string submit = "#!/usr/bin/env bash\n";
  submit += "# Submits the 3 steps for " + scan + ", each after the previous one succeeded;\n";
  submit += "# prints the last job's id. SBATCH=... picks another sbatch.\n";
  submit += "set -euo pipefail\n";
  submit += "here=$(cd \"$(dirname \"$0\")\" && pwd)\n";
  submit += "sbatch=${SBATCH:-sbatch}\n";
  submit += "prepare=$(\"$sbatch\" --parsable \"$here/1-prepare.sbatch\"); prepare=${prepare%%;*}\n";
  submit += "distance=$(\"$sbatch\" --parsable --kill-on-invalid-dep=yes --dependency=afterok:$prepare "
            "\"$here/2-distance.sbatch\"); distance=${distance%%;*}\n";
  submit += "finish=$(\"$sbatch\" --parsable --kill-on-invalid-dep=yes --dependency=afterok:$distance "
            "\"$here/3-finish.sbatch\"); finish=${finish%%;*}\n";
  submit += "echo \"prepare $prepare, " + dag.fan_out_node + " $distance (" + bones + " tasks), finish $finish\" >&2\n";
  submit += "echo \"$finish\"\n";
  return FarmScripts{{{"1-prepare.sbatch", prepare, false},
                      {"2-distance.sbatch", distance, false},
                      {"3-finish.sbatch", finish, false},
                      {"submit.sh", submit, true}},
                     "submit.sh"};
}

}  // namespace skelseg
