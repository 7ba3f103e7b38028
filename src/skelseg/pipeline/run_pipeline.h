// The DAG runner: runs a Pipeline's stages on the job's source artifacts.
//
// In : the pipeline (read_pipeline.h), the sources (id -> artifact, every source the
//      pipeline was read with, of the declared types), resolved options
//      (resolve_stage_options.h) and run settings (cache, threads, progress).
// Out: every node's output artifact by id (a fan-out node's is a CollectionArtifact) and
//      the run records in pipeline order, items in each stage's item order.
//
// Independent stages run in parallel (a tbb::task_group inside a task_arena), fan-out
// stages run their items in parallel (tbb::parallel_for). With a cache, each run (each
// item) is looked up by its key first; misses are computed and stored.
// Failure: the first failing stage stops the run (stages not yet started are skipped,
// running ones see context.cancelled()); an InputError is rethrown as an InputError with
// " (in stage 'id', item 'x')" appended to its message, any other exception becomes an
// InternalError naming the stage. Wrong use (a missing source, a stage returning the
// wrong type or non-numeric counts) is an InternalError.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "skelseg/core/memory_budget.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/cache.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/resolve_stage_options.h"
#include "skelseg/pipeline/stage_record.h"

namespace skelseg {

struct StageEvent {
  enum class Kind { started, finished };
  Kind kind = Kind::started;
  std::string id;                      // the pipeline's stage id
  std::string item;                    // "" for a stage that runs once
  const StageRecord* record = nullptr;  // for finished
};

struct RunSettings {
  const StageCache* cache = nullptr;  // null: nothing cached, every run a miss "no cache"
  std::string cache_scope;            // separates the "why" index of different jobs (e.g. the scan's name)
  int threads = 0;                    // 0: TBB's default
  // Node ids whose outputs the caller will read. A cache hit is not read from disk until
  // its value is needed (a consumer that missed, or the caller); these are read before
  // run_pipeline returns, so a corrupt entry among them is recomputed and its record
  // says "corrupt". A hit read later that proves corrupt is recomputed too, with a
  // warning in the log, but its record (already returned) still says "hit".
  std::vector<std::string> read_before_return;
  // Called once for each node id in read_before_return as soon as that node's output is
  // ready (read, if a cache hit), with the id and the output, on one of the run's worker
  // threads while other stages may still run; run_pipeline returns only after every call
  // has returned, and an exception from it fails the run as a stage's would (without
  // naming a stage). For a job's exports: a rig is encoded while the report renders.
  std::function<void(const std::string& id, const ArtifactPtr& output)> on_output;
  // Called on every stage (item) start and finish, never concurrently with itself.
  std::function<void(const StageEvent&)> on_event;
  // Non-empty: run only these node ids and what they need (upstream); the rest is skipped.
  std::vector<std::string> only_nodes;
  // Non-empty (with only_nodes): a fan-out node named in only_nodes runs only this item
  // (e.g. the bone "l_elbow->l_wrist"); its output is a collection of that one item.
  std::string only_item;
  // Handed to every stage (StageContext::memory_budget): what stages may allocate beyond
  // the job's own estimate. bytes 0 = unlimited.
  MemoryBudget memory_budget;
};

struct PipelineResult {
  ArtifactMap outputs;  // node id -> output
  std::vector<StageRecord> records;
};

PipelineResult run_pipeline(const Pipeline& pipeline, const ArtifactMap& sources,
                            const StageOptions& options, const RunSettings& settings = {});

}  // namespace skelseg
