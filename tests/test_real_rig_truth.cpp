// skelseg's rig on scans of real artist-rigged characters (issue 23), judged by the
// artists' own skin weights: `skelseg synth --model --pose` poses each model of
// tests/data/rig_cases/cases.json into a contact pose, scans it, and keeps the posed mesh
// and its weights summed onto the template's nodes as truth (synth/rigged_toy.h). The
// built-in pipeline runs in process on each scan and its rig is scored by
// synth/score_rig_against_truth.h: dominant-joint accuracy, gross errors, weight L1,
// cross-part triangles, closed parts. The scores are printed per case (the README and
// bench/README.md carry them beside Blender's bone heat, from `bash bench/run.sh rig`).
//
// Also here: the judge judged. The artist's own mesh scored against its truth is perfect;
// a rig that hands every vertex to the root scores as it must; the scan is the posed mesh
// (depth against the truth surface); the clicked nodes lie inside the limbs.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <map>

#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/skin/register_skin_stages.h"
#include "skelseg/synth/read_model_pose.h"
#include "skelseg/synth/read_rigged_model.h"
#include "skelseg/synth/rigged_toy.h"
#include "skelseg/synth/score_rig_against_truth.h"
#include "skelseg/skeleton/toy_facing_yaw.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "support/export_test_rig.h"
#include "support/rig_cases.h"
#include "support/synth_pipeline.h"
#include "support/testing.h"

namespace {

using namespace skelseg;
using skelseg::testing::RigCase;
using skelseg::testing::ScratchDir;
namespace fs = std::filesystem;

// The truth's outer surface (world frame; the triangles seen from outside and their
// corners) with its own weights.
struct TruthSurface {
  std::vector<Eigen::Vector3d> world;
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<NodeWeights> weights;
};
TruthSurface truth_surface(const Truth& t) {
  const RiggedToy& toy = *t.model.rigged;
  const Eigen::Isometry3d model_to_world = t.world_to_model.inverse();
  TruthSurface s;
  std::vector<int32_t> remap(toy.positions.size(), -1);
  for (size_t i = 0; i < toy.triangles.size(); ++i) {
    if (!toy.outer[i]) continue;
    std::array<int32_t, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      const int32_t v = toy.triangles[i][size_t(c)];
      if (remap[size_t(v)] < 0) {
        remap[size_t(v)] = int32_t(s.world.size());
        s.world.push_back(model_to_world * toy.positions[size_t(v)]);
        NodeWeights w;
        for (int k = 0; k < toy.node_count(); ++k)
          if (toy.node_weights[size_t(v) * size_t(toy.node_count()) + size_t(k)] > 0)
            w.emplace_back(k, toy.node_weights[size_t(v) * size_t(toy.node_count()) + size_t(k)]);
        s.weights.push_back(w);
      }
      tri[size_t(c)] = remap[size_t(v)];
    }
    s.triangles.push_back(tri);
  }
  return s;
}

TEST(RealRigTruth, TheArtistsOwnMeshScoresPerfectlyAndARootOnlyRigDoesNot) {
  for (const RigCase& c : skelseg::testing::rig_cases()) {
    ScratchDir dir("rig-self-" + c.name);
    const SynthResult s = synth_scan(c.options, dir / "scan");
    const Truth t = read_truth(s.truth);
    ASSERT_TRUE(t.is_rigged()) << c.name;
    EXPECT_EQ(t.toy, "model");
    TruthSurface surface = truth_surface(t);
    const RigScores self = score_rig_against_truth(t, surface.world, surface.triangles, surface.weights);
    EXPECT_EQ(self.far, 0) << c.name;
    EXPECT_GT(self.dominant_accuracy, 0.995) << c.name;  // ties at exact corners aside
    EXPECT_EQ(self.gross_errors, 0.0) << c.name;
    EXPECT_LT(self.weight_l1, 1e-4) << c.name;
    EXPECT_EQ(self.cross_part_triangles, 0) << c.name;
    // Every vertex's weight on the root: right only where the artist put the root first.
    for (auto& w : surface.weights) w = {{t.model.tree.root(), 1.0f}};
    const RigScores all_root = score_rig_against_truth(t, surface.world, surface.triangles, surface.weights);
    EXPECT_LT(all_root.dominant_accuracy, 0.6) << c.name;
    EXPECT_GT(all_root.gross_errors, 0.2) << c.name;  // the limbs' ends are far from the root
    EXPECT_GT(all_root.weight_l1, 0.8) << c.name;
    std::printf("%s: %lld outer truth vertices; a root-only rig: dominant %.3f, gross %.3f, L1 %.3f\n", c.name.c_str(),
                (long long)self.vertices, all_root.dominant_accuracy, all_root.gross_errors, all_root.weight_l1);
  }
}

