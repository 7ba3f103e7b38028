// The on-disk stage cache through the runner: hits, miss reasons, early cut-off,
// per-item keys, corrupted entries, bad cache directories, concurrent runners.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "pipeline_toys.h"
#include "skelseg/pipeline/cache.h"
#include "skelseg/pipeline/run_pipeline.h"
#include "support/testing.h"

using namespace skelseg;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::map<std::string, std::string> kSources = {{"one", "number"}, {"two", "number"}, {"list", "number_list"}};

const char* kToyPipeline = R"({"pipeline": "toy", "stages": [
    {"id": "a", "stage": "add", "inputs": ["one", "two"]},
    {"id": "c", "stage": "square", "inputs": ["a"]},
    {"id": "b", "stage": "square", "inputs": ["one"]},
    {"id": "d", "stage": "add", "inputs": ["c", "b"]},
    {"id": "e", "stage": "per_item", "inputs": ["list"], "for_each": "entry"},
    {"id": "f", "stage": "sum", "inputs": ["e"]},
    {"id": "g", "stage": "per_item_next", "inputs": ["e"]}]})";

std::map<std::string, double> default_list() { return {{"p", 1}, {"q", 2}, {"r", 5}}; }

ArtifactMap sources_with(std::map<std::string, double> list) {
  return {{"one", toys::number(2)}, {"two", toys::number(3)}, {"list", toys::number_list(std::move(list))}};
}

// "hit" or the miss reason, per "id" or "id/item".
std::map<std::string, std::string> outcome(const PipelineResult& res) {
  std::map<std::string, std::string> out;
  for (const auto& r : res.records) out[r.name + (r.item.empty() ? "" : "/" + r.item)] = r.hit ? "hit" : r.why;
  return out;
}

// Every output's value, flattened ("e/p" for collection items).
std::map<std::string, double> values(const PipelineResult& res) {
  std::map<std::string, double> out;
  for (const auto& [id, a] : res.outputs) {
    if (auto* c = dynamic_cast<const CollectionArtifact*>(a.get())) {
      for (const auto& item : c->items()) out[id + "/" + item] = c->value<toys::Number>(item).v;
    } else {
      out[id] = toys::value(a);
    }
  }
  return out;
}

fs::path fresh_dir(const fs::path& p) {
  fs::create_directories(p);
  return p;
}

struct CachedToys {
  explicit CachedToys(const std::string& name, int square_version = 1, const std::string& square_code = "")
      : dir(name), cache(fresh_dir(dir / "cache")) {
    toys::register_toys(registry, square_version, square_code);
    pipeline = parse_pipeline(json::parse(kToyPipeline), "p.json", registry, kSources);
  }
  // read_all: every output is read before run_pipeline returns (the tests read them all),
  // so a corrupt entry is found during the run; otherwise hits stay unread until asked.
  PipelineResult run(const std::string& config = "null", std::map<std::string, double> list = default_list(),
                     bool read_all = true) {
    RunSettings settings;
    settings.cache = &cache;
    if (read_all)
      for (const auto& node : pipeline.nodes) settings.read_before_return.push_back(node.id);
    return run_pipeline(pipeline, sources_with(std::move(list)),
                        resolve_stage_options(registry, json::parse(config), "config.json"), settings);
  }
  std::string key_of(const PipelineResult& res, const std::string& name, const std::string& item = "") {
    for (const auto& r : res.records)
      if (r.name == name && r.item == item) return r.key;
    ADD_FAILURE() << "no record " << name;
    return "";
  }

  skelseg::testing::ScratchDir dir;
  StageCache cache;
  StageRegistry registry;
  Pipeline pipeline;
};

const std::map<std::string, double> kTruth = {{"a", 5},   {"b", 4},   {"c", 25},  {"d", 29},  {"e/p", 2},  {"e/q", 4},
                                              {"e/r", 10}, {"f", 16}, {"g/p", 3}, {"g/q", 5}, {"g/r", 11}};

}  // namespace

