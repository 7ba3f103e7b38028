#include "skelseg/farm/skelseg_run_command.h"

#include <cctype>

#include "skelseg/farm/shell_quote.h"

namespace skelseg {

std::string skelseg_run_command(const FarmCommon& common, const FarmJob& job, bool with_out,
                                const std::string& threads, const std::string& extra) {
  std::string s = shell_quote(common.skelseg.string()) + " --log-format json";
  if (!threads.empty()) s += " --threads " + threads;
  s += " run --scan " + shell_quote(job.scan.string()) + " --annotations " + shell_quote(job.annotations.string());
  if (common.cache) s += " --cache " + shell_quote(common.cache->string());
  if (job.config) s += " --config " + shell_quote(job.config->string());
  if (job.pipeline) s += " --pipeline " + shell_quote(job.pipeline->string());
  if (with_out) s += " --out " + shell_quote(job.out.string());
  if (!extra.empty()) s += " " + extra;
  return s;
}

std::string bone_task_lines(const ScanDag& dag, const FarmCommon& common, const std::string& number,
                            const std::string& threads) {
  std::string bones = "BONES=(";
  for (size_t k = 0; k < dag.items.size(); ++k) bones += (k ? " " : "") + shell_quote(dag.items[k]);
  bones += ")\n";
  return bones + "k=" + number + "\n" +
         "if ! [[ \"$k\" =~ ^[0-9]+$ ]] || [ \"$k\" -lt 1 ] || [ \"$k\" -gt ${#BONES[@]} ]; then\n"
         "  echo \"bone number '$k' is not in 1..${#BONES[@]}\" >&2\n"
         "  exit 2\n"
         "fi\n"
         "bone=${BONES[$((k - 1))]}\n"
         "exec " +
         skelseg_run_command(common, dag.job, false, threads,
                             "--until " + shell_quote(dag.fan_out_node) + " --item \"$bone\"") +
         "\n";
}

std::string farm_safe_name(const std::string& name) {
  std::string out;
  for (unsigned char c : name) out += (std::isalnum(c) || c == '_' || c == '.' || c == '-') ? static_cast<char>(c) : '_';
  return out.empty() ? std::string("scan") : out;
}

std::string farm_scan_name(const FarmJob& job) {
  std::filesystem::path p = job.scan;
  if (p.filename() == "scan.json") p = p.parent_path();
  if (p.filename().empty()) p = p.parent_path();  // a trailing slash
  return farm_safe_name(p.filename().string());
}

}  // namespace skelseg
