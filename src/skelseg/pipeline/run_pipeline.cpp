#include "skelseg/pipeline/run_pipeline.h"

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>

#include "skelseg/pipeline/cache_writer.h"

namespace skelseg {

namespace {

std::string where(const std::string& id, const std::string& item) {
  return "stage '" + id + "'" + (item.empty() ? std::string() : ", item '" + item + "'");
}

// Rethrows the exception in flight with the stage (and item) named; InputError stays one.
[[noreturn]] void rethrow_in_stage(const std::string& id, const std::string& item) {
  try {
    throw;
  } catch (const OverBudgetError& e) {
    throw OverBudgetError(e.file(), e.field(), e.message() + " (in " + where(id, item) + ")");
  } catch (const InputError& e) {
    throw InputError(e.file(), e.field(), e.message() + " (in " + where(id, item) + ")");
  } catch (const std::exception& e) {
    throw InternalError(where(id, item) + " failed: " + e.what());
  } catch (...) {
    throw InternalError(where(id, item) + " failed with an unknown exception");
  }
}

void check_result(StageResult& result, const Stage& stage, const std::string& id,
                  const std::string& item) {
  if (!result.output) throw InternalError(where(id, item) + " returned no output");
  if (result.output->type() != stage.output_type) {
    throw InternalError(where(id, item) + " returned type '" + result.output->type() + "', declared '" +
                        stage.output_type + "'");
  }
  if (result.counts.is_null()) result.counts = nlohmann::json::object();  // `{}` in StageResult{a, {}}
  if (!result.counts.is_object()) throw InternalError(where(id, item) + ": counts are not a JSON object");
  for (auto it = result.counts.begin(); it != result.counts.end(); ++it) {
    if (!it->is_number()) {
      throw InternalError(where(id, item) + ": count '" + it.key() + "' is not a number");
    }
  }
}

// Runs the stage and, with a cache, stores its output under key_hex (counts and the
// stored digest are reported when asked for); with a writer, the store is queued.
ArtifactPtr compute_stage(const Stage& stage, const std::string& id, const StageInputs& inputs,
                          const nlohmann::json& options, const std::string& item, const StageCache* cache,
                          const std::string& key_hex, const std::atomic<bool>* cancelled,
                          const MemoryBudget& budget, nlohmann::json* counts = nullptr, std::string* stored_digest = nullptr,
                          CacheWriter* writer = nullptr) {
  StageResult result;
  try {
    StageContext context(id, item, cancelled, budget);
    result = stage.run(inputs, options, item, context);
  } catch (...) {
    rethrow_in_stage(id, item);
  }
  check_result(result, stage, id, item);
  if (cache) {
    CacheEntry entry;
    entry.data = result.output->serialize();
    entry.output_digest = result.output->digest_with(entry.data);
    entry.type = stage.output_type;
    entry.counts = result.counts;
    entry.stage = stage.name;
    entry.item = item;
    if (stored_digest) *stored_digest = entry.output_digest;
    if (writer) writer->store(key_hex, std::move(entry));
    else cache->store(key_hex, entry);
  }
  if (counts) *counts = result.counts;
  return result.output;
}

// A stage about to run reads its inputs: the deferred cache hits among them are read
// side by side first (the segmentation after a one-bone edit reads 16 entries: 15 bone
// fields and the solid index). An entry that fails here fails again, and is reported,
// when the stage itself asks for it.
void read_deferred_inputs(const StageInputs& inputs) {
  std::vector<const Artifact*> leaves;
  for (size_t k = 0; k < inputs.size(); ++k) {
    if (const auto* c = dynamic_cast<const CollectionArtifact*>(&inputs[k])) {
      for (const std::string& name : c->items()) leaves.push_back(&c->at(name));
    } else {
      leaves.push_back(&inputs[k]);
    }
  }
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t i) {
    try {
      leaves[i]->resolved();
    } catch (...) {
    }
  });
}

// What became of a deferred hit's read: set when its entry proved corrupt and the
// stage was recomputed, so the run's record can say so.
struct DeferredOutcome {
  std::mutex mutex;
  bool recomputed = false;
  std::string problem;
};

// A cache hit whose data is read only when something asks for the value (a consumer
// that missed, a job output): an edit rerun then never reads the fused TSDF or other
// big upstream artifacts its misses do not use. The digest comes from the manifest, so
// consumers' keys need no read. `load` reads and checks the entry, recomputing the stage
// when the data turns out missing or corrupt. Per-item digests (fan-out keys) need the
// value: the skeleton's slices are the only ones, and it is small.
class DeferredHit final : public Artifact {
 public:
  using Load = std::function<ArtifactPtr()>;
  DeferredHit(std::string type, std::string digest, Load load)
      : Artifact(std::move(type), std::move(digest)), load_(std::move(load)) {}
  std::string serialize() const override { return resolved().serialize(); }
  std::string digest_for(const std::string& item) const override { return resolved().digest_for(item); }
  const Artifact& resolved() const override {
    std::call_once(once_, [this] {
      value_ = load_();
      load_ = nullptr;  // releases the inputs it kept for a recomputation
    });
    return *value_;
  }