TEST(PipelineCache, SecondIdenticalRunIsAllHitsWithIdenticalOutputs) {
  CachedToys t("cache_hits");
  toys::reset_calls();
  PipelineResult first = t.run();
  for (const auto& [name, why] : outcome(first)) EXPECT_EQ(why, "new") << name;
  EXPECT_EQ(values(first), kTruth);
  EXPECT_EQ(toys::calls("add"), 2);

  PipelineResult second = t.run();
  for (const auto& [name, why] : outcome(second)) EXPECT_EQ(why, "hit") << name;
  EXPECT_EQ(values(second), kTruth);
  EXPECT_EQ(toys::calls("add"), 2);  // nothing recomputed
  EXPECT_EQ(toys::calls("per_item"), 3);
  for (const auto& [id, a] : first.outputs) EXPECT_EQ(a->digest(), second.outputs.at(id)->digest()) << id;
  // Hits carry the counts the run reported.
  EXPECT_EQ(stage_records_json(second.records), [&] {
    json j = stage_records_json(first.records);
    for (auto& s : j) {
      s["cache"] = "hit";
      s.erase("why");
    }
    json k = stage_records_json(second.records);
    for (size_t i = 0; i < j.size(); ++i) j[i]["wall_s"] = k[i]["wall_s"];
    return j;
  }());
}

TEST(PipelineCache, OptionChangeRerunsTheStageAndOnlyConsumersWhoseInputChanged) {
  CachedToys t("cache_options");
  t.run();
  toys::reset_calls();
  // square.max = 1e8 changes neither square's output (25 and 4): early cut-off keeps d a hit.
  auto o = outcome(t.run(R"({"square": {"max": 1e8}})"));
  EXPECT_EQ(o["c"], "options changed");
  EXPECT_EQ(o["b"], "options changed");
  EXPECT_EQ(o["d"], "hit");
  EXPECT_EQ(o["a"], "hit");
  EXPECT_EQ(o["e/p"], "hit");
  EXPECT_EQ(toys::calls("square"), 2);
  EXPECT_EQ(toys::calls("add"), 0);

  // square.max = 10 clamps c (25 -> 10) but not b (4): d re-runs because its input changed.
  PipelineResult res = t.run(R"({"square": {"max": 10}})");
  o = outcome(res);
  EXPECT_EQ(o["c"], "options changed");
  EXPECT_EQ(o["d"], "input changed");
  EXPECT_EQ(values(res).at("d"), 14);
  EXPECT_EQ(toys::calls("add"), 1);

  // Back to the defaults: every entry still exists.
  o = outcome(t.run());
  for (const auto& [name, why] : o) EXPECT_EQ(why, "hit") << name;
}

TEST(PipelineCache, ChangingOneItemRerunsOnlyThatItem) {
  CachedToys t("cache_items");
  t.run();
  toys::reset_calls();
  PipelineResult res = t.run("null", {{"p", 1}, {"q", 7}, {"r", 5}});
  auto o = outcome(res);
  EXPECT_EQ(o["e/p"], "hit");
  EXPECT_EQ(o["e/q"], "input changed");
  EXPECT_EQ(o["e/r"], "hit");
  EXPECT_EQ(o["f"], "input changed");  // the sum sees all items
  EXPECT_EQ(o["g/p"], "hit");           // a fan-out consumer keys on its item only
  EXPECT_EQ(o["g/q"], "input changed");
  EXPECT_EQ(o["g/r"], "hit");
  EXPECT_EQ(o["a"], "hit");
  EXPECT_EQ(toys::calls("per_item/q"), 1);
  EXPECT_EQ(toys::calls("per_item"), 1);
  EXPECT_EQ(values(res).at("f"), 2 + 14 + 10);
  EXPECT_EQ(values(res).at("g/q"), 15);

  // A new item is "new"; a gain option change re-runs every item.
  o = outcome(t.run("null", {{"p", 1}, {"q", 7}, {"r", 5}, {"s", 0}}));
  EXPECT_EQ(o["e/s"], "new");
  EXPECT_EQ(o["e/p"], "hit");
  o = outcome(t.run(R"({"per_item": {"gain": 1}})", {{"p", 1}, {"q", 7}, {"r", 5}, {"s", 0}}));
  EXPECT_EQ(o["e/p"], "options changed");
  EXPECT_EQ(o["e/s"], "options changed");
}

