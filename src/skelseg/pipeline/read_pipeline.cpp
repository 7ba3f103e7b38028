#include "skelseg/pipeline/read_pipeline.h"

#include <set>

#include "skelseg/core/json_reader.h"

namespace skelseg {

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The output type a node offers its consumers.
std::string offered_type(const PipelineNode& node) {
  return node.stage->for_each.empty() ? node.stage->output_type
                                      : collection_type(node.stage->output_type);
}

}  // namespace

Pipeline read_pipeline(const std::filesystem::path& path, const StageRegistry& registry,
                       const std::map<std::string, std::string>& sources) {
  return parse_pipeline(read_json_file(path), path.string(), registry, sources);
}

Pipeline parse_pipeline(const nlohmann::json& definition, const std::string& file,
                        const StageRegistry& registry,
                        const std::map<std::string, std::string>& sources) {
  JsonRef root(definition, file);
  root.only_keys({"pipeline", "stages", "outputs"});
  Pipeline pipeline;
  pipeline.file = file;
  pipeline.sources = sources;
  pipeline.name = root["pipeline"].string();
  if (pipeline.name.empty()) root["pipeline"].fail("expected a pipeline name, got an empty string");

  JsonRef stages = root["stages"];
  if (!stages.is_array() || stages.size() == 0) stages.fail("expected a non-empty array of stages");

  // Pass 1: the nodes themselves, in file order.
  std::vector<PipelineNode> nodes;
  std::map<std::string, size_t> index_of;
  std::vector<JsonRef> refs;
  for (size_t i = 0; i < stages.size(); ++i) {
    JsonRef s = stages[i];
    s.only_keys({"id", "stage", "inputs", "for_each"});
    PipelineNode node;
    node.pointer = s.pointer();
    node.id = s["id"].string();
    if (node.id.empty()) s["id"].fail("expected a stage id, got an empty string");
    if (sources.count(node.id)) s["id"].fail("id \"" + node.id + "\" is already a job input");
    if (index_of.count(node.id)) s["id"].fail("duplicate stage id \"" + node.id + "\"");
    std::string stage_name = s["stage"].string();
    node.stage = registry.find(stage_name);
    if (!node.stage) {
      s["stage"].fail("unknown stage \"" + stage_name + "\" (known: " + join(registry.stage_names()) + ")");
    }
    const ArtifactDeserializer* d = registry.deserializer(node.stage->output_type);
    if (!d) {
      throw InternalError("stage '" + stage_name + "' outputs type '" + node.stage->output_type +
                          "', which has no registered deserializer");
    }
    node.deserialize = *d;
    if (s.has("for_each")) {
      std::string fe = s["for_each"].string();
      if (fe != node.stage->for_each) {
        s["for_each"].fail(node.stage->for_each.empty()
                               ? "stage \"" + stage_name + "\" does not fan out"
                               : "stage \"" + stage_name + "\" runs for each \"" + node.stage->for_each +
                                     "\", not \"" + fe + "\"");
      }
    }
    JsonRef inputs = s["inputs"];
    if (!inputs.is_array()) inputs.fail("expected an array of input ids, got " + describe_json(inputs.value()));
    for (size_t k = 0; k < inputs.size(); ++k) node.inputs.push_back(inputs[k].string());
    if (node.inputs.size() != node.stage->inputs.size()) {
      std::vector<std::string> wanted;
      for (const auto& spec : node.stage->inputs) wanted.push_back(spec.name + " (" + spec.type + ")");
      inputs.fail("stage \"" + stage_name + "\" takes " + std::to_string(node.stage->inputs.size()) +
                  " inputs (" + join(wanted) + "), got " + std::to_string(node.inputs.size()));
    }
    index_of[node.id] = nodes.size();
    nodes.push_back(std::move(node));
    refs.push_back(s);
  }

  // Pass 2: input ids and types.
  std::vector<std::string> known;
  for (const auto& [id, type] : sources) known.push_back(id);
  for (const auto& n : nodes) known.push_back(n.id);
  for (size_t i = 0; i < nodes.size(); ++i) {
    const PipelineNode& node = nodes[i];
    JsonRef inputs = refs[i]["inputs"];
    for (size_t k = 0; k < node.inputs.size(); ++k) {
      const std::string& id = node.inputs[k];
      std::string type;
      if (auto s = sources.find(id); s != sources.end()) {
        type = s->second;
      } else if (auto n = index_of.find(id); n != index_of.end()) {
        type = offered_type(nodes[n->second]);
      } else {
        inputs[k].fail("unknown input id \"" + id + "\" (known: " + join(known) + ")");
      }
      const StageInputSpec& spec = node.stage->inputs[k];
      if (type != spec.type) {
        inputs[k].fail("input \"" + spec.name + "\" of stage \"" + node.stage->name + "\" expects type " +
                       spec.type + ", but \"" + id + "\" is " + type);
      }
    }
  }

  // Pass 3: Kahn's topological sort, taking ready nodes in file order.
  std::vector<int> pending(nodes.size(), 0);
  std::vector<std::vector<size_t>> consumers(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    for (const auto& id : nodes[i].inputs) {
      auto n = index_of.find(id);
      if (n == index_of.end()) continue;
      ++pending[i];
      consumers[n->second].push_back(i);
    }
  }
  std::set<size_t> ready;
  for (size_t i = 0; i < nodes.size(); ++i)
    if (pending[i] == 0) ready.insert(i);
  std::vector<size_t> order;
  while (!ready.empty()) {
    size_t i = *ready.begin();
    ready.erase(ready.begin());
    order.push_back(i);
    for (size_t c : consumers[i])
      if (--pending[c] == 0) ready.insert(c);
  }
  if (order.size() != nodes.size()) {
    // Walk back along unfinished inputs from the first stuck node until a node repeats.
    size_t start = 0;
    while (pending[start] == 0) ++start;
    std::vector<size_t> path;
    std::vector<int> seen(nodes.size(), -1);
    size_t at = start;
    while (seen[at] < 0) {
      seen[at] = static_cast<int>(path.size());
      path.push_back(at);
      for (const auto& id : nodes[at].inputs) {
        auto n = index_of.find(id);
        if (n != index_of.end() && pending[n->second] > 0) {
          at = n->second;
          break;
        }
      }
    }
    std::string cycle;
    for (size_t k = static_cast<size_t>(seen[at]); k < path.size(); ++k) cycle += nodes[path[k]].id + " <- ";
    cycle += nodes[at].id;
    refs[at]["inputs"].fail("the stages form a cycle: " + cycle);
  }
  for (size_t i : order) pipeline.nodes.push_back(nodes[i]);

  // The job's outputs: output kind -> the node whose artifact it is written from.
  if (root.has("outputs")) {
    JsonRef outputs = root["outputs"];
    for (const std::string& kind : outputs.keys()) {
      std::string id = outputs[kind].string();
      if (!index_of.count(id)) outputs[kind].fail("unknown stage id \"" + id + "\"");
      pipeline.outputs[kind] = id;
    }
  }
  return pipeline;
}

}  // namespace skelseg
