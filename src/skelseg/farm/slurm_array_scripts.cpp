#include "skelseg/farm/slurm_array_scripts.h"

#include "skelseg/core/error.h"
#include "skelseg/farm/shell_quote.h"
#include "skelseg/farm/skelseg_run_command.h"

namespace skelseg {

namespace {

template <class F>
std::string bash_array(const std::string& name, const std::vector<FarmJob>& jobs, F field) {
  std::string s = name + "=(";
  for (size_t i = 0; i < jobs.size(); ++i) s += (i ? " " : "") + shell_quote(field(jobs[i]));
  return s + ")\n";
}

}  // namespace

FarmScripts slurm_array_scripts(const std::vector<FarmJob>& jobs, const FarmCommon& common,
                                const SlurmOptions& slurm) {
  if (jobs.empty()) throw InputError("--manifest", "", "no jobs");
  const std::string n = std::to_string(jobs.size());
  std::string s = slurm_sbatch_header(common, slurm, common.job_name + "-scans", "%x-%A_%a.out", "1-" + n);
  s += "# " + n + " scans, one array task each: task k runs job k (1-based) of the lists below.\n";
  s += "# Written by `skelseg farm slurm scans`; submit with submit.sh (or sbatch this file).\n";
  s += "set -euo pipefail\n";
  auto optional = [](const std::optional<std::filesystem::path>& p) { return p ? p->string() : std::string(); };
  s += bash_array("SCANS", jobs, [](const FarmJob& j) { return j.scan.string(); });
  s += bash_array("ANNOTATIONS", jobs, [](const FarmJob& j) { return j.annotations.string(); });
  s += bash_array("OUTS", jobs, [](const FarmJob& j) { return j.out.string(); });
  s += bash_array("CONFIGS", jobs, [&](const FarmJob& j) { return optional(j.config); });
  s += bash_array("PIPELINES", jobs, [&](const FarmJob& j) { return optional(j.pipeline); });
  s += "k=${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}\n";
  s += "if ! [[ \"$k\" =~ ^[0-9]+$ ]] || [ \"$k\" -lt 1 ] || [ \"$k\" -gt ${#SCANS[@]} ]; then\n";
  s += "  echo \"task '$k' is not in 1..${#SCANS[@]}\" >&2\n";
  s += "  exit 2\n";
  s += "fi\n";
  s += "i=$((k - 1))\n";
  s += "args=(--scan \"${SCANS[$i]}\" --annotations \"${ANNOTATIONS[$i]}\" --out \"${OUTS[$i]}\")\n";
  s += "if [ -n \"${CONFIGS[$i]}\" ]; then args+=(--config \"${CONFIGS[$i]}\"); fi\n";
  s += "if [ -n \"${PIPELINES[$i]}\" ]; then args+=(--pipeline \"${PIPELINES[$i]}\"); fi\n";
  if (common.cache) s += "args+=(--cache " + shell_quote(common.cache->string()) + ")\n";
  s += "exec " + shell_quote(common.skelseg.string()) + " --log-format json --threads " + slurm_threads() +
       " run \"${args[@]}\"\n";

  std::string submit = "#!/usr/bin/env bash\n";
  submit += "# Submits the array of " + n + " scans; prints its job id. SBATCH=... picks another sbatch.\n";
  submit += "set -euo pipefail\n";
  submit += "here=$(cd \"$(dirname \"$0\")\" && pwd)\n";
  submit += "id=$(\"${SBATCH:-sbatch}\" --parsable \"$here/scans.sbatch\")\n";
  submit += "echo \"${id%%;*}\"\n";
  return FarmScripts{{{"scans.sbatch", s, false}, {"submit.sh", submit, true}}, "submit.sh"};
}

}  // namespace skelseg
