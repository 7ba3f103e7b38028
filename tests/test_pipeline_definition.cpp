// Pipeline JSON validation, topological order, and stage options from a config.
#include <gtest/gtest.h>

#include "pipeline_toys.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/resolve_stage_options.h"
#include "support/testing.h"

using namespace skelseg;
using nlohmann::json;

namespace {

const std::map<std::string, std::string> kSources = {{"one", "number"}, {"two", "number"}, {"list", "number_list"}};

StageRegistry toy_registry() {
  StageRegistry r;
  toys::register_toys(r);
  return r;
}

// The InputError message of parsing `text` as p.json, or "no error".
std::string pipeline_error(const std::string& text) {
  StageRegistry r = toy_registry();
  try {
    parse_pipeline(json::parse(text), "p.json", r, kSources);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string options_error(const std::string& text) {
  StageRegistry r = toy_registry();
  try {
    resolve_stage_options(r, json::parse(text), "config.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::vector<std::string> order_of(const Pipeline& p) {
  std::vector<std::string> ids;
  for (const auto& n : p.nodes) ids.push_back(n.id);
  return ids;
}

}  // namespace

TEST(PipelineDefinition, ValidPipelineIsSortedTopologicallyInFileOrder) {
  StageRegistry r = toy_registry();
  // Consumers listed before producers; c and b are independent.
  auto p = parse_pipeline(json::parse(R"({"pipeline": "toy", "stages": [
      {"id": "d", "stage": "add", "inputs": ["c", "b"]},
      {"id": "c", "stage": "square", "inputs": ["a"]},
      {"id": "a", "stage": "add", "inputs": ["one", "two"]},
      {"id": "b", "stage": "square", "inputs": ["one"]},
      {"id": "e", "stage": "per_item", "inputs": ["list"], "for_each": "entry"},
      {"id": "f", "stage": "sum", "inputs": ["e"]}]})"),
                          "p.json", r, kSources);
  EXPECT_EQ(p.name, "toy");
  EXPECT_EQ(order_of(p), (std::vector<std::string>{"a", "c", "b", "d", "e", "f"}));
  EXPECT_EQ(p.nodes[0].pointer, "/stages/2");
  EXPECT_EQ(p.nodes[0].stage->name, "add");
}

TEST(PipelineDefinition, EachErrorNamesFileAndPointer) {
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t"})"), "p.json:/stages: required field is missing");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": []})"),
            "p.json:/stages: expected a non-empty array of stages");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "a", "stage": "add", "inputs": ["one", "two"],
                               "colour": 1}]})"),
            "p.json:/stages/0/colour: unknown field \"colour\" (expected one of: id, stage, inputs, for_each)");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "a", "stage": "add", "inputs": ["one", "two"]},
                               {"id": "a", "stage": "square", "inputs": ["one"]}]})"),
            "p.json:/stages/1/id: duplicate stage id \"a\"");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "one", "stage": "square", "inputs": ["two"]}]})"),
            "p.json:/stages/0/id: id \"one\" is already a job input");
  EXPECT_NE(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "a", "stage": "ad", "inputs": ["one"]}]})")
                .find("p.json:/stages/0/stage: unknown stage \"ad\" (known: add, fail_input"),
            std::string::npos);
  EXPECT_NE(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "a", "stage": "add", "inputs": ["one", "three"]}]})")
                .find("p.json:/stages/0/inputs/1: unknown input id \"three\""),
            std::string::npos);
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "a", "stage": "add", "inputs": ["one"]}]})"),
            "p.json:/stages/0/inputs: stage \"add\" takes 2 inputs (a (number), b (number)), got 1");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "a", "stage": "square", "inputs": ["list"]}]})"),
            "p.json:/stages/0/inputs/0: input \"x\" of stage \"square\" expects type number, but \"list\" is "
            "number_list");
  // A fan-out stage offers a collection, not a number.
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "e", "stage": "per_item", "inputs": ["list"]},
                               {"id": "s", "stage": "square", "inputs": ["e"]}]})"),
            "p.json:/stages/1/inputs/0: input \"x\" of stage \"square\" expects type number, but \"e\" is "
            "collection<number>");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "e", "stage": "per_item", "inputs": ["list"],
                               "for_each": "bone"}]})"),
            "p.json:/stages/0/for_each: stage \"per_item\" runs for each \"entry\", not \"bone\"");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "s", "stage": "square", "inputs": ["one"],
                               "for_each": "bone"}]})"),
            "p.json:/stages/0/for_each: stage \"square\" does not fan out");
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "s", "stage": "square", "inputs": "one"}]})"),
            "p.json:/stages/0/inputs: expected an array of input ids, got the string \"one\"");
}