TEST(PipelineCache, StageVersionChangeAndEvictionAreNamed) {
  skelseg::testing::ScratchDir shared("cache_version");
  std::string key_c;
  {
    CachedToys t("cache_version_v1", 1);
    fs::create_directories(shared / "cache");
    StageCache cache(shared / "cache");
    RunSettings s;
    s.cache = &cache;
    auto res = run_pipeline(t.pipeline, sources_with(default_list()), {}, s);
    key_c = t.key_of(res, "c");
    CachedToys t2("cache_version_v2", 2);
    res = run_pipeline(t2.pipeline, sources_with(default_list()), {}, s);
    auto o = outcome(res);
    EXPECT_EQ(o["c"], "stage version changed");
    EXPECT_EQ(o["b"], "stage version changed");
    EXPECT_EQ(o["d"], "hit");  // same outputs
    EXPECT_EQ(o["a"], "hit");
    // Delete c's v2 entry entirely: same key as last time, so "evicted".
    std::string key_c2 = t2.key_of(res, "c");
    EXPECT_NE(key_c2, key_c);
    fs::remove(cache.data_path(key_c2));
    fs::remove(cache.manifest_path(key_c2));
    o = outcome(run_pipeline(t2.pipeline, sources_with(default_list()), {}, s));
    EXPECT_EQ(o["c"], "evicted");
    EXPECT_EQ(o["b"], "hit");
  }
}

// The stage's code identity is in its key (issue 26 item 5): an upgrade that changed a
// stage's code misses it, by name, and hits everything whose code and inputs are the same.
TEST(PipelineCache, ChangedStageCodeMissesAndIsNamed) {
  skelseg::testing::ScratchDir shared("cache_code");
  fs::create_directories(shared / "cache");
  StageCache cache(shared / "cache");
  RunSettings s;
  s.cache = &cache;
  CachedToys before("cache_code_before", 1, "code-before");
  run_pipeline(before.pipeline, sources_with(default_list()), {}, s);
  CachedToys same("cache_code_same", 1, "code-before");
  for (const auto& [node, why] : outcome(run_pipeline(same.pipeline, sources_with(default_list()), {}, s)))
    EXPECT_EQ(why, "hit") << node;
  CachedToys after("cache_code_after", 1, "code-after");
  auto o = outcome(run_pipeline(after.pipeline, sources_with(default_list()), {}, s));
  EXPECT_EQ(o["c"], "code changed");
  EXPECT_EQ(o["b"], "code changed");
  EXPECT_EQ(o["d"], "hit");  // its input's content is the same
  EXPECT_EQ(o["a"], "hit");
}

TEST(PipelineCache, CorruptEntriesAreMissesThenRewritten) {
  CachedToys t("cache_corrupt");
  PipelineResult first = t.run();
  std::string key = t.key_of(first, "c");
  fs::path data = t.cache.data_path(key), manifest = t.cache.manifest_path(key);
  ASSERT_TRUE(fs::exists(data));
  ASSERT_TRUE(fs::exists(manifest));

  std::vector<std::pair<std::string, std::function<void()>>> damages = {
      {"flip a byte",
       [&] {
         std::string d = skelseg::testing::read_text(data);
         d[0] ^= 0x01;
         skelseg::testing::write_text(data, d);
       }},
      {"truncate", [&] { fs::resize_file(data, fs::file_size(data) - 1); }},
      {"empty data", [&] { fs::resize_file(data, 0); }},
      // What a crash can leave of a file written without fsync: its size, its bytes zero.
      {"zeroed data", [&] { skelseg::testing::write_text(data, std::string(fs::file_size(data), '\0')); }},
      {"zeroed manifest", [&] { skelseg::testing::write_text(manifest, std::string(fs::file_size(manifest), '\0')); }},
      {"delete data", [&] { fs::remove(data); }},
      {"delete manifest", [&] { fs::remove(manifest); }},
      {"garbage manifest", [&] { skelseg::testing::write_text(manifest, "{not json"); }},
      {"manifest of wrong shape", [&] { skelseg::testing::write_text(manifest, R"({"format": 3})"); }},
  };
  for (const auto& [what, damage] : damages) {
    damage();
    toys::reset_calls();
    PipelineResult res = t.run();
    auto o = outcome(res);
    EXPECT_EQ(o["c"], "corrupt") << what;
    EXPECT_EQ(o["d"], "hit") << what;  // recomputed output is the same
    EXPECT_EQ(values(res), kTruth) << what;
    EXPECT_EQ(toys::calls("square"), 1) << what;
    // The entry was rewritten and is whole again.
    EXPECT_EQ(outcome(t.run())["c"], "hit") << what;
  }
}

