// configs/ and docs/options.md: the presets load, resolve and run; every option the
// stages read is documented once with its default, unit and the stages that read it
// (checked against the stage registry, so the table cannot go stale); an unknown key is
// an error naming the file and the key.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "skelseg/core/json_reader.h"
#include "skelseg/pipeline/resolve_stage_options.h"
#include "skelseg/pipeline/stage_registry.h"
#include "skelseg/synth/synth_scan.h"
#include "support/small_synth_scan.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

struct OptionFacts {
  nlohmann::json default_value;
  std::set<std::string> stages;
};

// "section.key[.sub...]" -> default and reading stages, from the registry.
void flatten(const std::string& prefix, const nlohmann::json& defaults, const std::string& stage,
             std::map<std::string, OptionFacts>& out) {
  for (auto it = defaults.begin(); it != defaults.end(); ++it) {
    const std::string path = prefix + "." + it.key();
    if (it->is_object()) {
      flatten(path, *it, stage, out);
      continue;
    }
    OptionFacts& f = out[path];
    f.default_value = *it;
    f.stages.insert(stage);
  }
}

std::map<std::string, OptionFacts> registry_options() {
  StageRegistry registry;
  register_builtin_stages(registry);
  std::map<std::string, OptionFacts> out;
  for (const auto& stage : registry.stages())
    if (!stage->options_section.empty()) flatten(stage->options_section, stage->default_options, stage->name, out);
  return out;
}

struct DocRow {
  std::string default_text, unit, stages, meaning;
};

// The option table's rows: | `option` | `default` | unit | `stage`, ... | meaning |
std::map<std::string, DocRow> doc_rows(const std::string& text, std::vector<std::string>* duplicates) {
  std::map<std::string, DocRow> rows;
  std::regex row(R"(^\| `([a-z_]+\.[a-z_.]+)` \| `([^`]*)` \| ([^|]*) \| ([^|]*) \| ([^|]*) \|$)");
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    if (rows.count(m[1])) duplicates->push_back(m[1]);
    rows[m[1]] = DocRow{m[2], m[3], m[4], m[5]};
  }
  return rows;
}

std::set<std::string> backticked(const std::string& cell) {
  std::set<std::string> out;
  std::regex word("`([^`]+)`");
  for (auto it = std::sregex_iterator(cell.begin(), cell.end(), word); it != std::sregex_iterator(); ++it)
    out.insert((*it)[1]);
  return out;
}

TEST(OptionsDoc, EveryOptionOnceWithItsDefaultUnitAndStages) {
  std::vector<std::string> duplicates;
  const auto rows = doc_rows(read_text(repo_dir() / "docs" / "options.md"), &duplicates);
  const auto options = registry_options();
  EXPECT_TRUE(duplicates.empty()) << "listed twice: " << duplicates.front();
  ASSERT_GE(options.size(), 20u);
  for (const auto& [name, facts] : options) {
    auto it = rows.find(name);
    if (it == rows.end()) {
      ADD_FAILURE() << "docs/options.md does not document " << name << " (default " << facts.default_value << ")";
      continue;
    }
    const DocRow& row = it->second;
    nlohmann::json documented = nlohmann::json::parse(row.default_text, nullptr, false);
    EXPECT_EQ(documented, facts.default_value) << name << ": documented default " << row.default_text;
    EXPECT_EQ(documented.is_number_integer(), facts.default_value.is_number_integer())
        << name << ": a whole-number default must be documented as one (and a real one with a point)";
    std::set<std::string> want = facts.stages;
    EXPECT_EQ(backticked(row.stages), want) << name << ": read by";
    EXPECT_FALSE(row.unit.find_first_not_of(' ') == std::string::npos) << name << ": no unit";
    EXPECT_GE(row.meaning.size(), 10u) << name << ": no meaning";
  }
  for (const auto& [name, row] : rows)
    EXPECT_TRUE(options.count(name)) << "docs/options.md documents " << name << ", which no stage reads";
}

TEST(OptionsDoc, DefaultConfigHoldsEveryDocumentedOption) {
  // configs/default.json (checked elsewhere to equal `skelseg config`) and the table agree.
  nlohmann::json config = nlohmann::json::parse(read_text(repo_dir() / "configs" / "default.json"));
  for (const auto& [name, facts] : registry_options()) {
    nlohmann::json::json_pointer p("/" + std::regex_replace(name, std::regex("\\."), "/"));
    ASSERT_TRUE(config.contains(p)) << name;
    EXPECT_EQ(config[p], facts.default_value) << name;
  }
}

// Resolves a config file through the registry as `skelseg run` does.
StageOptions resolve_file(const fs::path& file) {
  StageRegistry registry;
  register_builtin_stages(registry);
  return resolve_stage_options(registry, read_json_file(file), file.string());
}