TEST(RealRigTruth, TheScanIsThePosedMeshAndTheNodesLieInsideTheLimbs) {
  const RigCase c = skelseg::testing::rig_cases().front();
  ScratchDir dir("rig-scan-" + c.name);
  SynthOptions o = c.options;
  o.noise = false;
  const SynthResult s = synth_scan(o, dir / "scan");
  const Truth t = read_truth(s.truth);
  const Scan scan = read_scan(s.scan_dir);
  // Depth: every pixel that shows the character back-projects onto the truth surface.
  int64_t toy_pixels = 0, off = 0;
  const Intrinsics& K = scan.depth_intrinsics;
  for (size_t f = 0; f < scan.frames.size(); f += 6) {
    const cv::Mat depth = load_depth(scan, f);
    for (int y = 0; y < depth.rows; y += 2)
      for (int x = 0; x < depth.cols; x += 2) {
        const double z = depth.at<uint16_t>(y, x) / scan.depth_scale;
        if (!(z > 0)) continue;
        const Eigen::Vector3d p_cam((x - K.cx) / K.fx * z, (y - K.cy) / K.fy * z, z);
        const Eigen::Vector3d p = scan.frames[f].camera_to_world * p_cam;
        if (std::abs(t.distance_to_slab(p)) < 0.003) continue;  // the ground
        ++toy_pixels;
        off += std::abs(t.distance_to_surface(p)) > 0.0015;  // 1 mm quantisation, grazing rays
      }
  }
  EXPECT_GT(toy_pixels, 2000);
  EXPECT_LT(double(off) / double(toy_pixels), 0.01) << off << " of " << toy_pixels;
  // Nodes: inside the character (or within a millimetre of it), radius positive and below
  // the character's size.
  for (int n = 0; n < t.model.tree.size(); ++n) {
    const double d = t.distance_to_surface(t.nodes_world[size_t(n)]);
    EXPECT_LT(d, 0.001) << t.model.tree.names[size_t(n)];
    EXPECT_GT(t.model.node_radii[size_t(n)], 0.0008) << t.model.tree.names[size_t(n)];
    EXPECT_LT(t.model.node_radii[size_t(n)], 0.05) << t.model.tree.names[size_t(n)];
  }
}

// Every file a pure function of the options, whatever the thread count.
TEST(RealRigTruth, SameCaseSameBytesAnyThreadCount) {
  const RigCase c = skelseg::testing::rig_cases().back();
  ScratchDir dir("rig-determinism");
  synth_scan(c.options, dir / "a");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    synth_scan(c.options, dir / "b");
  }
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "a")) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const fs::path rel = fs::relative(entry.path(), dir / "a");
    EXPECT_EQ(skelseg::testing::read_text(entry.path()), skelseg::testing::read_text(dir / "b" / rel)) << rel;
  }
  EXPECT_EQ(files, 2u * 24 + 5);  // depth + colour frames, scan, annotations, truth and its two side files
}