// A hit is read only when its value is asked for: a corrupt entry that nothing reads costs
// nothing, and one read after the run is still recomputed (never a wrong value).
TEST(PipelineCache, HitsAreReadOnlyWhenNeeded) {
  CachedToys t("cache_deferred");
  PipelineResult first = t.run();
  const fs::path data = t.cache.data_path(t.key_of(first, "c"));
  std::string d = skelseg::testing::read_text(data);
  d[0] ^= 0x01;
  skelseg::testing::write_text(data, d);
  toys::reset_calls();
  PipelineResult res = t.run("null", default_list(), /*read_all=*/false);
  EXPECT_EQ(outcome(res)["c"], "hit");  // d is a hit too, so nothing read c's data
  EXPECT_EQ(toys::calls("square"), 0);
  EXPECT_EQ(values(res), kTruth);       // reading c now finds the damage and recomputes it
  EXPECT_EQ(toys::calls("square"), 1);
  EXPECT_EQ(outcome(t.run())["c"], "hit");  // and the entry was rewritten whole
  EXPECT_EQ(toys::calls("square"), 1);
}

TEST(PipelineCache, LoadReportsProblemsWithoutThrowing) {
  skelseg::testing::ScratchDir dir("cache_load");
  StageCache cache(dir.path());
  std::string key = std::string(32, 'a');
  EXPECT_EQ(cache.load(key).status, CacheLookup::Status::absent);
  CacheEntry e;
  e.type = "number";
  e.output_digest = digest_of(std::string("1"));
  e.data = "1";
  e.counts = {{"n", 1}};
  ASSERT_TRUE(cache.store(key, e));
  CacheLookup hit = cache.load(key);
  ASSERT_EQ(hit.status, CacheLookup::Status::hit);
  EXPECT_EQ(hit.entry.data, "1");
  EXPECT_EQ(hit.entry.counts, json({{"n", 1}}));
  skelseg::testing::write_text(cache.data_path(key), "2");
  CacheLookup bad = cache.load(key);
  EXPECT_EQ(bad.status, CacheLookup::Status::corrupt);
  EXPECT_EQ(bad.problem, "data digest mismatch");
  // Nothing is left behind in tmp/.
  EXPECT_TRUE(fs::is_empty(dir / "tmp"));
}

// The child half of StoreTakesBackTheDataWhenTheManifestCannotBeWritten, run under a
// file-size limit that the entry's 1-byte data fits and its manifest does not.
TEST(PipelineCacheChild, DISABLED_StoreUnderAFileSizeLimit) {
  const char* cache_dir = std::getenv("SKELSEG_TEST_CACHE_DIR");
  if (!cache_dir) GTEST_SKIP() << "run by StoreTakesBackTheDataWhenTheManifestCannotBeWritten";
  signal(SIGXFSZ, SIG_IGN);  // past the limit a write fails with EFBIG, as in skelseg itself
  StageCache cache(cache_dir);
  CacheEntry e;
  e.type = "number";
  e.output_digest = digest_of(std::string("1"));
  e.data = "1";
  EXPECT_FALSE(cache.store(std::string(32, 'b'), e));
}