TEST(Presets, EachResolvesWithItsGrid) {
  const std::map<std::string, int> resolution = {{"default.json", 128}, {"draft.json", 96}, {"fine.json", 256}};
  std::set<std::string> found;
  for (const auto& e : fs::directory_iterator(repo_dir() / "configs")) {
    if (e.path().extension() != ".json") continue;
    const std::string name = e.path().filename().string();
    found.insert(name);
    StageOptions options;
    ASSERT_EQ(error_of([&] { options = resolve_file(e.path()); }), "no error") << name;
    auto it = resolution.find(name);
    if (it == resolution.end()) continue;
    EXPECT_EQ(options.at("model_frame")["volume"]["resolution"], it->second) << name;
    EXPECT_EQ(options.at("fuse_tsdf")["volume"]["resolution"], it->second) << name;
    // The presets' grid must win over a scan's volume hint.
    if (name != "default.json") {
      EXPECT_EQ(options.at("model_frame")["volume"]["use_scan_hint"], false) << name;
    }
    // Everything else stays the paper's.
    EXPECT_EQ(options.at("assign_and_cut"), resolve_file(repo_dir() / "configs" / "default.json").at("assign_and_cut"));
  }
  for (const auto& [name, r] : resolution) EXPECT_TRUE(found.count(name)) << "configs/" << name << " is missing";
}

class PresetRuns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("presets");
    SynthResult r = small_synth_scan(dir_->path() / "scan");
    scan_ = r.scan_dir;
    annotations_ = r.annotations;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::vector<std::string> run_args(const fs::path& config) {
    return {"run", "--scan", scan_.string(), "--annotations", annotations_.string(), "--config", config.string()};
  }
  static std::unique_ptr<ScratchDir> dir_;
  static fs::path scan_, annotations_;
};
std::unique_ptr<ScratchDir> PresetRuns::dir_;
fs::path PresetRuns::scan_, PresetRuns::annotations_;

nlohmann::json stage_record(const nlohmann::json& report, const std::string& name) {
  for (const auto& s : report["stages"])
    if (s["name"] == name) return s;
  return nullptr;
}

TEST_F(PresetRuns, DraftRunsWholeAtItsGrid) {
  fs::path out = dir_->path() / "out-draft";
  std::vector<std::string> args = run_args(repo_dir() / "configs" / "draft.json");
  args.insert(args.end(), {"--out", out.string()});
  auto r = run_skelseg(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  EXPECT_EQ(stage_record(report, "frame")["counts"]["resolution"], 96);
  EXPECT_EQ(stage_record(report, "fuse")["counts"]["resolution"], 96);
  EXPECT_GT(report["mesh"]["triangles"].get<int>(), 1000);
  EXPECT_TRUE(fs::exists(out / (report["name"].get<std::string>() + ".glb")));
}

TEST_F(PresetRuns, FineSetsUpItsGrid) {
  // The whole fine run takes several seconds; its grid is decided by the model frame.
  ScratchDir cache("presets-cache");
  std::vector<std::string> args = run_args(repo_dir() / "configs" / "fine.json");
  args.insert(args.end(), {"--until", "frame", "--cache", cache.path().string()});
  std::string cmd = "'" + skelseg_binary().string() + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  const fs::path err = dir_->path() / "fine-stderr.txt";  // apart from stdout, the partial run's report
  auto r = run_shell("(" + cmd + " 2>'" + err.string() + "')");
  ASSERT_EQ(r.exit_code, 0) << r.output << read_text(err);
  nlohmann::json report = nlohmann::json::parse(r.output);
  EXPECT_EQ(stage_record(report, "frame")["counts"]["resolution"], 256) << r.output;
  EXPECT_TRUE(stage_record(report, "fuse").is_null()) << "a partial run until the frame must not fuse";
}

TEST_F(PresetRuns, UnknownOrMistypedKeysAreErrorsNamingThem) {
  const fs::path bad = dir_->path() / "bad.json";
  auto expect_error = [&](const std::string& config, const std::string& message) {
    write_text(bad, config);
    std::vector<std::string> args = run_args(bad);
    args.insert(args.end(), {"--out", (dir_->path() / "out-bad").string()});
    auto r = run_skelseg(args);
    EXPECT_EQ(r.exit_code, 2) << config << "\n" << r.output;
    EXPECT_NE(r.output.find(bad.string() + ":" + message), std::string::npos) << config << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir_->path() / "out-bad"));
  };
  expect_error(R"({"fusion": {"volume": {"resolutoin": 96}}})", "/fusion/volume/resolutoin: unknown field \"resolutoin\"");
  expect_error(R"({"fusoin": {"volume": {"resolution": 96}}})", "/fusoin: unknown field \"fusoin\"");
  expect_error(R"({"segment": {"cut_threshold": 2.5}})", "/segment/cut_threshold");
  expect_error(R"({"mesh": {"bone_by_shape": "yes"}})", "/mesh/bone_by_shape");
  expect_error(R"({"format": "skelseg-config/2"})", "/format");
}

}  // namespace