// A one-triangle .glb, skinned to one joint (weights as given) or, without a skin, a bare
// mesh under no joint.
void write_triangle_glb(const fs::path& path, bool skinned, float weight) {
  tinygltf::Model m;
  std::vector<unsigned char> bytes;
  auto put = [&](const void* p, size_t n) {
    const size_t at = bytes.size();
    bytes.resize(at + (n + 3) / 4 * 4, 0);
    std::memcpy(bytes.data() + at, p, n);
    return at;
  };
  auto add = [&](size_t offset, size_t length, int component, int type, size_t count) {
    tinygltf::BufferView v;
    v.buffer = 0, v.byteOffset = offset, v.byteLength = length;
    m.bufferViews.push_back(v);
    tinygltf::Accessor a;
    a.bufferView = int(m.bufferViews.size()) - 1, a.componentType = component, a.type = type, a.count = count;
    m.accessors.push_back(a);
    return int(m.accessors.size()) - 1;
  };
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t joints[12] = {0};
  const float weights[12] = {weight, 0, 0, 0, weight, 0, 0, 0, weight, 0, 0, 0};
  const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = add(put(positions, sizeof positions), sizeof positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3);
  m.accessors.back().minValues = {0, 0, 0}, m.accessors.back().maxValues = {1, 1, 0};
  tinygltf::Node mesh_node;
  mesh_node.name = "mesh";
  mesh_node.mesh = 0;
  if (skinned) {
    prim.attributes["JOINTS_0"] = add(put(joints, sizeof joints), sizeof joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, 3);
    prim.attributes["WEIGHTS_0"] = add(put(weights, sizeof weights), sizeof weights, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 3);
    tinygltf::Skin skin;
    skin.joints = {1};
    skin.inverseBindMatrices = add(put(identity, sizeof identity), sizeof identity, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 1);
    m.skins.push_back(skin);
    mesh_node.skin = 0;
  }
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  tinygltf::Node joint;
  joint.name = "joint";
  m.nodes = {mesh_node, joint};
  tinygltf::Scene scene;
  scene.nodes = {0, 1};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  tinygltf::Buffer buffer;
  buffer.data = bytes;
  m.buffers.push_back(buffer);
  m.asset.version = "2.0";
  tinygltf::TinyGLTF writer;
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&m, path.string(), true, true, false, true));
}

TEST(RealRigTruth, ModelsThatCannotBePosedNameTheFileAndTheField) {
  ScratchDir dir("rig-bad-models");
  write_triangle_glb(dir / "skinned.glb", true, 1.0f);
  const RiggedModel ok = read_rigged_model(dir / "skinned.glb");
  ASSERT_EQ(ok.triangles.size(), 1u);
  EXPECT_EQ(ok.influences[0][0].node, ok.node_index("joint"));
  EXPECT_NEAR(ok.influences[0][0].weight, 1.0, 1e-12);

  write_triangle_glb(dir / "rigid.glb", false, 1.0f);
  EXPECT_NE(skelseg::testing::error_of([&] { read_rigged_model(dir / "rigid.glb"); }).find("rigid.glb:/nodes/0: a mesh without a skin and under no joint"),
            std::string::npos);
  write_triangle_glb(dir / "weightless.glb", true, 0.0f);
  EXPECT_NE(skelseg::testing::error_of([&] { read_rigged_model(dir / "weightless.glb"); }).find("weightless.glb:/meshes/0/primitives/0/attributes/WEIGHTS_0: vertex 0 has no weight"),
            std::string::npos);
  const std::string real = skelseg::testing::read_text(skelseg::testing::rig_cases().front().options.model_file);
  skelseg::testing::write_text(dir / "truncated.glb", real.substr(0, real.size() / 2));
  EXPECT_NE(skelseg::testing::error_of([&] { read_rigged_model(dir / "truncated.glb"); }).find("truncated.glb: not a readable .glb"),
            std::string::npos);
}

