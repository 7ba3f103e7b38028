// `skelseg run` with the built-in scan_to_rig pipeline on a synthetic scan: the report's
// ground, nodes, model frame and clean-up sections against the generator's truth, and
// annotation errors that only the pipeline's stages can see.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "skelseg/core/json_geometry.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "skelseg/skeleton/toy_facing_yaw.h"
#include "support/testing.h"

using namespace skelseg;
using skelseg::testing::read_text;
using skelseg::testing::run_skelseg;
using skelseg::testing::ScratchDir;
using skelseg::testing::write_text;
namespace fs = std::filesystem;

namespace {

class ScanToRigReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("scan-to-rig");
    SynthOptions o;
    o.toy = "humanoid";
    o.seed = 11;
    o.tilt_deg = 30;
    o.cameras = 24;
    o.rings = 2;
    synth_ = new SynthResult(synth_scan(o, dir_->path() / "scan"));
  }
  static void TearDownTestSuite() {
    delete synth_;
    delete dir_;
  }
  static ScratchDir* dir_;
  static SynthResult* synth_;
  static const Truth& synth_truth() {
    static const Truth truth = read_truth(synth_->truth);
    return truth;
  }
  static Eigen::Isometry3d truth_model_to_world() { return synth_truth().world_to_model.inverse(); }
};
ScratchDir* ScanToRigReport::dir_ = nullptr;
SynthResult* ScanToRigReport::synth_ = nullptr;