 private:
  mutable Load load_;
  mutable std::once_flag once_;
  mutable ArtifactPtr value_;
};

class Runner {
 public:
  Runner(const Pipeline& pipeline, const ArtifactMap& sources, const StageOptions& options,
         const RunSettings& settings)
      : pipeline_(pipeline), options_(options), settings_(settings), nodes_(pipeline.nodes.size()) {
    if (settings.cache) writer_.emplace(*settings.cache);
    for (const auto& [id, type] : pipeline.sources) {
      auto it = sources.find(id);
      if (it == sources.end() || !it->second) throw InternalError("pipeline source '" + id + "' was not given");
      if (it->second->type() != type) {
        throw InternalError("pipeline source '" + id + "' has type '" + it->second->type() + "', expected '" +
                            type + "'");
      }
      sources_[id] = it->second;
    }
    std::map<std::string, size_t> index_of;
    for (size_t i = 0; i < pipeline.nodes.size(); ++i) index_of[pipeline.nodes[i].id] = i;
    choose_needed_nodes(index_of);
    for (size_t i = 0; i < pipeline.nodes.size(); ++i) {
      if (!nodes_[i].needed) continue;
      for (const auto& in : pipeline.nodes[i].inputs) {
        auto p = index_of.find(in);
        if (p == index_of.end()) continue;
        nodes_[i].pending.fetch_add(1);
        nodes_[p->second].consumers.push_back(i);
      }
    }
  }

