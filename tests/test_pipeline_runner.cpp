// The DAG runner without a cache: analytic results, order of records, real concurrency
// of independent stages and of fan-out items, error propagation, progress events.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>

#include "pipeline_toys.h"
#include "skelseg/pipeline/run_pipeline.h"

using namespace skelseg;
using nlohmann::json;

namespace {

const std::map<std::string, std::string> kSources = {{"one", "number"}, {"two", "number"}, {"list", "number_list"}};

ArtifactMap toy_sources() {
  return {{"one", toys::number(2)}, {"two", toys::number(3)},
          {"list", toys::number_list({{"p", 1}, {"q", 2}, {"r", 5}})}};
}

const char* kToyPipeline = R"({"pipeline": "toy", "stages": [
    {"id": "a", "stage": "add", "inputs": ["one", "two"]},
    {"id": "c", "stage": "square", "inputs": ["a"]},
    {"id": "b", "stage": "square", "inputs": ["one"]},
    {"id": "d", "stage": "add", "inputs": ["c", "b"]},
    {"id": "e", "stage": "per_item", "inputs": ["list"], "for_each": "entry"},
    {"id": "f", "stage": "sum", "inputs": ["e"]},
    {"id": "g", "stage": "per_item_next", "inputs": ["e"]}]})";

// Stage "meet": each run waits (up to 10 s) until `expected` runs are inside it at once.
struct Rendezvous {
  std::mutex m;
  std::condition_variable cv;
  int inside = 0;
  int expected = 2;
  bool arrive() {
    std::unique_lock<std::mutex> lock(m);
    ++inside;
    cv.notify_all();
    return cv.wait_for(lock, std::chrono::seconds(10), [&] { return inside >= expected; });
  }
};

void add_meet_stages(StageRegistry& r, Rendezvous& rv) {
  Stage meet;
  meet.name = "meet";
  meet.inputs = {{"x", "number"}};
  meet.output_type = "number";
  meet.run = [&rv](const StageInputs& in, const json&, const std::string&, const StageContext&) {
    if (!rv.arrive()) throw InternalError("the other stage never ran at the same time");
    return StageResult{toys::number(in.value<toys::Number>("x").v), {}};
  };
  r.add(meet);
  Stage meet_each = meet;
  meet_each.name = "meet_each";
  meet_each.inputs = {{"list", "number_list"}};
  meet_each.for_each = "entry";
  meet_each.items = [](const StageInputs& in, const json&) {
    std::vector<std::string> items;
    for (const auto& [k, v] : in.value<toys::NumberList>("list").entries) items.push_back(k);
    return items;
  };
  meet_each.run = [&rv](const StageInputs& in, const json&, const std::string& item, const StageContext&) {
    if (!rv.arrive()) throw InternalError("the other item never ran at the same time");
    return StageResult{toys::number(in.value<toys::NumberList>("list").entries.at(item)), {}};
  };
  r.add(meet_each);
}

}  // namespace