TEST(PipelineCache, StoreTakesBackTheDataWhenTheManifestCannotBeWritten) {
  skelseg::testing::ScratchDir dir("cache_manifest_full");
  const std::string key(32, 'b');
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const auto res = skelseg::testing::run_shell(
      "SKELSEG_TEST_CACHE_DIR='" + dir.path().string() + "' prlimit --fsize=64 '" + self.string() +
      "' --gtest_also_run_disabled_tests --gtest_filter=PipelineCacheChild.DISABLED_StoreUnderAFileSizeLimit");
  ASSERT_EQ(res.exit_code, 0) << res.output;
  StageCache cache(dir.path());
  // The data file had been written (1 byte fits) and was taken back: no entry, not a
  // corrupt one, and nothing left in tmp/.
  EXPECT_FALSE(fs::exists(cache.data_path(key)));
  EXPECT_FALSE(fs::exists(cache.manifest_path(key)));
  EXPECT_EQ(cache.load(key).status, CacheLookup::Status::absent);
  EXPECT_TRUE(fs::is_empty(dir / "tmp"));
  // Without the limit the same entry stores and reads back.
  CacheEntry e;
  e.type = "number";
  e.output_digest = digest_of(std::string("1"));
  e.data = "1";
  ASSERT_TRUE(cache.store(key, e));
  EXPECT_EQ(cache.load(key).status, CacheLookup::Status::hit);
}

TEST(PipelineCache, ExplainMissComparesIngredients) {
  CacheKey k{"square", 1, R"({"max":1.0})", {"d1"}, "", ""};
  json prev = k.index_record();
  EXPECT_EQ(explain_miss(nullptr, k), "new");
  EXPECT_EQ(explain_miss(prev, k), "evicted");
  CacheKey v = k;
  v.stage_version = 2;
  v.options = "{}";
  EXPECT_EQ(explain_miss(prev, v), "stage version changed");
  CacheKey o = k;
  o.options = "{}";
  o.inputs = {"d2"};
  EXPECT_EQ(explain_miss(prev, o), "options changed");
  CacheKey i = k;
  i.inputs = {"d2"};
  EXPECT_EQ(explain_miss(prev, i), "input changed");
  CacheKey c = k;
  c.code = "another code";
  c.options = "{}";
  EXPECT_EQ(explain_miss(prev, c), "code changed");
  EXPECT_NE(k.hex(), c.hex());
  CacheKey other = k;
  other.stage = "add";
  EXPECT_EQ(explain_miss(prev, other), "new");
  // The key moves with each ingredient.
  EXPECT_NE(k.hex(), v.hex());
  EXPECT_NE(k.hex(), i.hex());
  CacheKey item = k;
  item.item = "x";
  EXPECT_NE(k.hex(), item.hex());
}

TEST(PipelineCache, AMissingCacheDirectoryIsMadeWithItsParents) {
  skelseg::testing::ScratchDir dir("cache_new_dir");
  const fs::path fresh = dir / "farm" / "shared" / "cache";
  {
    StageCache c(fresh);
  }
  EXPECT_TRUE(fs::is_directory(fresh / "objects"));
  // It is a working cache: a run stores, a second run hits.
  CachedToys t("cache_new_dir_run");
  StageCache made(dir / "another" / "one");
  RunSettings s;
  s.cache = &made;
  run_pipeline(t.pipeline, sources_with(default_list()), {}, s);
  auto o = outcome(run_pipeline(t.pipeline, sources_with(default_list()), {}, s));
  EXPECT_EQ(o["a"], "hit");
}

TEST(PipelineCache, BadCacheDirectoriesAreInputErrorsAtOpen) {
  skelseg::testing::ScratchDir dir("cache_bad_dir");
  skelseg::testing::write_text(dir / "file", "x");
  try {
    StageCache c(dir / "file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "file").string());
    EXPECT_EQ(e.message(), "cache path is not a directory");
  }
  try {  // a parent that is a file: it cannot be made
    StageCache c(dir / "file" / "cache");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "file" / "cache").string());
    EXPECT_EQ(e.message().rfind("cache directory cannot be created (", 0), 0u) << e.message();
  }
  if (geteuid() != 0) {  // root writes anywhere
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(StageCache c(dir / "ro"), InputError);
    EXPECT_THROW(StageCache c(dir / "ro" / "inner"), InputError);
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
}