  PipelineResult run() {
    tbb::task_arena arena(settings_.threads > 0 ? settings_.threads : tbb::task_arena::automatic);
    // Roots are collected before any runs: a finished root may already have launched
    // a consumer whose count reached zero, which must not be launched twice.
    std::vector<size_t> roots;
    for (size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i].needed && nodes_[i].pending.load() == 0) roots.push_back(i);
    arena.execute([&] {
      for (size_t i : roots) launch(i);
      group_.wait();
    });
    if (writer_) writer_->wait();  // a finished run's entries are on disk
    if (error_) std::rethrow_exception(error_);
    // Outputs the caller will read are read now, so a corrupt entry among them is found
    // (and recomputed) while its record can still say so.
    arena.execute([&] {
      for (const std::string& id : settings_.read_before_return)
        for (size_t i = 0; i < nodes_.size(); ++i)
          if (pipeline_.nodes[i].id == id && nodes_[i].output) {
            try {
              if (auto* c = dynamic_cast<const CollectionArtifact*>(nodes_[i].output.get())) {
                for (const auto& name : c->items()) c->at(name).resolved();
              } else {
                nodes_[i].output->resolved();
              }
            } catch (...) {
              rethrow_in_stage(id, "");
            }
          }
    });
    for (auto& [record, outcome] : deferred_) {
      std::lock_guard<std::mutex> lock(outcome->mutex);
      if (!outcome->recomputed) continue;
      record->hit = false;
      record->why = "corrupt";
    }
    PipelineResult result;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (!nodes_[i].needed) continue;
      result.outputs[pipeline_.nodes[i].id] = nodes_[i].output;
      for (auto& r : nodes_[i].records) result.records.push_back(std::move(r));
    }
    return result;
  }

 private:
  struct NodeState {
    bool needed = true;  // false: outside a partial run's only_nodes and their upstream
    bool only_item = false;  // runs only settings_.only_item of its items
    std::atomic<int> pending{0};
    std::vector<size_t> consumers;
    ArtifactPtr output;
    std::vector<StageRecord> records;
  };

  // Marks the nodes a partial run needs (all of them for a whole run), checking its ids.
  void choose_needed_nodes(const std::map<std::string, size_t>& index_of) {
    if (settings_.only_nodes.empty()) {
      if (!settings_.only_item.empty())
        throw InputError(pipeline_.file, "", "an item ('" + settings_.only_item + "') needs the stage that runs it named");
      return;
    }
    for (NodeState& n : nodes_) n.needed = false;
    std::vector<size_t> todo;
    bool item_has_stage = false;
    for (const std::string& id : settings_.only_nodes) {
      auto it = index_of.find(id);
      if (it == index_of.end()) {
        std::string ids;
        for (const PipelineNode& n : pipeline_.nodes) ids += (ids.empty() ? "" : ", ") + n.id;
        throw InputError(pipeline_.file, "", "no stage id '" + id + "' in pipeline '" + pipeline_.name +
                                                 "' (its ids: " + ids + ")");
      }
      if (!settings_.only_item.empty() && !pipeline_.nodes[it->second].stage->for_each.empty()) {
        nodes_[it->second].only_item = true;
        item_has_stage = true;
      }
      todo.push_back(it->second);
    }
    if (!settings_.only_item.empty() && !item_has_stage)
      throw InputError(pipeline_.file, "", "item '" + settings_.only_item + "' given, but none of the stages named runs per item");
    while (!todo.empty()) {
      size_t i = todo.back();
      todo.pop_back();
      if (nodes_[i].needed) continue;
      nodes_[i].needed = true;
      for (const auto& in : pipeline_.nodes[i].inputs) {
        auto p = index_of.find(in);
        if (p != index_of.end()) todo.push_back(p->second);
      }
    }
  }

  void launch(size_t i) {
    group_.run([this, i] {
      if (cancelled_.load()) return;
      try {
        execute(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
        cancelled_.store(true);
        return;
      }
      for (size_t c : nodes_[i].consumers)
        if (nodes_[c].pending.fetch_sub(1) == 1) launch(c);
      if (!settings_.on_output || !returns_output(i) || cancelled_.load()) return;
      try {
        const ArtifactPtr& output = nodes_[i].output;
        if (auto* c = dynamic_cast<const CollectionArtifact*>(output.get())) {
          for (const auto& name : c->items()) c->at(name).resolved();
        } else {
          output->resolved();
        }
        settings_.on_output(pipeline_.nodes[i].id, output);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
        cancelled_.store(true);
      }
    });
  }

  bool returns_output(size_t i) const {
    const std::string& id = pipeline_.nodes[i].id;
    return nodes_[i].output && std::find(settings_.read_before_return.begin(), settings_.read_before_return.end(),
                                         id) != settings_.read_before_return.end();
  }

  void execute(size_t i) {
    const PipelineNode& node = pipeline_.nodes[i];
    const Stage& stage = *node.stage;
    std::vector<ArtifactPtr> artifacts;
    for (const auto& id : node.inputs) {
      auto s = sources_.find(id);
      if (s != sources_.end()) {
        artifacts.push_back(s->second);
      } else {
        for (size_t k = 0; k < pipeline_.nodes.size(); ++k)
          if (pipeline_.nodes[k].id == id) artifacts.push_back(nodes_[k].output);
      }
    }
    StageInputs inputs(stage.inputs, std::move(artifacts));
    const nlohmann::json& options = options_for(options_, stage);
    NodeState& state = nodes_[i];

    if (stage.for_each.empty()) {
      state.records.resize(1);
      state.output = run_one(node, inputs, options, "", state.records[0]);
      return;
    }
    std::vector<std::string> items;
    try {
      items = stage.items(inputs, options);
    } catch (...) {
      rethrow_in_stage(node.id, "");
    }
    if (state.only_item) {
      if (std::find(items.begin(), items.end(), settings_.only_item) == items.end()) {
        std::string known;
        for (const auto& item : items) known += (known.empty() ? "" : ", ") + item;
        throw InputError(pipeline_.file, "", "stage '" + node.id + "' has no item '" + settings_.only_item +
                                                 "' (its items: " + known + ")");
      }
      items = {settings_.only_item};
    }
    std::vector<ArtifactPtr> outputs(items.size());
    state.records.resize(items.size());
    // One task per item: items are heavy (a bone's fast marching), never batch them.
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, items.size(), 1),
        [&](const tbb::blocked_range<size_t>& range) {
          for (size_t k = range.begin(); k != range.end(); ++k) {
            if (cancelled_.load()) throw InternalError(where(node.id, items[k]) + " was cancelled");
            outputs[k] = run_one(node, inputs, options, items[k], state.records[k]);
          }
        },
        tbb::simple_partitioner());
    CollectionArtifact::Items collected;
    for (size_t k = 0; k < items.size(); ++k) collected.emplace_back(items[k], outputs[k]);
    try {
      state.output = std::make_shared<const CollectionArtifact>(stage.output_type, std::move(collected));
    } catch (...) {
      rethrow_in_stage(node.id, "");  // e.g. duplicate item names
    }
  }

  void emit(StageEvent::Kind kind, const std::string& id, const std::string& item, const StageRecord* r) {
    if (!settings_.on_event) return;
    std::lock_guard<std::mutex> lock(event_mutex_);
    settings_.on_event(StageEvent{kind, id, item, r});
  }

  ArtifactPtr run_one(const PipelineNode& node, const StageInputs& inputs, const nlohmann::json& options,
                      const std::string& item, StageRecord& record) {
    const Stage& stage = *node.stage;
    record.name = node.id;
    record.item = item;
    emit(StageEvent::Kind::started, node.id, item, nullptr);
    auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    const StageCache* cache = settings_.cache;

    CacheKey key;
    std::string key_hex;
    if (cache) {
      key.stage = stage.name;
      key.stage_version = stage.version;
      key.code = stage.code;
      key.options = options.dump();
      key.item = item;
      for (size_t k = 0; k < inputs.size(); ++k) {
        const std::string& slice = stage.inputs[k].key_slice;
        key.inputs.push_back(!item.empty()    ? inputs[k].digest_for(item)
                             : slice.empty() ? inputs[k].digest()
                                             : inputs[k].digest_for(slice));
      }
      key_hex = key.hex();
      record.key = key_hex;
      CacheLookup found = cache->load(key_hex, /*with_data=*/false);
      if (found.status == CacheLookup::Status::hit && found.entry.type != stage.output_type) {
        found.status = CacheLookup::Status::corrupt;
        found.problem = "entry holds type '" + found.entry.type + "'";
      }
      if (found.status == CacheLookup::Status::hit) {
        writer_->remember(settings_.cache_scope, node.id, item, key);
        record.hit = true;
        record.counts = found.entry.counts;
        record.output_digest = found.entry.output_digest;
        record.wall_s = seconds();
        emit(StageEvent::Kind::finished, node.id, item, &record);
        // The closure outlives the runner (job outputs are read after the run): it keeps
        // copies of everything it uses.
        auto outcome = std::make_shared<DeferredOutcome>();
        {
          std::lock_guard<std::mutex> lock(deferred_mutex_);
          deferred_.push_back({&record, outcome});
        }
        auto load = [stage_ptr = node.stage, id = node.id, deserialize = node.deserialize, cache_copy = *cache,
                     inputs, options, item, key_hex, outcome, entry = std::move(found.entry),
                     budget = settings_.memory_budget]() mutable {
          std::string problem;
          if (cache_copy.load_data(key_hex, entry, problem)) {
            try {
              ArtifactPtr value = deserialize(entry.data, entry.output_digest);
              entry.data.clear();
              entry.data.shrink_to_fit();
              return value;
            } catch (const std::exception& e) {
              problem = std::string("cannot be read back: ") + e.what();
            }
          }
          spdlog::warn("cache entry {} of {} is corrupt ({}); recomputing", key_hex, where(id, item), problem);
          static const std::atomic<bool> never_cancelled{false};
          ArtifactPtr value =
              compute_stage(*stage_ptr, id, inputs, options, item, &cache_copy, key_hex, &never_cancelled, budget);
          std::lock_guard<std::mutex> lock(outcome->mutex);
          outcome->recomputed = true;
          outcome->problem = problem;
          return value;
        };
        return std::make_shared<const DeferredHit>(stage.output_type, record.output_digest, std::move(load));
      }
      if (found.status == CacheLookup::Status::corrupt) {
        spdlog::warn("cache entry {} of {} is corrupt ({}); recomputing", key_hex, where(node.id, item),
                     found.problem);
        record.why = "corrupt";
      } else {
        record.why = explain_miss(cache->previous(settings_.cache_scope, node.id, item), key);
      }
    } else {
      record.why = "no cache";
    }

    record.output_digest.clear();
    read_deferred_inputs(inputs);
    ArtifactPtr output = compute_stage(stage, node.id, inputs, options, item, cache, key_hex, &cancelled_,
                                       settings_.memory_budget, &record.counts, &record.output_digest,
                                       writer_ ? &*writer_ : nullptr);
    if (cache) writer_->remember(settings_.cache_scope, node.id, item, key);
    record.wall_s = seconds();
    emit(StageEvent::Kind::finished, node.id, item, &record);
    return output;
  }

  const Pipeline& pipeline_;
  const StageOptions& options_;
  const RunSettings& settings_;
  ArtifactMap sources_;
  std::vector<NodeState> nodes_;
  tbb::task_group group_;
  std::optional<CacheWriter> writer_;  // the cache's writes, off the stages' critical path
  std::atomic<bool> cancelled_{false};
  std::mutex error_mutex_, event_mutex_;
  std::exception_ptr error_;
  std::vector<std::pair<StageRecord*, std::shared_ptr<DeferredOutcome>>> deferred_;  // appended under deferred_mutex_
  std::mutex deferred_mutex_;
};

}  // namespace

PipelineResult run_pipeline(const Pipeline& pipeline, const ArtifactMap& sources,
                            const StageOptions& options, const RunSettings& settings) {
  return Runner(pipeline, sources, options, settings).run();
}

}  // namespace skelseg
