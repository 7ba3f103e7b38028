#include "skelseg/farm/plan_scan_dag.h"

#include <nlohmann/json.hpp>

#include "skelseg/core/error.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/job/builtin_pipelines.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

ScanDag plan_scan_dag(const FarmJob& job) {
  Annotations annotations = read_annotations(job.annotations);
  StageRegistry registry;
  register_builtin_stages(registry);
  const std::map<std::string, std::string> sources = {{"scan", artifact_type<Scan>()},
                                                      {"annotations", artifact_type<Annotations>()}};
  Pipeline pipeline =
      job.pipeline ? read_pipeline(*job.pipeline, registry, sources)
                   : parse_pipeline(nlohmann::json::parse(builtin_pipeline_scan_to_rig()),
                                    "pipelines/scan_to_rig.json (built in)", registry, sources);
  ScanDag dag;
  dag.job = job;
  const PipelineNode* fan_out = nullptr;
  for (const PipelineNode& node : pipeline.nodes) {
    if (node.stage->for_each.empty()) continue;
    if (node.stage->for_each != "bone")
      throw InputError(pipeline.file, node.pointer, "a farm DAG splits per bone; this stage runs per " + node.stage->for_each);
    if (fan_out)
      throw InputError(pipeline.file, node.pointer, "a farm DAG has one per-bone stage; '" + fan_out->id + "' is one already");
    fan_out = &node;
  }
  if (!fan_out) throw InputError(pipeline.file, "", "no per-bone stage (\"for_each\": \"bone\") to spread over the farm");
  dag.fan_out_node = fan_out->id;
  for (const std::string& in : fan_out->inputs)
    if (!pipeline.sources.count(in)) dag.prepare_nodes.push_back(in);
  for (const auto& bone : annotations.tree.bones()) dag.items.push_back(annotations.tree.bone_name(bone));
  if (dag.items.empty()) throw InputError(job.annotations.string(), "/skeleton", "the skeleton has no bones");
  return dag;
}

}  // namespace skelseg