TEST(PipelineRunner, ComputesAnalyticResultsInPipelineOrder) {
  StageRegistry r;
  toys::register_toys(r);
  Pipeline p = parse_pipeline(json::parse(kToyPipeline), "p.json", r, kSources);
  PipelineResult res = run_pipeline(p, toy_sources(), resolve_stage_options(r, nullptr, ""));
  EXPECT_EQ(toys::value(res.outputs.at("a")), 5);
  EXPECT_EQ(toys::value(res.outputs.at("c")), 25);
  EXPECT_EQ(toys::value(res.outputs.at("b")), 4);
  EXPECT_EQ(toys::value(res.outputs.at("d")), 29);
  const auto& e = dynamic_cast<const CollectionArtifact&>(*res.outputs.at("e"));
  EXPECT_EQ(e.items(), (std::vector<std::string>{"p", "q", "r"}));
  EXPECT_EQ(e.value<toys::Number>("r").v, 10);
  EXPECT_EQ(toys::value(res.outputs.at("f")), 2 + 4 + 10);
  const auto& g = dynamic_cast<const CollectionArtifact&>(*res.outputs.at("g"));
  EXPECT_EQ(g.value<toys::Number>("q").v, 5);

  std::vector<std::string> names;
  for (const auto& rec : res.records) names.push_back(rec.name + (rec.item.empty() ? "" : "/" + rec.item));
  EXPECT_EQ(names, (std::vector<std::string>{"a", "c", "b", "d", "e/p", "e/q", "e/r", "f", "g/p", "g/q", "g/r"}));

  json stages = stage_records_json(res.records);
  ASSERT_EQ(stages.size(), 11u);
  EXPECT_EQ(stages[0]["name"], "a");
  EXPECT_TRUE(stages[0]["item"].is_null());
  EXPECT_EQ(stages[0]["cache"], "miss");
  EXPECT_EQ(stages[0]["why"], "no cache");
  EXPECT_EQ(stages[0]["counts"], json({{"sum", 5.0}}));
  EXPECT_TRUE(stages[0]["wall_s"].is_number());
  EXPECT_EQ(stages[5]["item"], "q");
  EXPECT_EQ(stages[7]["counts"], json({{"items", 3}}));
}

TEST(PipelineRunner, OptionsReachTheStage) {
  StageRegistry r;
  toys::register_toys(r);
  Pipeline p = parse_pipeline(json::parse(kToyPipeline), "p.json", r, kSources);
  auto options = resolve_stage_options(r, json::parse(R"({"add": {"offset": 1}, "square": {"max": 20}})"), "c.json");
  PipelineResult res = run_pipeline(p, toy_sources(), options);
  EXPECT_EQ(toys::value(res.outputs.at("a")), 6);   // 2 + 3 + 1
  EXPECT_EQ(toys::value(res.outputs.at("c")), 20);  // min(36, 20)
  EXPECT_EQ(toys::value(res.outputs.at("d")), 25);  // 20 + 4 + 1
}

TEST(PipelineRunner, IndependentStagesRunConcurrently) {
  StageRegistry r;
  toys::register_toys(r);
  Rendezvous rv;
  add_meet_stages(r, rv);
  Pipeline p = parse_pipeline(json::parse(R"({"pipeline": "t", "stages": [
      {"id": "x", "stage": "meet", "inputs": ["one"]},
      {"id": "y", "stage": "meet", "inputs": ["two"]},
      {"id": "z", "stage": "add", "inputs": ["x", "y"]}]})"),
                              "p.json", r, kSources);
  RunSettings settings;
  settings.threads = 2;
  PipelineResult res = run_pipeline(p, toy_sources(), {}, settings);
  EXPECT_EQ(toys::value(res.outputs.at("z")), 5);
}

TEST(PipelineRunner, FanOutItemsRunConcurrently) {
  StageRegistry r;
  toys::register_toys(r);
  Rendezvous rv;
  rv.expected = 2;
  add_meet_stages(r, rv);
  Pipeline p = parse_pipeline(
      json::parse(R"({"pipeline": "t", "stages": [{"id": "m", "stage": "meet_each", "inputs": ["list"]}]})"), "p.json", r,
      kSources);
  RunSettings settings;
  settings.threads = 2;
  ArtifactMap sources = toy_sources();
  sources["list"] = toys::number_list({{"p", 1}, {"q", 2}});
  PipelineResult res = run_pipeline(p, sources, {}, settings);
  EXPECT_EQ(dynamic_cast<const CollectionArtifact&>(*res.outputs.at("m")).value<toys::Number>("q").v, 2);
}

TEST(PipelineRunner, StageInputErrorPropagatesAsInputErrorNamingTheStage) {
  StageRegistry r;
  toys::register_toys(r);
  toys::reset_calls();
  Pipeline p = parse_pipeline(json::parse(R"({"pipeline": "t", "stages": [
      {"id": "bad", "stage": "fail_input", "inputs": ["one"]},
      {"id": "after", "stage": "square", "inputs": ["bad"]}]})"),
                              "p.json", r, kSources);
  try {
    run_pipeline(p, toy_sources(), {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "thing.json");
    EXPECT_EQ(e.field(), "/x");
    EXPECT_EQ(std::string(e.what()), "thing.json:/x: bad thing (in stage 'bad')");
  }
  EXPECT_EQ(toys::calls("square"), 0);  // its consumer never ran
}

