// The stages' code identities (pipeline/stage_code_digest.h, cmake/stage_code_digests.cmake;
// issue 26 item 5): the build's table is the sources' own, a changed stage source changes
// its own stages' identity and no other's, and every built-in stage carries one. The
// generator is run on a scratch copy of the sources, as a build would run it after the edit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "skelseg/pipeline/stage_code_digest.h"
#include "skelseg/pipeline/stage_registry.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using skelseg::testing::ScratchDir;

namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// Runs the build's generator over `src` (a folder holding skelseg/); its table.
std::map<std::string, std::string> generate(const fs::path& src, const fs::path& out) {
  const fs::path script = skelseg::testing::repo_dir() / "cmake" / "stage_code_digests.cmake";
  auto r = skelseg::testing::run_shell(quoted(SKELSEG_CMAKE) + " -DSOURCE_DIR=" + quoted(src.string()) +
                                       " -DOUTPUT=" + quoted(out.string()) + " -P " + quoted(script.string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string text = skelseg::testing::read_text(out);
  std::map<std::string, std::string> table;
  static const std::regex entry(R"re(\{"([^"]+)", "([0-9a-f]{32})"\})re");
  for (std::sregex_iterator it(text.begin(), text.end(), entry), end; it != end; ++it) table[(*it)[1]] = (*it)[2];
  return table;
}

void append(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::app) << text;
}

// The registration files whose identity differs between two tables.
std::set<std::string> changed(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  std::set<std::string> out;
  for (const auto& [name, digest] : a)
    if (!b.count(name) || b.at(name) != digest) out.insert(name);
  for (const auto& [name, digest] : b)
    if (!a.count(name)) out.insert(name);
  return out;
}

TEST(StageCodeDigest, TheBuiltTableIsTheSourcesOwn) {
  ScratchDir dir("stage_code_built");
  const auto table = generate(skelseg::testing::repo_dir() / "src", dir / "table.cpp");
  EXPECT_GE(table.size(), 8u);
  EXPECT_EQ(table, skelseg::stage_code_digests()) << "the sources changed since this build: rebuild";
}

TEST(StageCodeDigest, AChangedStageSourceChangesOnlyTheStagesThatReachIt) {
  ScratchDir dir("stage_code_scratch");
  const fs::path src = dir / "src";
  fs::create_directories(src);
  fs::copy(skelseg::testing::repo_dir() / "src" / "skelseg", src / "skelseg", fs::copy_options::recursive);
  const auto base = generate(src, dir / "base.cpp");
  ASSERT_TRUE(base.count("skin/register_skin_stages.cpp"));

  // One algorithm of the skinning: only the skin module's stages.
  append(src / "skelseg/skin/harmonic_bone_weights.cpp", "\n// changed\n");
  const auto skin = generate(src, dir / "skin.cpp");
  EXPECT_EQ(changed(base, skin), std::set<std::string>{"skin/register_skin_stages.cpp"});

  // The fusion's integration: the fusion stages, not the skinning, the mesh, the cuts or the report.
  append(src / "skelseg/fusion/integrate_frame.cpp", "\n// changed\n");
  const auto fused = generate(src, dir / "fused.cpp");
  const auto moved = changed(skin, fused);
  EXPECT_TRUE(moved.count("fusion/register_fusion_stages.cpp"));
  for (const char* untouched : {"skin/register_skin_stages.cpp", "mesh/register_mesh_stages.cpp",
                                "segment/register_segment_stages.cpp", "distance/register_distance_stages.cpp",
                                "report/register_report_stages.cpp", "skeleton/register_skeleton_stages.cpp"})
    EXPECT_FALSE(moved.count(untouched)) << untouched;

  // A header every stage reads changes every identity.
  append(src / "skelseg/pipeline/stage.h", "\n// changed\n");
  const auto all = generate(src, dir / "all.cpp");
  EXPECT_EQ(changed(fused, all).size(), base.size());

  // Undone, the identities are the first ones again (content, not time, is keyed).
  fs::remove_all(src / "skelseg");
  fs::copy(skelseg::testing::repo_dir() / "src" / "skelseg", src / "skelseg", fs::copy_options::recursive);
  EXPECT_EQ(generate(src, dir / "again.cpp"), base);
}

TEST(StageCodeDigest, EveryBuiltinStageCarriesItsModulesIdentity) {
  skelseg::StageRegistry registry;
  skelseg::register_builtin_stages(registry);
  const auto& table = skelseg::stage_code_digests();
  std::map<std::string, std::string> code_of;
  for (const auto& stage : registry.stages()) {
    EXPECT_EQ(stage->code.size(), 32u) << stage->name;
    code_of[stage->name] = stage->code;
  }
  EXPECT_EQ(code_of["fuse_tsdf_model"], table.at("fusion/register_fusion_stages.cpp"));
  EXPECT_EQ(code_of["bone_weights"], table.at("skin/register_skin_stages.cpp"));
  EXPECT_EQ(code_of["skin_weights"], code_of["bone_weights"]);  // one registration file
  EXPECT_NE(code_of["bone_weights"], code_of["assign_and_cut"]);
  EXPECT_NE(code_of["mesh_with_cuts"], code_of["bone_distance"]);
}

TEST(StageCodeDigest, LooksUpByThePathAfterTheLastSkelsegFolder) {
  const std::string skin = skelseg::stage_code_digests().at("skin/register_skin_stages.cpp");
  EXPECT_EQ(skelseg::stage_code_digest("../src/skelseg/skin/register_skin_stages.cpp"), skin);
  EXPECT_EQ(skelseg::stage_code_digest("/farm/skelseg/src/skelseg/skin/register_skin_stages.cpp"), skin);
  EXPECT_EQ(skelseg::stage_code_digest("/work/tests/pipeline_toys.h"), "");
  EXPECT_EQ(skelseg::stage_code_digest("skelseg/skin/no_such_file.cpp"), "");
}

}  // namespace
