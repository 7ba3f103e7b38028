// An artist's edit: one node's radius changes in annotations.json and the job is rerun
// with the same cache. Only the distance fields of the bones touching that node are
// recomputed (two for an elbow), with the stages that need every bone; fusion and
// clean-up are served from the cache, and so are the report's node frames until a click
// moves a node.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "skelseg/synth/synth_scan.h"
#include "support/testing.h"

using namespace skelseg;
using skelseg::testing::read_text;
using skelseg::testing::run_skelseg;
using skelseg::testing::ScratchDir;
using skelseg::testing::write_text;
namespace fs = std::filesystem;

namespace {

nlohmann::json run(const SynthResult& s, const fs::path& annotations, const fs::path& out, const fs::path& cache) {
  auto r = run_skelseg({"run", "--scan", s.scan_dir.string(), "--annotations", annotations.string(), "--out",
                        out.string(), "--cache", cache.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return nlohmann::json::parse(read_text(out / "report.json"));
}

TEST(RerunChangedBones, OneRadiusEditRecomputesOnlyItsBones) {
  ScratchDir dir("rerun-bones");
  SynthOptions o;
  o.cameras = 24;
  o.rings = 2;
  o.width = 320;
  o.height = 240;
  SynthResult s = synth_scan(o, dir / "scan");
  fs::create_directories(dir / "cache");

  nlohmann::json cold = run(s, s.annotations, dir / "out1", dir / "cache");
  size_t distance_runs = 0;
  for (const auto& st : cold["stages"]) {
    EXPECT_EQ(st["cache"], "miss") << st;
    distance_runs += st["name"] == "distance" ? 1 : 0;
  }
  EXPECT_EQ(distance_runs, 17u);  // one per humanoid bone

  nlohmann::json ann = nlohmann::json::parse(read_text(s.annotations));
  ann["skeleton"]["nodes"]["l_elbow"]["radius"] = ann["skeleton"]["nodes"]["l_elbow"]["radius"].get<double>() * 1.3;
  fs::path edited = dir / "edited.json";
  write_text(edited, ann.dump(1));
  nlohmann::json warm = run(s, edited, dir / "out2", dir / "cache");

  std::set<std::string> recomputed_bones;
  std::map<std::string, std::string> cache_of;
  for (const auto& st : warm["stages"]) {
    if (st["name"] == "distance") {
      if (st["cache"] == "miss") {
        recomputed_bones.insert(st["item"].get<std::string>());
        EXPECT_EQ(st["why"], "input changed") << st;
      }
    } else {
      cache_of[st["name"]] = st["cache"];
    }
  }
  EXPECT_EQ(recomputed_bones, (std::set<std::string>{"l_shoulder->l_elbow", "l_elbow->l_wrist"}));
  // Fusion and clean-up never rerun for a radius edit; the skeleton's stages do (cheap),
  // and the model frame, whose output did not change, keeps the fusion a hit. The ground
  // stage keys on the annotations' ground part only: it is not rerun either.
  EXPECT_EQ(cache_of["ground"], "hit");
  EXPECT_EQ(cache_of["fuse"], "hit");
  EXPECT_EQ(cache_of["clean"], "hit");
  EXPECT_EQ(cache_of["index"], "hit");
  EXPECT_EQ(cache_of["segment"], "miss");
  // The report's sections rerun where the mesh changed; the node frames read clicks and
  // node positions only, so a radius edit leaves them a hit.
  EXPECT_EQ(cache_of["figures_mesh"], "miss");
  EXPECT_EQ(cache_of["figures_poses"], "miss");
  EXPECT_EQ(cache_of["figures_nodes"], "hit");
  EXPECT_EQ(cache_of["figures"], "miss");

  // A ground edit reruns the ground stage.
  ann["ground"]["clicks"][0]["pixel"][0] = ann["ground"]["clicks"][0]["pixel"][0].get<double>() + 1.0;
  fs::path ground_edited = dir / "ground_edited.json";
  write_text(ground_edited, ann.dump(1));
  nlohmann::json third = run(s, ground_edited, dir / "out3", dir / "cache");
  for (const auto& st : third["stages"]) {
    if (st["name"] == "ground") {
      EXPECT_EQ(st["cache"], "miss") << st;
    }
    if (st["name"] == "figures_nodes") {
      EXPECT_EQ(st["cache"], "hit") << st;  // nothing of the ground is in them
    }
  }

  // A click edit moves the node: its frames are drawn again.
  ann["skeleton"]["nodes"]["l_elbow"]["clicks"][0]["pixel"][0] =
      ann["skeleton"]["nodes"]["l_elbow"]["clicks"][0]["pixel"][0].get<double>() + 1.0;
  fs::path click_edited = dir / "click_edited.json";
  write_text(click_edited, ann.dump(1));
  nlohmann::json fourth = run(s, click_edited, dir / "out4", dir / "cache");
  size_t node_frame_records = 0;
  for (const auto& st : fourth["stages"]) {
    if (st["name"] == "figures_nodes") {
      ++node_frame_records;
      EXPECT_EQ(st["cache"], "miss") << st;
    }
  }
  EXPECT_EQ(node_frame_records, 1u);
}

}  // namespace