TEST(PipelineCache, ScopesSeparateTheMissReasonsOfJobs) {
  CachedToys t("cache_scope");
  RunSettings s;
  s.cache = &t.cache;
  s.cache_scope = "bear";
  run_pipeline(t.pipeline, sources_with(default_list()), {}, s);
  s.cache_scope = "cat";
  auto o = outcome(run_pipeline(t.pipeline, sources_with({{"z", 3}}), {}, s));
  EXPECT_EQ(o["e/z"], "new");
  EXPECT_EQ(o["f"], "new");  // not "input changed": the bear's run is another scope
  EXPECT_EQ(o["a"], "hit");
}

namespace {
// Runs the toy pipeline with many items on `cache_dir` and returns value per output.
std::map<std::string, double> run_many(const fs::path& cache_dir) {
  StageRegistry r;
  toys::register_toys(r);
  Pipeline p = parse_pipeline(json::parse(kToyPipeline), "p.json", r, kSources);
  std::map<std::string, double> list;
  for (int i = 0; i < 40; ++i) list["item" + std::to_string(i)] = i * 0.5;
  StageCache cache(cache_dir);
  RunSettings s;
  s.cache = &cache;
  return values(run_pipeline(p, sources_with(list), {}, s));
}
}  // namespace

TEST(PipelineCache, ConcurrentRunnersInThreadsAgree) {
  skelseg::testing::ScratchDir dir("cache_threads");
  std::map<std::string, double> v1, v2;
  std::thread t1([&] { v1 = run_many(dir.path()); });
  std::thread t2([&] { v2 = run_many(dir.path()); });
  t1.join();
  t2.join();
  EXPECT_EQ(v1.size(), 5u + 2 * 40);  // a b c d f + e/* g/*
  EXPECT_EQ(v1, v2);
  EXPECT_EQ(v1.at("f"), 0.5 * 2 * (39 * 40 / 2));  // sum of 2 * i * 0.5
  EXPECT_EQ(run_many(dir.path()), v1);             // and the cache they built reads back
}

// The child half of the two-process test; skipped unless the parent started it.
// Disabled: not a test of its own, but the child process that ConcurrentRunnerProcessesAgree starts.
TEST(PipelineCacheChild, DISABLED_RunAndWriteValues) {
  const char* cache_dir = std::getenv("SKELSEG_TEST_CACHE_DIR");
  const char* out = std::getenv("SKELSEG_TEST_CACHE_OUT");
  if (!cache_dir || !out) GTEST_SKIP() << "run by ConcurrentRunnerProcessesAgree";
  json j = run_many(cache_dir);
  skelseg::testing::write_text(std::string(out) + "." + std::to_string(getpid()), j.dump());
}

TEST(PipelineCache, ConcurrentRunnerProcessesAgree) {
  skelseg::testing::ScratchDir dir("cache_processes");
  fs::path self = fs::read_symlink("/proc/self/exe");
  std::string child = "SKELSEG_TEST_CACHE_DIR='" + dir.path().string() + "' SKELSEG_TEST_CACHE_OUT='" +
                      (dir / "out").string() + "' '" + self.string() +
                      "' --gtest_also_run_disabled_tests --gtest_filter=PipelineCacheChild.DISABLED_RunAndWriteValues";
  auto res = skelseg::testing::run_shell(child + " & a=$!; " + child + " & b=$!; wait $a && wait $b");
  ASSERT_EQ(res.exit_code, 0) << res.output;
  std::vector<json> outs;
  for (const auto& f : fs::directory_iterator(dir.path()))
    if (f.path().filename().string().rfind("out.", 0) == 0) outs.push_back(json::parse(skelseg::testing::read_text(f.path())));
  ASSERT_EQ(outs.size(), 2u) << res.output;
  EXPECT_EQ(outs[0], outs[1]);
  EXPECT_EQ(outs[0].at("f").get<double>(), 0.5 * 2 * (39 * 40 / 2));
  EXPECT_EQ(json(run_many(dir.path())), outs[0]);
}