TEST(RealRigTruth, BadPoseFilesNameTheFileAndTheField) {
  ScratchDir dir("rig-bad");
  const RigCase c = skelseg::testing::rig_cases().front();
  const nlohmann::json good = read_json_file(c.options.pose_file);
  auto error_for = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json doc = good;
    edit(doc);
    const fs::path pose = dir / "pose.json";
    skelseg::testing::write_text(pose, doc.dump());
    fs::copy_file(fs::path(c.options.pose_file).parent_path() / good["skeleton"].get<std::string>(),
                  dir / good["skeleton"].get<std::string>(), fs::copy_options::overwrite_existing);
    SynthOptions o = c.options;
    o.pose_file = pose.string();
    return skelseg::testing::error_of([&] { synth_scan(o, dir / "out"); });
  };
  EXPECT_NE(error_for([](nlohmann::json& d) { d["rotations"][0]["joint"] = "no_such_joint"; }).find("pose.json:/rotations/0/joint"),
            std::string::npos);
  EXPECT_NE(error_for([](nlohmann::json& d) { d["size_m"] = 2.0; }).find("pose.json:/size_m"), std::string::npos);
  EXPECT_NE(error_for([](nlohmann::json& d) { d["format"] = "x"; }).find("pose.json:/format"), std::string::npos);
  EXPECT_NE(error_for([](nlohmann::json& d) { d["rotations"][0]["axes"] = 1; }).find("pose.json:/rotations/0"),
            std::string::npos);
  // Through the command line: exit code 2 and the field named.
  const auto r = skelseg::testing::run_skelseg({"synth", "--model", c.options.model_file, "--pose",
                                                (dir / "missing.json").string(), "--out", (dir / "cli").string()});
  EXPECT_NE(r.exit_code, 0);
  const auto r2 = skelseg::testing::run_skelseg({"synth", "--model", c.options.pose_file, "--pose",
                                                 c.options.pose_file, "--out", (dir / "cli2").string()});
  EXPECT_EQ(r2.exit_code, 2) << r2.output;
}

// The pipeline's rig on every case, scored. The floors are on the means over the eight
// cases, a regression guard under what the pipeline reaches today (means of 2026-12-25,
// the graph-cut labels of segment/label_bones_by_graph_cut.h, the harmonic weights of
// skin/harmonic_bone_weights.h with the radius prior of skin/weigh_by_bone_radius.h, each
// vertex blending only bones the cut rule keeps joined, each vertex's truth read on the
// truth surface facing its way (RigScoreOptions::facing_slack): dominant 0.792, gross
// errors 0.038, L1 0.438; the least-cost labels alone 0.752, 0.062, 0.504), set at the
// midpoint between the two so that a return to the least-cost labels fails. Judged by the
// closest point alone (facing_slack < 0, as every figure before 2026-12-25 12:30 UTC) the same rigs
// scored 0.779, 0.053, 0.462. Far from issue 23's targets (gross errors at most 1% on every
// case, dominant accuracy 0.03 above Blender's bone heat, L1 at most 0.35): `bash
// bench/run.sh rig` prints both side by side. SKELSEG_DUMP=DIR writes per case each vertex
// (model frame) with its verdict (1 right, 2 wrong, 3 gross), bone, heaviest node, the
// truth's heaviest node and its normal, for a look at where the errors sit.
// The rig as the user gets it (the mesh cut to the default triangle budget) against the same
// run at full density: the weights are the same at every kept vertex, and the scores,
// taken per vertex, must not move by more than 0.01 (issue 24 item 1).
struct BudgetScores {
  double dominant = 0, gross = 0, l1 = 0, coverage = 1;
};

