// Toy artifact types and stages for the pipeline tests: numbers in, numbers out, so
// every output has an analytic truth.
//   number       {double}                 ValueArtifact<Number>
//   number_list  item name -> double      ValueArtifact<NumberList>, digest_for(item) = that entry
// Stages (all count their real runs in toy_calls()):
//   add(a, b)            a + b + add.offset
//   square(x)            min(x*x, square.max)         (square.max: an option that may not matter)
//   per_item(list)       for each entry e: 2*list[e] + per_item.gain
//   per_item_next(coll)  for each item e of coll: coll[e] + 1
//   sum(coll)            sum of all items
//   fail_input(x)        throws InputError("thing.json", "/x", "bad thing")
//   fail_other(x)        throws std::runtime_error("boom")
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

#include "skelseg/pipeline/run_pipeline.h"
#include "skelseg/pipeline/stage_registry.h"

namespace toys {

struct Number {
  double v = 0;
};
inline void to_json(nlohmann::json& j, const Number& n) { j = n.v; }
inline void from_json(const nlohmann::json& j, Number& n) { n.v = j.get<double>(); }

struct NumberList {
  std::map<std::string, double> entries;
};
inline void to_json(nlohmann::json& j, const NumberList& l) { j = l.entries; }
inline void from_json(const nlohmann::json& j, NumberList& l) { l.entries = j.get<std::map<std::string, double>>(); }

}  // namespace toys

template <>
struct skelseg::ArtifactTraits<toys::Number> : skelseg::JsonArtifactTraits<toys::Number> {
  static constexpr const char* type = "number";
};

template <>
struct skelseg::ArtifactTraits<toys::NumberList> : skelseg::JsonArtifactTraits<toys::NumberList> {
  static constexpr const char* type = "number_list";
  static std::string digest_for(const toys::NumberList& l, const std::string& item) {
    skelseg::Digest d;
    auto it = l.entries.find(item);
    d.text(item).u64(it != l.entries.end());
    if (it != l.entries.end()) d.f64(it->second);
    return d.hex();
  }
};

namespace toys {

using skelseg::ArtifactPtr;
using skelseg::make_artifact;
using skelseg::Stage;
using skelseg::StageContext;
using skelseg::StageInputs;
using skelseg::StageResult;
using nlohmann::json;

// Real runs per stage name (and per "name/item").
inline std::map<std::string, int>& toy_calls() {
  static std::map<std::string, int> calls;
  return calls;
}
inline std::mutex& toy_calls_mutex() {
  static std::mutex m;
  return m;
}
inline void count_call(const std::string& what) {
  std::lock_guard<std::mutex> lock(toy_calls_mutex());
  ++toy_calls()[what];
}
inline int calls(const std::string& what) {
  std::lock_guard<std::mutex> lock(toy_calls_mutex());
  auto it = toy_calls().find(what);
  return it == toy_calls().end() ? 0 : it->second;
}
inline void reset_calls() {
  std::lock_guard<std::mutex> lock(toy_calls_mutex());
  toy_calls().clear();
}

inline ArtifactPtr number(double v) { return make_artifact(Number{v}); }
inline ArtifactPtr number_list(std::map<std::string, double> e) { return make_artifact(NumberList{std::move(e)}); }
inline double value(const ArtifactPtr& a) { return skelseg::value_of<Number>(*a).v; }

inline Stage unary_stage(const std::string& name, std::function<double(double, const json&)> f,
                         const std::string& section = "", json defaults = json::object()) {
  Stage s;
  s.name = name;
  s.options_section = section;
  s.default_options = std::move(defaults);
  s.inputs = {{"x", "number"}};
  s.output_type = "number";
  s.run = [name, f](const StageInputs& in, const json& options, const std::string&, const StageContext&) {
    count_call(name);
    return StageResult{number(f(in.value<Number>("x").v, options)), {{"calls", 1}}};
  };
  return s;
}

// Registers the toy types and stages. `square_version` and `square_code` set square's
// version and code identity (a test file's stages have none of their own).
inline void register_toys(skelseg::StageRegistry& r, int square_version = 1, const std::string& square_code = "") {
  r.add_type<Number>();
  r.add_type<NumberList>();

  Stage add;
  add.name = "add";
  add.options_section = "add";
  add.default_options = {{"offset", 0.0}};
  add.inputs = {{"a", "number"}, {"b", "number"}};
  add.output_type = "number";
  add.run = [](const StageInputs& in, const json& o, const std::string&, const StageContext&) {
    count_call("add");
    double v = in.value<Number>("a").v + in.value<Number>("b").v + o.at("offset").get<double>();
    return StageResult{number(v), {{"sum", v}}};
  };
  r.add(add);

  Stage square = unary_stage(
      "square", [](double x, const json& o) { return std::min(x * x, o.at("max").get<double>()); }, "square",
      {{"max", 1e9}});
  square.version = square_version;
  square.code = square_code;
  r.add(square);

  Stage per_item;
  per_item.name = "per_item";
  per_item.version = 1;
  per_item.options_section = "per_item";
  per_item.default_options = {{"gain", 0.0}};
  per_item.inputs = {{"list", "number_list"}};
  per_item.output_type = "number";
  per_item.for_each = "entry";
  per_item.items = [](const StageInputs& in, const json&) {
    std::vector<std::string> items;
    for (const auto& [k, v] : in.value<NumberList>("list").entries) items.push_back(k);
    return items;
  };
  per_item.run = [](const StageInputs& in, const json& o, const std::string& item, const StageContext&) {
    count_call("per_item");
    count_call("per_item/" + item);
    double v = 2 * in.value<NumberList>("list").entries.at(item) + o.at("gain").get<double>();
    return StageResult{number(v), {{"value", v}}};
  };
  r.add(per_item);

  Stage next;
  next.name = "per_item_next";
  next.inputs = {{"values", skelseg::collection_type("number")}};
  next.output_type = "number";
  next.for_each = "entry";
  next.items = [](const StageInputs& in, const json&) { return in.collection("values").items(); };
  next.run = [](const StageInputs& in, const json&, const std::string& item, const StageContext&) {
    count_call("per_item_next/" + item);
    return StageResult{number(in.collection("values").value<Number>(item).v + 1), {}};
  };
  r.add(next);

  Stage sum;
  sum.name = "sum";
  sum.inputs = {{"values", skelseg::collection_type("number")}};
  sum.output_type = "number";
  sum.run = [](const StageInputs& in, const json&, const std::string&, const StageContext&) {
    count_call("sum");
    const auto& c = in.collection("values");
    double total = 0;
    for (const auto& item : c.items()) total += c.value<Number>(item).v;
    return StageResult{number(total), {{"items", c.size()}}};
  };
  r.add(sum);

  Stage fail_input = unary_stage("fail_input", [](double, const json&) -> double {
    throw skelseg::InputError("thing.json", "/x", "bad thing");
  });
  r.add(fail_input);
  Stage fail_other = unary_stage("fail_other", [](double, const json&) -> double {
    throw std::runtime_error("boom");
  });
  r.add(fail_other);
}

}  // namespace toys