TEST(PipelineRunner, OtherFailuresBecomeInternalErrorsNamingTheStage) {
  StageRegistry r;
  toys::register_toys(r);
  Pipeline p = parse_pipeline(
      json::parse(R"({"pipeline": "t", "stages": [{"id": "oops", "stage": "fail_other", "inputs": ["one"]}]})"), "p.json",
      r, kSources);
  try {
    run_pipeline(p, toy_sources(), {});
    FAIL() << "no error";
  } catch (const InputError&) {
    FAIL() << "an InputError";
  } catch (const InternalError& e) {
    EXPECT_EQ(std::string(e.what()), "stage 'oops' failed: boom");
  }
}

TEST(PipelineRunner, WrongUseIsAnInternalError) {
  StageRegistry r;
  toys::register_toys(r);
  Stage liar;
  liar.name = "liar";
  liar.output_type = "number";
  liar.run = [](const StageInputs&, const json&, const std::string&, const StageContext&) {
    return StageResult{toys::number_list({}), {}};
  };
  r.add(liar);
  Pipeline p = parse_pipeline(json::parse(R"({"pipeline": "t", "stages": [{"id": "l", "stage": "liar", "inputs": []}]})"),
                              "p.json", r, kSources);
  EXPECT_THROW(run_pipeline(p, toy_sources(), {}), InternalError);  // wrong output type
  ArtifactMap missing = toy_sources();
  missing.erase("two");
  EXPECT_THROW(run_pipeline(p, missing, {}), InternalError);
}

TEST(PipelineRunner, ReportsProgressForEveryRun) {
  StageRegistry r;
  toys::register_toys(r);
  Pipeline p = parse_pipeline(json::parse(kToyPipeline), "p.json", r, kSources);
  std::vector<std::string> started, finished;
  RunSettings settings;
  settings.on_event = [&](const StageEvent& ev) {
    std::string name = ev.id + (ev.item.empty() ? "" : "/" + ev.item);
    if (ev.kind == StageEvent::Kind::started) {
      EXPECT_EQ(ev.record, nullptr);
      started.push_back(name);
    } else {
      ASSERT_NE(ev.record, nullptr);
      EXPECT_EQ(ev.record->name, ev.id);
      // A run finishes after it started.
      EXPECT_NE(std::find(started.begin(), started.end(), name), started.end());
      finished.push_back(name);
    }
  };
  PipelineResult res = run_pipeline(p, toy_sources(), {}, settings);
  EXPECT_EQ(started.size(), res.records.size());
  EXPECT_EQ(finished.size(), res.records.size());
  // "d" needs "c" and "b": it cannot start before both finished.
  auto pos = [](const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) - v.begin(); };
  EXPECT_LT(pos(finished, "c"), pos(finished, "d"));
  EXPECT_LT(pos(finished, "b"), pos(finished, "d"));
}

TEST(PipelineRunner, AFailingItemNamesTheItemAndKeepsTheInputErrorType) {
  StageRegistry r;
  toys::register_toys(r);
  Stage picky;
  picky.name = "picky";
  picky.inputs = {{"list", "number_list"}};
  picky.output_type = "number";
  picky.for_each = "entry";
  picky.items = [](const StageInputs& in, const json&) {
    std::vector<std::string> items;
    for (const auto& [k, v] : in.value<toys::NumberList>("list").entries) items.push_back(k);
    return items;
  };
  picky.run = [](const StageInputs& in, const json&, const std::string& item, const StageContext&) {
    double v = in.value<toys::NumberList>("list").entries.at(item);
    if (v < 0) throw InputError("annotations.json", "/nodes/" + item + "/radius", "expected a positive number");
    return StageResult{toys::number(v), {}};
  };
  r.add(picky);
  Pipeline p = parse_pipeline(
      json::parse(R"({"pipeline": "t", "stages": [{"id": "pk", "stage": "picky", "inputs": ["list"]}]})"), "p.json", r,
      kSources);
  ArtifactMap sources = toy_sources();
  std::map<std::string, double> list;
  for (int i = 0; i < 20; ++i) list["n" + std::to_string(i)] = i == 13 ? -1 : i;
  sources["list"] = toys::number_list(list);
  try {
    run_pipeline(p, sources, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "annotations.json:/nodes/n13/radius: expected a positive number (in stage 'pk', item 'n13')");
  }
}