// Issue 24 item 1: an artist who re-weights skelseg's mesh in Blender (Automatic Weights,
// scaled up as its users do) gets weights. On both CesiumMan cases it failed ("failed to
// find solution") while a slit's tip left vertices at one position joined by zero-area
// triangles; now no two vertices of the mesh share a position.
TEST(RealRigTruth, BlenderAutomaticWeightsWeighsTheExportedMesh) {
  if (const std::string why = skelseg::testing::blender_missing(); !why.empty()) GTEST_SKIP() << why;
  for (const RigCase& c : skelseg::testing::rig_cases()) {
    // CesiumMan's two poses (the tilted copy of the first adds time, not a case).
    if (c.name.rfind("cesium_", 0) != 0 || c.name.find("tilt") != std::string::npos) continue;
    ScratchDir dir("rig-blender-heat-" + c.name);
    const SynthResult s = synth_scan(c.options, dir / "scan");
    // The mesh is what is judged: no texture (it does not change the mesh), for time.
    const nlohmann::json config = {{"format", "skelseg-config/1"},
                                   {"texture", {{"enabled", false}}},
                                   {"report", {{"texture_frames", 1}}}};
    const auto pipeline = skelseg::testing::run_builtin_pipeline(s, &config);
    const Rig& rig = value_of<Rig>(*pipeline.result.outputs.at("skin"));
    std::map<std::array<float, 3>, int> at;
    for (const Eigen::Vector3f& p : rig.mesh.positions) ++at[{p.x(), p.y(), p.z()}];
    int shared = 0;
    for (const auto& [p, n] : at) shared += n > 1 ? n : 0;
    EXPECT_EQ(shared, 0) << c.name << ": vertices at a position another vertex holds";
    // The mesh as a PLY and the skeleton as bench/blender_bone_heat.py reads them.
    const fs::path ply = dir / "mesh.ply", skeleton = dir / "skeleton.json", out = dir / "weights.json";
    {
      std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(rig.mesh.positions.size()) +
                          "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                          std::to_string(rig.mesh.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
      for (const Eigen::Vector3f& p : rig.mesh.positions) bytes.append(reinterpret_cast<const char*>(p.data()), 12);
      for (const auto& t : rig.mesh.triangles) {
        bytes.push_back(char(3));
        bytes.append(reinterpret_cast<const char*>(t.data()), 12);
      }
      skelseg::testing::write_text(ply, bytes);
    }
    nlohmann::json nodes = nlohmann::json::array();
    for (const RigJoint& j : rig.joints)
      nodes.push_back({{"name", j.name},
                       {"parent", j.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(rig.joints[size_t(j.parent)].name)},
                       {"position", {j.position.x(), j.position.y(), j.position.z()}}});
    skelseg::testing::write_text(skeleton, nlohmann::json{{"nodes", nodes}}.dump());
    const auto r = skelseg::testing::run_shell("blender -b --factory-startup --python '" +
                                               (skelseg::testing::repo_dir() / "bench/blender_bone_heat.py").string() +
                                               "' -- --mesh '" + ply.string() + "' --skeleton '" + skeleton.string() +
                                               "' --out '" + out.string() + "' --scale 100 2>&1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json weights = nlohmann::json::parse(skelseg::testing::read_text(out));
    EXPECT_FALSE(weights.at("failed_bones_warning").get<bool>()) << c.name << ": Blender failed to find a solution";
    const double unweighted = weights.at("unweighted_vertices").get<double>() / double(rig.mesh.positions.size());
    // A part whose bone only the body's surface hides from it stays unweighted (Blender
    // says nothing): one hand of cesium_arms_on_belly, 1.8% of the vertices.
    EXPECT_LT(unweighted, 0.05) << c.name;
    std::printf("%s: Blender's Automatic Weights x100: %s, %.1f%% of %zu vertices unweighted\n", c.name.c_str(),
                weights["failed_bones_warning"].get<bool>() ? "failed" : "weights", 100 * unweighted, rig.mesh.positions.size());
  }
}

TEST(RealRigTruth, ScoresOfTheBuiltInPipeline) {
  double sum_dominant = 0, sum_gross = 0, sum_l1 = 0;
  BudgetScores budget;
  int cases = 0;
  // The floors are taken at full density (mesh.target_triangles 0), as every figure before
  // the budget was, and as Blender's peer sees the fused surface.
  // Neither run bakes a texture nor renders the report's texture section from more than
  // one frame: the scores do not read them, and under ASan they took the test past
  // CTest's 600 s.
  const nlohmann::json no_texture = {{"texture", {{"enabled", false}}}, {"report", {{"texture_frames", 1}}}};
  nlohmann::json full_config = {{"format", "skelseg-config/1"}, {"mesh", {{"target_triangles", 0}}}};
  if (const char* env = std::getenv("SKELSEG_TEST_CONFIG")) {
    full_config = nlohmann::json::parse(env);
    full_config["mesh"]["target_triangles"] = 0;
  }
  full_config.merge_patch(no_texture);
  nlohmann::json budget_config = {{"format", "skelseg-config/1"}};
  if (const char* env = std::getenv("SKELSEG_TEST_CONFIG")) budget_config = nlohmann::json::parse(env);
  budget_config.merge_patch(no_texture);
  std::printf("%-28s %8s %9s %7s %7s %10s %8s %8s\n", "case", "vertices", "dominant", "gross", "L1", "cross-tri", "closed",
              "coverage");
  for (const RigCase& c : skelseg::testing::rig_cases()) {
    ScratchDir dir("rig-run-" + c.name);
    const SynthResult s = synth_scan(c.options, dir / "scan");
    const skelseg::testing::SynthPipelineRun pipeline = skelseg::testing::run_builtin_pipeline(s, &full_config);
    const Rig rig = value_of<Rig>(*pipeline.result.outputs.at("skin"));
    const Eigen::Isometry3d world_to_model = value_of<ModelFrame>(*pipeline.result.outputs.at("frame")).world_to_model;
    const Truth t = read_truth(s.truth);
    if (std::getenv("SKELSEG_SEEDS")) {  // diagnosis: each bone's seeds and voxels
      const auto& fields = dynamic_cast<const CollectionArtifact&>(*pipeline.result.outputs.at("distance"));
      const Segmentation& seg = value_of<Segmentation>(*pipeline.result.outputs.at("segment"));
      for (size_t b = 0; b < fields.items().size(); ++b) {
        const BoneField& f = fields.value<BoneField>(fields.items()[b]);
        std::printf("    %-22s seeds %6lld, voxels %6lld\n", f.bone.c_str(), (long long)f.seeds,
                    (long long)seg.voxels_per_bone[b]);
      }
    }
    std::vector<int> node_of_joint;
    for (const RigJoint& j : rig.joints) {
      node_of_joint.push_back(t.model.tree.index_of(j.name));
      ASSERT_GE(node_of_joint.back(), 0) << j.name;
    }
    const Eigen::Isometry3d model_to_world = world_to_model.inverse();
    auto score = [&](const Rig& scored) {
      std::vector<Eigen::Vector3d> world;
      std::vector<NodeWeights> weights;
      for (size_t v = 0; v < scored.mesh.positions.size(); ++v) {
        world.push_back(model_to_world * scored.mesh.positions[v].cast<double>());
        NodeWeights w;
        for (int k = 0; k < kMaxSkinInfluences; ++k)
          if (scored.skin.weights[v][size_t(k)] > 0)
            w.emplace_back(node_of_joint[scored.skin.joints[v][size_t(k)]], scored.skin.weights[v][size_t(k)]);
        weights.push_back(w);
      }
      return score_rig_against_truth(t, world, scored.mesh.triangles, weights);
    };
    const RigScores r = score(rig);
    {  // the default triangle budget
      const skelseg::testing::SynthPipelineRun budgeted = skelseg::testing::run_builtin_pipeline(s, &budget_config);
      const RigScores b = score(value_of<Rig>(*budgeted.result.outputs.at("skin")));
      budget.dominant += b.dominant_accuracy, budget.gross += b.gross_errors, budget.l1 += b.weight_l1;
      budget.coverage = std::min(budget.coverage, b.coverage);
      std::printf("%-28s %8lld %9.3f %7.3f %7.3f %10lld %5d/%d %8.3f  (the default triangle budget)\n", "", (long long)b.vertices,
                  b.dominant_accuracy, b.gross_errors, b.weight_l1, (long long)b.cross_part_triangles, b.closed_parts,
                  b.parts, b.coverage);
    }
    std::printf("%-28s %8lld %9.3f %7.3f %7.3f %10lld %5d/%d %8.3f  (%lld off the surface by 5 mm+)\n", c.name.c_str(),
                (long long)r.vertices, r.dominant_accuracy, r.gross_errors, r.weight_l1, (long long)r.cross_part_triangles,
                r.closed_parts, r.parts, r.coverage, (long long)r.off_surface);
    EXPECT_GT(r.coverage, 0.97) << c.name;  // the rig covers the whole character
    {  // The report's views face the character (skeleton/toy_facing_yaw.h): its front read
       // from the rig's joints is the artist's +Z (glTF's front), carried into the model
       // frame, within 15 degrees (seen: 8 at most; on three cases the model frame's +Z is
       // 85-105 degrees off, so the views would show the side).
      const double yaw = skelseg::toy_facing_yaw(rig.joints);
      Eigen::Vector3d front = world_to_model.linear() * (t.world_to_model.inverse().linear() * Eigen::Vector3d::UnitZ());
      front.y() = 0;
      EXPECT_LT(std::abs(std::remainder(yaw - std::atan2(front.x(), front.z()), 2 * M_PI)), 15 * M_PI / 180) << c.name;
    }
    if (const char* dump = std::getenv("SKELSEG_DUMP")) {  // diagnosis: per vertex (model frame) its verdict, labels, normal
      std::FILE* f = std::fopen((std::string(dump) + "/" + c.name + ".txt").c_str(), "w");
      ASSERT_TRUE(f) << dump;
      for (size_t v = 0; v < rig.mesh.positions.size(); ++v)
        std::fprintf(f, "%.4f %.4f %.4f %d %d %d %d %.3f %.3f %.3f\n", rig.mesh.positions[v].x(),
                     rig.mesh.positions[v].y(), rig.mesh.positions[v].z(), int(r.verdict[v]), int(rig.mesh.bone[v]),
                     node_of_joint[rig.skin.joints[v][0]], r.truth_dominant[v], rig.mesh.normals[v].x(),
                     rig.mesh.normals[v].y(), rig.mesh.normals[v].z());
      std::fclose(f);
    }
    if (std::getenv("SKELSEG_GROSS")) {  // diagnosis: the commonest gross errors
      std::vector<std::pair<int64_t, std::pair<int, int>>> worst;
      for (const auto& [nodes, count] : r.gross_by_nodes) worst.push_back({count, nodes});
      std::sort(worst.rbegin(), worst.rend());
      for (size_t k = 0; k < std::min<size_t>(6, worst.size()); ++k)
        std::printf("    gross: %6lld vertices on %s, the artist's %s\n", (long long)worst[k].first,
                    t.model.tree.names[size_t(worst[k].second.first)].c_str(),
                    t.model.tree.names[size_t(worst[k].second.second)].c_str());
    }
    sum_dominant += r.dominant_accuracy, sum_gross += r.gross_errors, sum_l1 += r.weight_l1, ++cases;
    EXPECT_EQ(r.far, 0) << c.name;  // the mesh is the character's surface
    // Off the surface by 5 mm or more: the undersides the cameras above the ground never
    // see (a quadruped's belly, filled down towards the ground), nowhere else.
    EXPECT_LT(double(r.off_surface) / double(r.vertices), 0.15) << c.name;
  }
  ASSERT_GE(cases, 8);
  std::printf("means over %d cases: dominant %.3f, gross %.3f, L1 %.3f\n", cases, sum_dominant / cases,
              sum_gross / cases, sum_l1 / cases);
  EXPECT_GE(sum_dominant / cases, 0.772);
  EXPECT_LE(sum_gross / cases, 0.050);
  EXPECT_LE(sum_l1 / cases, 0.471);
  std::printf("with the default triangle budget: dominant %.3f, gross %.3f, L1 %.3f\n", budget.dominant / cases,
              budget.gross / cases, budget.l1 / cases);
  EXPECT_GE(budget.dominant / cases, sum_dominant / cases - 0.01);
  EXPECT_LE(budget.gross / cases, sum_gross / cases + 0.01);
  EXPECT_LE(budget.l1 / cases, sum_l1 / cases + 0.01);
  EXPECT_GT(budget.coverage, 0.97);
}

}  // namespace
