#include "skelseg/farm/opencue_job_spec.h"

#include "skelseg/core/error.h"
#include "skelseg/farm/shell_quote.h"
#include "skelseg/farm/skelseg_run_command.h"

namespace skelseg {

namespace {

std::string xml_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string layer(const std::string& name, const std::string& cmd, const std::string& range, const OpenCueOptions& cue) {
  return "      <layer name=\"" + name + "\" type=\"Render\">\n" +
         "        <cmd>" + xml_text(cmd) + "</cmd>\n" +
         "        <range>" + range + "</range>\n" +
         "        <chunk>1</chunk>\n" +
         "        <cores>" + std::to_string(cue.cores) + "</cores>\n" +
         "        <memory>" + xml_text(cue.memory) + "</memory>\n" +
         "        <services><service>" + xml_text(cue.service) + "</service></services>\n" +
         "      </layer>\n";
}

std::string depend(const std::string& job, const std::string& layer, const std::string& on_layer) {
  return "    <depend type=\"LAYER_ON_LAYER\">\n"
         "      <depjob>" + job + "</depjob><deplayer>" + layer + "</deplayer>\n"
         "      <onjob>" + job + "</onjob><onlayer>" + on_layer + "</onlayer>\n"
         "    </depend>\n";
}

}  // namespace

FarmScripts opencue_job_spec(const ScanDag& dag, const FarmCommon& common, const OpenCueOptions& cue) {
  if (!common.cache) throw InputError("--cache", "", "a DAG's steps share results through a cache; give --cache DIR");
  if (cue.cores < 1) throw InputError("--cores", "", "expected a whole number >= 1");
  // Job and layer names are XML NMTOKENs.
  const std::string job = farm_safe_name(common.job_name + "-" + farm_scan_name(dag.job));
  const std::string fan_out = farm_safe_name(dag.fan_out_node);
  const std::string threads = std::to_string(cue.cores);
  std::string until;
  for (const auto& id : dag.prepare_nodes) until += (until.empty() ? "" : ",") + id;
  const std::string task = (common.farm_dir / "bone-task.sh").string();

  std::string xml = "<?xml version=\"1.0\"?>\n";
  xml += "<!DOCTYPE spec PUBLIC \"SPI Cue Specification Language\" "
         "\"http://localhost:8080/spcue/dtd/cjsl-1.14.dtd\">\n";
  xml += "<!-- Written by `skelseg farm opencue` for " + xml_text(dag.job.scan.string()) + ": " +
         std::to_string(dag.items.size()) + " bones, one frame each. -->\n";
  xml += "<spec>\n";
  xml += "  <facility>" + xml_text(cue.facility) + "</facility>\n";
  xml += "  <show>" + xml_text(cue.show) + "</show>\n";
  xml += "  <shot>" + xml_text(cue.shot) + "</shot>\n";
  xml += "  <user>" + xml_text(cue.user) + "</user>\n";
  xml += "  <job name=\"" + job + "\">\n";
  xml += "    <paused>false</paused>\n";
  xml += "    <maxretries>1</maxretries>\n";
  xml += "    <autoeat>false</autoeat>\n";
  xml += "    <layers>\n";
  xml += layer("prepare", skelseg_run_command(common, dag.job, false, threads, "--until " + shell_quote(until)), "1", cue);
  xml += layer(fan_out, "/bin/bash " + shell_quote(task) + " #IFRAME#", "1-" + std::to_string(dag.items.size()), cue);
  xml += layer("finish", skelseg_run_command(common, dag.job, true, threads, ""), "1", cue);
  xml += "    </layers>\n";
  xml += "  </job>\n";
  xml += "  <depends>\n";
  xml += depend(job, fan_out, "prepare");
  xml += depend(job, "finish", fan_out);
  xml += "  </depends>\n";
  xml += "</spec>\n";

  std::string script = "#!/bin/bash\n";
  script += "# One frame of layer '" + fan_out + "' for " + dag.job.scan.string() + ": bone number $1 (1-based).\n";
  script += "set -euo pipefail\n";
  script += bone_task_lines(dag, common, "${1:?usage: bone-task.sh BONE_NUMBER}", threads);
  return FarmScripts{{{"opencue-job.xml", xml, false}, {"bone-task.sh", script, true}}, "opencue-job.xml"};
}

}  // namespace skelseg