TEST(PipelineRunner, EveryStageRunsExactlyOnce) {
  StageRegistry r;
  toys::register_toys(r);
  // Many roots, all sorted before their consumers: early roots finish (and launch their
  // consumers) while later roots are still being launched.
  json stages = json::array();
  for (int i = 0; i < 200; ++i) stages.push_back({{"id", "s" + std::to_string(i)}, {"stage", "square"}, {"inputs", {"one"}}});
  for (int i = 0; i < 200; ++i) {
    stages.push_back({{"id", "t" + std::to_string(i)}, {"stage", "add"}, {"inputs", {"s" + std::to_string(i), "two"}}});
  }
  Pipeline p = parse_pipeline(json{{"pipeline", "wide"}, {"stages", stages}}, "p.json", r, kSources);
  RunSettings settings;
  settings.threads = 2;
  for (int round = 0; round < 20; ++round) {
    toys::reset_calls();
    PipelineResult res = run_pipeline(p, toy_sources(), {}, settings);
    ASSERT_EQ(toys::calls("square"), 200);
    ASSERT_EQ(toys::calls("add"), 200);
    ASSERT_EQ(res.records.size(), 400u);
    EXPECT_EQ(toys::value(res.outputs.at("t199")), 7);
  }
}

// A returned output reaches on_output as soon as it is ready, while other stages still
// run (here: stage y waits until the callback for "a" is inside at the same time), once,
// and only for the ids the caller reads.
TEST(PipelineRunner, OnOutputGetsAReturnedOutputWhileOtherStagesRun) {
  StageRegistry r;
  toys::register_toys(r);
  Rendezvous rv;
  add_meet_stages(r, rv);
  Pipeline p = parse_pipeline(json::parse(R"({"pipeline": "t", "stages": [
      {"id": "a", "stage": "add", "inputs": ["one", "two"]},
      {"id": "y", "stage": "meet", "inputs": ["one"]}]})"),
                              "p.json", r, kSources);
  RunSettings settings;
  settings.threads = 2;
  settings.read_before_return = {"a"};
  std::mutex m;
  std::vector<std::string> calls;
  double seen = 0;
  settings.on_output = [&](const std::string& id, const ArtifactPtr& output) {
    {
      std::lock_guard<std::mutex> lock(m);
      calls.push_back(id);
      seen = toys::value(output);
    }
    if (!rv.arrive()) throw InternalError("on_output did not run beside stage y");
  };
  PipelineResult res = run_pipeline(p, toy_sources(), {}, settings);
  EXPECT_EQ(calls, std::vector<std::string>{"a"});
  EXPECT_EQ(seen, 5);
  EXPECT_EQ(toys::value(res.outputs.at("y")), 2);
}

TEST(PipelineRunner, AFailingOnOutputFailsTheRunWithItsError) {
  StageRegistry r;
  toys::register_toys(r);
  Pipeline p = parse_pipeline(json::parse(kToyPipeline), "p.json", r, kSources);
  RunSettings settings;
  settings.read_before_return = {"d"};
  settings.on_output = [](const std::string&, const ArtifactPtr&) {
    throw InputError("out/toy.glb", "", "no space left on device");
  };
  try {
    run_pipeline(p, toy_sources(), resolve_stage_options(r, nullptr, ""), settings);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "out/toy.glb: no space left on device");
  }
}
