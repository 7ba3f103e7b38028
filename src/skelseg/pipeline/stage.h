// A stage: a pure function from typed input artifacts and its own options to one
// output artifact, plus counts for the report. Stages know nothing of files, caches,
// other stages' threads or logging sinks; the runner (run_pipeline.h) wires them.
//
// A stage declares:
//   name             registry name, e.g. "fuse_tsdf"
//   version          bump when the output for the same inputs and options changes for a
//                    reason the code identity cannot see (the code itself is keyed: `code`)
//   code             the stage's code identity (stage_code_digest.h); StageRegistry::add
//                    fills it from the registering file when left empty
//   options_section  its section in the config JSON (e.g. "fusion"); "" = no options
//   default_options  a JSON object of every key it reads with its default; the config
//                    may override these keys only (anything else is an InputError)
//   inputs           ordered, named, typed inputs (type = an artifact type name)
//   output_type      the artifact type it returns (for a fan-out stage: per item)
//   for_each         "" for a stage that runs once; else the kind of item it runs per
//                    (e.g. "bone"), with `items` listing the items for given inputs
//   run              (inputs, options, item, context) -> {output, counts}; item is ""
//                    for a stage that runs once.
//
// Fan-out contract: run(..., item, ...) may read only the part of each input that the
// input's digest_for(item) covers: the per-item cache key is built from those digests.
#pragma once

#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/core/memory_budget.h"
#include "skelseg/pipeline/artifact.h"

namespace skelseg {

struct StageInputSpec {
  std::string name;  // for messages and StageInputs lookups, e.g. "solid"
  std::string type;  // artifact type, e.g. "solid_volume" or collection_type("bone_distance")
  // "" (the default): the cache key takes the input's whole digest. Else the key takes
  // digest_for(key_slice), for a stage that reads only that part of the input (the
  // ground stage reads only the annotations' "ground"). A per-item stage keys on its item.
  std::string key_slice = "";
};

// The artifacts a stage receives, in declaration order, also reachable by input name.
class StageInputs {
 public:
  StageInputs(std::vector<StageInputSpec> specs, std::vector<ArtifactPtr> artifacts);
  size_t size() const { return artifacts_.size(); }
  const Artifact& operator[](size_t index) const;
  const Artifact& at(const std::string& name) const;  // InternalError for an undeclared name
  const ArtifactPtr& ptr(size_t index) const;
  const ArtifactPtr& ptr(const std::string& name) const;
  template <class T>
  const T& value(const std::string& name) const {
    return value_of<T>(at(name));
  }
  const CollectionArtifact& collection(const std::string& name) const;

 private:
  std::vector<StageInputSpec> specs_;
  std::vector<ArtifactPtr> artifacts_;
};

struct StageResult {
  ArtifactPtr output;
  nlohmann::json counts = nlohmann::json::object();  // {"frames": 36, ...}: numbers only (null = none)
};

// What a running stage may know about its run.
class StageContext {
 public:
  StageContext(std::string stage_id, std::string item, const std::atomic<bool>* cancelled,
               MemoryBudget memory_budget = {})
      : stage_id_(std::move(stage_id)), item_(std::move(item)), cancelled_(cancelled),
        memory_budget_(std::move(memory_budget)) {}
  const std::string& stage_id() const { return stage_id_; }  // the pipeline's id, e.g. "fuse"
  const std::string& item() const { return item_; }
  // True once another stage failed; long stages may poll it and return early (by throwing).
  bool cancelled() const { return cancelled_ && cancelled_->load(); }
  // What the stage may still allocate beyond what the job estimated before it started
  // (RunSettings::memory_budget; bytes 0 = unlimited). A stage whose memory depends on
  // what earlier stages found (the bone fields: bones x solid voxels) checks it with
  // check_memory_budget before allocating.
  const MemoryBudget& memory_budget() const { return memory_budget_; }

 private:
  std::string stage_id_;
  std::string item_;
  const std::atomic<bool>* cancelled_;
  MemoryBudget memory_budget_;
};

struct Stage {
  using ItemsFunction =
      std::function<std::vector<std::string>(const StageInputs& inputs, const nlohmann::json& options)>;
  using RunFunction = std::function<StageResult(const StageInputs& inputs, const nlohmann::json& options,
                                                const std::string& item, const StageContext& context)>;

  std::string name;
  int version = 1;
  std::string code;
  std::string options_section;
  nlohmann::json default_options = nlohmann::json::object();
  std::vector<StageInputSpec> inputs;
  std::string output_type;
  std::string for_each;
  ItemsFunction items;
  RunFunction run;
};

}  // namespace skelseg