TEST_F(ScanToRigReport, SectionsAgreeWithTruth) {
  fs::path out = dir_->path() / "out";
  auto r = run_skelseg({"run", "--scan", synth_->scan_dir.string(), "--annotations", synth_->annotations.string(),
                        "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  Truth truth = read_truth(synth_->truth);

  std::vector<std::string> stages;
  size_t bone_items = 0;
  for (const auto& s : report["stages"]) {
    if (stages.empty() || stages.back() != s["name"]) stages.push_back(s["name"]);
    bone_items += s["name"] == "distance" ? 1 : 0;
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"ground", "skeleton", "frame", "fuse", "clean", "colors", "index", "radii",
                                              "distance", "segment", "surface", "mesh", "weights", "texture", "skin",
                                              "figures_nodes", "figures_mesh", "figures_removed", "figures_poses",
                                              "figures_texture", "figures"}));
  EXPECT_EQ(bone_items, 17u);

  // The rig files and the page, named in the report and present (judged in
  // test_rig_truth.cpp and test_report_html.cpp).
  const std::string name = report["name"].get<std::string>();
  EXPECT_EQ(report["outputs"]["glb"], name + ".glb");
  EXPECT_EQ(report["outputs"]["fbx"], name + ".fbx");
  EXPECT_EQ(report["outputs"]["html"], "report.html");
  for (const std::string& file : {name + ".glb", name + ".fbx", std::string("report.html")})
    EXPECT_GT(fs::file_size(out / file), 1000u) << file;
  // The fused volume is written only when asked for (--write-volume).
  EXPECT_FALSE(report["outputs"].contains("tsdf_vdb"));
  EXPECT_FALSE(fs::exists(out / (name + ".tsdf.vdb")));
  const std::string html = read_text(out / "report.html");
  EXPECT_NE(html.find("Test poses"), std::string::npos);
  EXPECT_NE(html.find("Nodes on the annotated frames"), std::string::npos);
  EXPECT_NE(html.find("<h2>Texture</h2>"), std::string::npos);

  // Mesh: closed, a few parts at most (the toy, and specks the clean-up keeps).
  EXPECT_TRUE(report["mesh"]["watertight"].get<bool>()) << report["mesh"];
  EXPECT_EQ(report["mesh"]["open_edges"].get<int64_t>(), 0);
  EXPECT_GT(report["mesh"]["triangles"].get<int64_t>(), 10000);
  EXPECT_LE(report["mesh"]["parts"].get<int64_t>(), 5);

  // Segmentation: (nearly) every solid voxel is reached by some bone: only specks cut off
  // from the toy (the clean-up keeps small floating pieces) are not; every bone owns voxels.
  EXPECT_LT(report["segmentation"]["unreachable_voxels"].get<double>(),
            0.001 * report["cleanup"]["solid_voxels"].get<double>());
  ASSERT_EQ(report["segmentation"]["voxels_per_bone"].size(), 17u);
  for (const auto& n : report["segmentation"]["voxels_per_bone"]) EXPECT_GT(n.get<int64_t>(), 0);
  // Every bone's shape holds solid voxels: no seed warnings.
  EXPECT_EQ(report["segmentation"]["warnings"], nlohmann::json::array());

  // Ground: the fitted plane is the true one.
  Eigen::Vector4d plane(report["ground"]["plane_world"][0], report["ground"]["plane_world"][1],
                        report["ground"]["plane_world"][2], report["ground"]["plane_world"][3]);
  EXPECT_GT(plane.head<3>().dot(truth.ground_plane_world.head<3>()), std::cos(M_PI / 180.0));
  EXPECT_NEAR(plane.w(), truth.ground_plane_world.w(), 0.001);
  EXPECT_LT(report["ground"]["rms_mm"].get<double>(), 1.0);

  // world_to_model: rigid, the true up maps to +Y, truth's ground points to y = 0.
  Eigen::Isometry3d w2m = isometry_of(report["world_to_model"]);
  EXPECT_LT((w2m.linear() * w2m.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_GT((w2m.linear() * truth.ground_plane_world.head<3>()).y(), std::cos(M_PI / 180.0));
  Eigen::Vector3d on_ground = -truth.ground_plane_world.w() * truth.ground_plane_world.head<3>();
  EXPECT_NEAR((w2m * on_ground).y(), 0.0, 0.001);

  // Nodes: every template node, with its radius, two reprojection errors under 5 px.
  ASSERT_EQ(report["nodes"].size(), truth.nodes_world.size());
  for (size_t i = 0; i < truth.nodes_world.size(); ++i) {
    const std::string& name = truth.model.tree.names[i];
    const auto& n = report["nodes"][name];
    ASSERT_TRUE(n.is_object()) << name;
    // Click noise is 1.5 px (sd, truncated at 3 sd) in two views at ~0.5 m: see
    // test_ground_and_nodes_truth.cpp for the bound.
    EXPECT_LT((vec3_of(n["position_world"]) - truth.nodes_world[i]).norm(), 0.0065) << name;
    EXPECT_EQ(n["reprojection_px"].size(), 2u) << name;
    for (const auto& e : n["reprojection_px"]) EXPECT_LT(e.get<double>(), 5.0) << name;
    EXPECT_GT(n["radius"].get<double>(), 0) << name;
    EXPECT_NEAR(n["position_model"][1].get<double>(), (truth.world_to_model * truth.nodes_world[i]).y(), 0.005)
        << name;
  }

  // The report's views turn to the toy's front (skeleton/toy_facing_yaw.h) read from the
  // pipeline's nodes: the truth's front (the generator's toy faces its model +Z), carried
  // into the pipeline's model frame, within 4 degrees (seen: 0.5; the model frame's own +Z
  // is 8 degrees off here, and 85-105 on three real-rig cases: test_real_rig_truth).
  {
    std::vector<Eigen::Vector3d> positions;
    for (const std::string& name : truth.model.tree.names) positions.push_back(vec3_of(report["nodes"][name]["position_model"]));
    const double yaw = skelseg::toy_facing_yaw(truth.model.tree, positions);
    Eigen::Vector3d front = w2m.linear() * (truth.world_to_model.inverse().linear() * Eigen::Vector3d::UnitZ());
    front.y() = 0;
    const double want = std::atan2(front.x(), front.z());
    EXPECT_LT(std::abs(std::remainder(yaw - want, 2 * M_PI)), 4 * M_PI / 180) << yaw << " vs " << want;
  }

  // Clean-up counts: a 0.2 m toy at 2 mm voxels is tens of thousands of solid voxels
  // (the paper's toys: 52k-265k); the ground layers were removed; a bottom cap exists.
  const auto& c = report["cleanup"];
  EXPECT_GT(c["solid_voxels"].get<double>(), 30000);
  EXPECT_LT(c["solid_voxels"].get<double>(), 300000);
  EXPECT_GT(c["voxels_removed_as_ground"].get<double>(), 0);
  EXPECT_GT(c["bottom_cap_voxels"].get<double>(), 0);
}

TEST_F(ScanToRigReport, BoneOffTheToyIsSeededAtTheNearestVoxelWithAWarning) {
  // The left wrist and hand moved 5 cm in front of the toy (model +z, the way the paws
  // face) with 4 mm spheres: the bone l_wrist->l_hand holds no solid voxel; every other
  // bone still does (l_elbow->l_wrist keeps the elbow's sphere).
  nlohmann::json ann = nlohmann::json::parse(read_text(synth_->annotations));
  const Eigen::Isometry3d m2w = truth_model_to_world();
  for (const char* name : {"l_wrist", "l_hand"}) {
    const int i = synth_truth().model.tree.index_of(name);
    const Eigen::Vector3d p = m2w * (synth_truth().world_to_model * synth_truth().nodes_world[i] +
                                     Eigen::Vector3d(0, 0, 0.05));
    ann["skeleton"]["nodes"][name]["position"] = {p.x(), p.y(), p.z()};
    ann["skeleton"]["nodes"][name]["radius"] = 0.004;
  }
  fs::path moved = dir_->path() / "moved_hand.json";
  write_text(moved, ann.dump(1));
  fs::path out = dir_->path() / "out-moved";
  auto r = run_skelseg({"run", "--scan", synth_->scan_dir.string(), "--annotations", moved.string(), "--out",
                        out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("l_wrist->l_hand"), std::string::npos) << "the log warns: " << r.output;
  nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  const auto& warnings = report["segmentation"]["warnings"];
  ASSERT_EQ(warnings.size(), 1u) << warnings.dump();
  EXPECT_EQ(warnings[0]["bone"], "l_wrist->l_hand");
  EXPECT_NE(warnings[0]["message"].get<std::string>().find("nearest"), std::string::npos);
  // Seeded at one voxel, so the bone still owns some voxels and nothing is unreachable
  // that was reachable before.
  for (const auto& s : report["stages"])
    if (s["name"] == "distance" && s["item"] == "l_wrist->l_hand") {
      EXPECT_EQ(s["counts"]["fallback"], 1);
      EXPECT_EQ(s["counts"]["seeds"], 1);
    }
  EXPECT_GT(report["segmentation"]["voxels_per_bone"][6].get<int64_t>(), 0);  // bone 6: l_wrist->l_hand
}

TEST_F(ScanToRigReport, NothingLeftToMeshIsABadInputNotACrash) {
  // A ground margin higher than the toy: the clean-up removes everything.
  const fs::path config = dir_->path() / "all_ground.json";
  write_text(config, R"({"format": "skelseg-config/1", "cleanup": {"ground_margin_voxels": 500}})");
  auto r = run_skelseg({"run", "--scan", synth_->scan_dir.string(), "--annotations", synth_->annotations.string(),
                        "--config", config.string(), "--out", (dir_->path() / "out-empty").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nothing of the toy is left"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "out-empty"));
}

TEST_F(ScanToRigReport, BadMeshSkinAndReportOptionsAreNamed) {  // and the segmentation's
  const std::pair<const char*, const char*> cases[] = {
      {R"({"format": "skelseg-config/1", "mesh": {"cut_gap_voxels": 2.0}})", "/mesh/cut_gap_voxels"},
      {R"({"format": "skelseg-config/1", "mesh": {"bone_by_shape_margin_voxels": -1.0}})",
       "/mesh/bone_by_shape_margin_voxels"},
      {R"({"format": "skelseg-config/1", "mesh": {"target_triangles": -1}})", "/mesh/target_triangles"},
      {R"({"format": "skelseg-config/1", "mesh": {"target_triangles": 1.5}})", "/mesh/target_triangles"},
      {R"({"format": "skelseg-config/1", "mesh": {"simplify_max_error_voxels": 0}})", "/mesh/simplify_max_error_voxels"},
      {R"({"format": "skelseg-config/1", "skin": {"max_influences": 9}})", "/skin/max_influences"},
      {R"({"format": "skelseg-config/1", "skin": {"harmonic_tolerance": 0}})", "/skin/harmonic_tolerance"},
      {R"({"format": "skelseg-config/1", "skin": {"harmonic_tolerance": 0.5}})", "/skin/harmonic_tolerance"},
      {R"({"format": "skelseg-config/1", "report": {"image_size": 3}})", "/report/image_size"},
      // The segmentation's graph cut (segment/label_bones_by_graph_cut.h): a typo in the
      // method, an energy that is not a metric, negative weights, bands or cores out of range.
      {R"({"format": "skelseg-config/1", "segment": {"method": "graphcut"}})", "/segment/method"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_near_weight": 0.2}})", "/segment/cut_near_weight"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_data_weight": -1.0}})", "/segment/cut_data_weight"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_depth_exponent": 9.0}})", "/segment/cut_depth_exponent"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_band": -0.5}})", "/segment/cut_band"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_band_voxels": -2}})", "/segment/cut_band_voxels"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_cycles": 1.5}})", "/segment/cut_cycles"},
      {R"({"format": "skelseg-config/1", "segment": {"cut_core_scale": 0}})", "/segment/cut_core_scale"},
      {R"({"format": "skelseg-config/1", "segment": {"relative_softening_m": -1.0}})", "/segment/relative_softening_m"}};
  int n = 0;
  for (const auto& [text, field] : cases) {
    const fs::path config = dir_->path() / ("bad_options_" + std::to_string(n++) + ".json");
    write_text(config, text);
    auto r = run_skelseg({"run", "--scan", synth_->scan_dir.string(), "--annotations", synth_->annotations.string(),
                          "--config", config.string(), "--out", (dir_->path() / "out-bad-options").string()});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(config.string() + ":" + field), std::string::npos) << field << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir_->path() / "out-bad-options"));
  }
}

TEST_F(ScanToRigReport, NodeOutsideTheVolumeIsNamed) {
  nlohmann::json ann = nlohmann::json::parse(read_text(synth_->annotations));
  // An adjusted position 1 m away from the toy: a typo in a coordinate.
  ann["skeleton"]["nodes"]["head"]["position"] = {5.0, 5.0, 5.0};
  fs::path bad = dir_->path() / "bad_annotations.json";
  write_text(bad, ann.dump(1));
  auto r = run_skelseg({"run", "--scan", synth_->scan_dir.string(), "--annotations", bad.string(), "--out",
                        (dir_->path() / "out-bad").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string() + ":/skeleton/nodes/head"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("outside"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_->path() / "out-bad"));
}

TEST_F(ScanToRigReport, BadClickIsNamedWithItsError) {
  nlohmann::json ann = nlohmann::json::parse(read_text(synth_->annotations));
  auto& click = ann["skeleton"]["nodes"]["l_elbow"]["clicks"][1]["pixel"];
  // 25 px off across the epipolar lines (cameras on a ring: the lines run roughly
  // horizontally; an offset along them is absorbed in depth, as with any two views).
  click[1] = click[1].get<double>() + 25.0;
  fs::path bad = dir_->path() / "bad_click.json";
  write_text(bad, ann.dump(1));
  auto r = run_skelseg({"run", "--scan", synth_->scan_dir.string(), "--annotations", bad.string(), "--out",
                        (dir_->path() / "out-bad-click").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/skeleton/nodes/l_elbow"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("px"), std::string::npos) << r.output;
}

}  // namespace