TEST(PipelineDefinition, CyclesAreNamed) {
  EXPECT_EQ(pipeline_error(R"({"pipeline": "t", "stages": [{"id": "s", "stage": "square", "inputs": ["s"]}]})"),
            "p.json:/stages/0/inputs: the stages form a cycle: s <- s");
  std::string e = pipeline_error(R"({"pipeline": "t", "stages": [
      {"id": "ok", "stage": "square", "inputs": ["one"]},
      {"id": "x", "stage": "add", "inputs": ["ok", "z"]},
      {"id": "y", "stage": "square", "inputs": ["x"]},
      {"id": "z", "stage": "square", "inputs": ["y"]}]})");
  EXPECT_EQ(e, "p.json:/stages/1/inputs: the stages form a cycle: x <- z <- y <- x");
}

TEST(PipelineDefinition, ReadsFilesAndNamesMissingOnes) {
  skelseg::testing::ScratchDir dir("pipeline_definition");
  StageRegistry r = toy_registry();
  skelseg::testing::write_text(dir / "p.json", R"({"pipeline": "t", "stages": [{"id": "s", "stage": "square", "inputs": ["one"]}]})");
  Pipeline p = read_pipeline(dir / "p.json", r, kSources);
  EXPECT_EQ(p.file, (dir / "p.json").string());
  ASSERT_EQ(p.nodes.size(), 1u);
  try {
    read_pipeline(dir / "missing.json", r, kSources);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "missing.json").string());
  }
}

TEST(PipelineDefinition, MalformedStagesAreInternalErrorsAtRegistration) {
  StageRegistry r;
  Stage s;
  s.name = "x";
  s.output_type = "number";
  EXPECT_THROW(r.add(s), InternalError);  // no run function
  s.run = [](const StageInputs&, const json&, const std::string&, const StageContext&) { return StageResult{}; };
  s.for_each = "bone";
  EXPECT_THROW(r.add(s), InternalError);  // for_each without items
  s.for_each = "";
  r.add(s);
  EXPECT_THROW(r.add(s), InternalError);  // duplicate
}

TEST(StageOptions, DefaultsAndOverrides) {
  StageRegistry r = toy_registry();
  StageOptions none = resolve_stage_options(r, nullptr, "");
  EXPECT_EQ(none.at("square"), json({{"max", 1e9}}));
  EXPECT_EQ(none.at("sum"), json::object());
  StageOptions o = resolve_stage_options(r, json::parse(R"({"format": "x", "square": {"max": 5}})"), "config.json");
  EXPECT_EQ(o.at("square").at("max").get<double>(), 5.0);
  EXPECT_TRUE(o.at("square").at("max").is_number_float());  // 5 and 5.0 key alike
  EXPECT_EQ(o.at("add"), json({{"offset", 0.0}}));
  EXPECT_EQ(options_for(o, *r.find("square")).dump(), R"({"max":5.0})");
}

TEST(StageOptions, ErrorsNameConfigFileAndPointer) {
  EXPECT_EQ(options_error(R"({"square": {"maxx": 5}})"),
            "config.json:/square/maxx: unknown field \"maxx\" (expected one of: max)");
  EXPECT_NE(options_error(R"({"sqare": {"max": 5}})").find("config.json:/sqare: unknown field \"sqare\""),
            std::string::npos);
  EXPECT_EQ(options_error(R"({"square": {"max": "big"}})"),
            "config.json:/square/max: expected a number, got the string \"big\"");
  EXPECT_EQ(options_error(R"({"square": 3})"), "config.json:/square: expected an object of options, got 3");
}

TEST(StageOptions, SharedSectionsGiveEachStageOnlyItsKeys) {
  StageRegistry r;
  auto noop = [](const StageInputs&, const json&, const std::string&, const StageContext&) { return StageResult{}; };
  Stage a;
  a.name = "a";
  a.options_section = "cleanup";
  a.default_options = {{"k1", 1}, {"nested", {{"deep", true}}}};
  a.output_type = "number";
  a.run = noop;
  Stage b = a;
  b.name = "b";
  b.default_options = {{"k2", "s"}};
  r.add(a);
  r.add(b);
  StageOptions o = resolve_stage_options(
      r, json::parse(R"({"cleanup": {"k1": 7, "k2": "t", "nested": {"deep": false}}})"), "c.json");
  EXPECT_EQ(o.at("a"), json::parse(R"({"k1": 7, "nested": {"deep": false}})"));
  EXPECT_EQ(o.at("b"), json::parse(R"({"k2": "t"})"));
  try {
    resolve_stage_options(r, json::parse(R"({"cleanup": {"nested": {"deeper": 1}}})"), "c.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "c.json");
    EXPECT_EQ(e.field(), "/cleanup/nested/deeper");
  }
  try {
    resolve_stage_options(r, json::parse(R"({"cleanup": {"k1": 1.5}})"), "c.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "/cleanup/k1");
  }
}
