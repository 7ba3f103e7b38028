// The regression run's parts against truth, without running the pipeline: distances
// to a surface and nearest vertices against brute force and analytic values, the
// comparison's metrics on rigs with known differences, output validity, the threshold,
// dataset and baseline files and their errors, the JUnit XML, and a .glb read back.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <random>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/io/write_gltf.h"
#include "skelseg/regress/check_rig_outputs.h"
#include "skelseg/regress/compare_rig_outputs.h"
#include "skelseg/regress/describe_source_commit.h"
#include "skelseg/regress/distances_to_surface.h"
#include "skelseg/regress/nearest_vertices.h"
#include "skelseg/regress/read_glb_rig.h"
#include "skelseg/regress/read_regress_baseline.h"
#include "skelseg/regress/read_regress_datasets.h"
#include "skelseg/regress/read_regress_thresholds.h"
#include "skelseg/regress/write_junit_xml.h"
#include "support/export_test_rig.h"
#include "support/testing.h"

namespace skelseg {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::ScratchDir;
using testing::write_text;

// The unit cube [0, 1]^3 as 12 triangles.
void unit_cube(std::vector<Eigen::Vector3f>& p, std::vector<std::array<int32_t, 3>>& t) {
  for (int i = 0; i < 8; ++i) p.emplace_back(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1));
  t = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
       {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
}

TEST(DistancesToSurface, AnalyticOnACube) {
  std::vector<Eigen::Vector3f> p;
  std::vector<std::array<int32_t, 3>> t;
  unit_cube(p, t);
  const std::vector<Eigen::Vector3f> q = {{0.5f, 0.5f, 0.5f}, {2, 0.5f, 0.5f}, {2, 2, 2},
                                          {0.25f, 0.5f, 1}, {-1, 0.5f, -1}, {0.5f, 0.2f, 0.5f}};
  const std::vector<double> d = distances_to_surface(q, p, t);
  const double expected[] = {0.5, 1, std::sqrt(3.0), 0, std::sqrt(2.0), 0.2};
  for (size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(d[i], expected[i], 1e-6) << i;
  EXPECT_TRUE(std::isinf(distances_to_surface(q, p, {})[0]));
}

TEST(DistancesToSurface, SameAsBruteForceOnARandomMesh) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  std::vector<Eigen::Vector3f> p;
  std::vector<std::array<int32_t, 3>> t;
  // A bumpy sphere of small triangles, plus a few long thin slivers.
  const int n = 30;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < n; ++j) {
      const double th = M_PI * i / n, ph = 2 * M_PI * j / n, r = 0.1 + 0.01 * std::sin(5 * ph) * std::sin(3 * th);
      p.emplace_back(float(r * std::sin(th) * std::cos(ph)), float(r * std::cos(th)), float(r * std::sin(th) * std::sin(ph)));
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * n + j, b = i * n + (j + 1) % n, c = a + n, d = b + n;
      t.push_back({a, b, d});
      t.push_back({a, d, c});
    }
  for (int k = 0; k < 5; ++k) t.push_back({k, int(p.size()) - 1 - k * 7, 100 + k});
  std::vector<Eigen::Vector3f> q;
  for (int k = 0; k < 400; ++k) q.push_back(Eigen::Vector3f{2 * u(rng), 2 * u(rng), 2 * u(rng)});
  const std::vector<double> d = distances_to_surface(q, p, t);
  for (size_t k = 0; k < q.size(); ++k) {
    double best = 1e9;
    for (const auto& tri : t)
      best = std::min(best, (closest_point_on_triangle(q[k].cast<double>(), p[tri[0]].cast<double>(),
                                                       p[tri[1]].cast<double>(), p[tri[2]].cast<double>()) -
                             q[k].cast<double>()).norm());
    ASSERT_DOUBLE_EQ(d[k], best) << k;
  }
}

TEST(ClosestPointOnTriangle, EveryRegion) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto at = [&](double x, double y, double z) { return closest_point_on_triangle({x, y, z}, a, b, c); };
  EXPECT_TRUE(at(0.2, 0.2, 3).isApprox(Eigen::Vector3d(0.2, 0.2, 0)));  // face
  EXPECT_TRUE(at(-1, -1, 0).isApprox(a));
  EXPECT_TRUE(at(2, -1, 0).isApprox(b));
  EXPECT_TRUE(at(-1, 2, 0).isApprox(c));
  EXPECT_TRUE(at(0.5, -2, 1).isApprox(Eigen::Vector3d(0.5, 0, 0)));     // edge ab
  EXPECT_TRUE(at(-2, 0.5, 0).isApprox(Eigen::Vector3d(0, 0.5, 0)));     // edge ac
  EXPECT_TRUE(at(1, 1, 0).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));      // edge bc
  // Degenerate (all on a line): the nearest point of its segments.
  EXPECT_TRUE(closest_point_on_triangle({0.5, 1, 0}, a, b, Eigen::Vector3d(2, 0, 0)).isApprox(Eigen::Vector3d(0.5, 0, 0)));
}

TEST(NearestVertices, SameAsBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Eigen::Vector3f> targets, queries;
  for (int i = 0; i < 2000; ++i) targets.push_back(Eigen::Vector3f{u(rng), u(rng), 0.01f * u(rng)});  // a thin slab
  for (int i = 0; i < 500; ++i) queries.push_back(Eigen::Vector3f{1.5f * u(rng) - 0.25f, 1.5f * u(rng) - 0.25f, u(rng) - 0.5f});
  const std::vector<int32_t> nearest = nearest_vertices(queries, targets);
  for (size_t q = 0; q < queries.size(); ++q) {
    int32_t best = -1;
    float best_d = 1e9f;
    for (size_t t = 0; t < targets.size(); ++t) {
      const float d = (targets[t] - queries[q]).norm();
      if (d < best_d) best_d = d, best = int32_t(t);
    }
    ASSERT_FLOAT_EQ((targets[size_t(nearest[q])] - queries[q]).norm(), best_d) << q;
    EXPECT_EQ(nearest[q], best) << q;
  }
  EXPECT_EQ(nearest_vertices(queries, {})[0], -1);
}

// A flat N x N grid of vertices in the z = 0 plane (1 cm apart), two joints: x < half
// belongs to "left", the rest to "right"; report.json with both nodes and two bones.
RigOutputs plane_rig(int n = 20) {
  RigOutputs out;
  Rig& rig = out.rig;
  rig.joints = {{"left", -1, Eigen::Vector3d(0.05, 0.1, 0)}, {"right", 0, Eigen::Vector3d(0.15, 0.1, 0)}};
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      rig.mesh.positions.emplace_back(0.01f * float(x), 0.01f * float(y), 0.0f);
      rig.mesh.normals.emplace_back(0, 0, 1);
      rig.skin.joints.push_back({uint16_t(x < n / 2 ? 0 : 1), 0, 0, 0});
      rig.skin.weights.push_back({1, 0, 0, 0});
    }
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = y * n + x;
      rig.mesh.triangles.push_back({a, a + 1, a + n + 1});
      rig.mesh.triangles.push_back({a, a + n + 1, a + n});
    }
  out.report = {{"nodes", {{"left", {}}, {"right", {}}}},
                {"segmentation", {{"voxels_per_bone", {100, 10}}}},
                {"wall_s", 2.0}};
  return out;
}

const RegressCheck& check(const RigComparison& c, const std::string& metric) {
  for (const RegressCheck& k : c.checks)
    if (k.metric == metric) return k;
  throw std::runtime_error("no check " + metric);
}

TEST(CompareRigOutputs, IdenticalOutputsPassEveryCheck) {
  const RigOutputs a = plane_rig();
  const RigComparison c = compare_rig_outputs(a, a, {"left->right"}, RegressThresholds{});
  EXPECT_FALSE(c.regressed());
  for (const RegressCheck& k : c.checks) EXPECT_TRUE(k.passed()) << k.message();
  EXPECT_EQ(check(c, "surface_mean_mm.new_to_baseline").value, 0);
  EXPECT_EQ(check(c, "dominant_joint_agreement").value, 1);
  EXPECT_EQ(c.measures["wall_s"], 2.0);
  EXPECT_EQ(c.measures["baseline_wall_s"], 2.0);
}

TEST(CompareRigOutputs, VerticesSharingAPositionAcrossACutAgree) {
  // A cut leaves two vertices at one position, one per side: whichever of them is
  // "nearest", the new vertex agrees when either carries its joint.
  RigOutputs a = plane_rig();
  for (int k = 0; k < 3; ++k) {
    const size_t v = size_t(20 * k + 9);  // x = 9, in "left"
    a.rig.mesh.positions.push_back(a.rig.mesh.positions[v]);
    a.rig.mesh.normals.push_back(a.rig.mesh.normals[v]);
    a.rig.skin.joints.push_back({1, 0, 0, 0});  // the copy belongs to "right"
    a.rig.skin.weights.push_back({1, 0, 0, 0});
  }
  const RigComparison c = compare_rig_outputs(a, a, {}, RegressThresholds{});
  EXPECT_EQ(check(c, "dominant_joint_agreement").value, 1.0) << check(c, "dominant_joint_agreement").detail;
}

TEST(CompareRigOutputs, EachMetricMeasuresItsKnownChange) {
  const RigOutputs base = plane_rig();
  RigOutputs now = plane_rig();
  // The surface lifted by 0.3 mm: every vertex 0.3 mm from the other plane.
  for (auto& p : now.rig.mesh.positions) p.z() += 0.0003f;
  // One column of the 20 (20 of 400 vertices) moved from "left" to "right".
  for (size_t v = 0; v < now.rig.mesh.positions.size(); ++v)
    if (v % 20 == 9) now.rig.skin.joints[v][0] = 1;
  // "right" moved by (3, 4, 0) mm.
  now.rig.joints[1].position += Eigen::Vector3d(0.003, 0.004, 0);
  // Bone 1 gains 3 voxels: allowance max(1% of 10, 2) = 2.
  now.report["segmentation"]["voxels_per_bone"] = {100, 13};
  now.report["wall_s"] = 9.0;  // timing never gates

  RegressThresholds t;
  const RigComparison c = compare_rig_outputs(now, base, {"left->right", "x->y"}, t);
  for (const char* m : {"surface_mean_mm.new_to_baseline", "surface_mean_mm.baseline_to_new",
                        "surface_p95_mm.new_to_baseline", "surface_p95_mm.baseline_to_new"})
    EXPECT_NEAR(check(c, m).value, 0.3, 1e-4) << m;
  EXPECT_TRUE(check(c, "surface_mean_mm.new_to_baseline").passed() == (0.3 <= t.surface_mean_mm));
  EXPECT_DOUBLE_EQ(check(c, "dominant_joint_agreement").value, 380.0 / 400.0);
  EXPECT_FALSE(check(c, "dominant_joint_agreement").passed());
  EXPECT_EQ(check(c, "dominant_joint_agreement").detail, "20 vertices disagree, most on right (20)");
  EXPECT_NEAR(check(c, "joint_position_mm").value, 5.0, 1e-9);
  EXPECT_EQ(check(c, "joint_position_mm").detail, "right");
  EXPECT_FALSE(check(c, "joint_position_mm").passed());
  EXPECT_EQ(check(c, "bone_voxels").value, 3);
  EXPECT_EQ(check(c, "bone_voxels").limit, 2);
  EXPECT_NE(check(c, "bone_voxels").detail.find("x->y: 13 voxels now, 10 in the baseline"), std::string::npos);
  EXPECT_TRUE(check(c, "validity").passed());
  EXPECT_TRUE(check(c, "vertex_count_relative").passed());
  EXPECT_EQ(c.measures["wall_s"], 9.0);
  // The message says how far beyond.
  EXPECT_EQ(check(c, "joint_position_mm").message(),
            "joint_position_mm = 5 mm, limit <= 0.5 mm: 4.5 mm beyond (10x the limit) [right]");

  // Within looser thresholds everything passes.
  t.surface_mean_mm = t.surface_p95_mm = 0.31;
  t.dominant_joint_agreement = 0.95;
  t.joint_position_mm = 5.01;
  t.bone_voxels_absolute = 3;
  EXPECT_FALSE(compare_rig_outputs(now, base, {}, t).regressed());
}

TEST(CompareRigOutputs, CountsAndJointSetsAreChecked) {
  const RigOutputs base = plane_rig(20);
  RigOutputs now = plane_rig(21);  // 441 vertices instead of 400
  now.rig.joints[1].name = "rite";
  now.report["nodes"] = {{"left", {}}, {"rite", {}}};
  now.report["segmentation"]["voxels_per_bone"] = {100, 10, 5};
  const RigComparison c = compare_rig_outputs(now, base, {}, RegressThresholds{});
  EXPECT_DOUBLE_EQ(check(c, "vertex_count_relative").value, 41.0 / 400.0);
  EXPECT_DOUBLE_EQ(check(c, "triangle_count_relative").value, (800.0 - 722.0) / 722.0);
  EXPECT_EQ(check(c, "joint_names").value, 2);  // rite (new only), right (baseline only)
  EXPECT_NE(check(c, "joint_names").detail.find("rite (new only)"), std::string::npos);
  EXPECT_EQ(check(c, "bone_count").value, 1);
  EXPECT_TRUE(check(c, "validity").passed()) << check(c, "validity").detail;
}

TEST(CheckRigOutputs, FindsBrokenWeightsAndUnnamedJoints) {
  RigOutputs a = plane_rig();
  EXPECT_TRUE(rig_output_problems(a.rig, a.report, 1e-4).empty());
  a.rig.skin.weights[7] = {0.5f, 0.4f, 0, 0};
  a.rig.skin.weights[9] = {0.5f, 0.4f, 0, 0};
  a.rig.skin.joints[11] = {9, 0, 0, 0};
  a.rig.joints[1].name = "elbow";
  a.rig.mesh.positions[3].x() = NAN;
  const std::vector<std::string> problems = rig_output_problems(a.rig, a.report, 1e-4);
  std::string all;
  for (const auto& p : problems) all += p + "\n";
  EXPECT_NE(all.find("2 vertices whose weights do not sum to 1"), std::string::npos) << all;
  EXPECT_NE(all.find("first: vertex 7"), std::string::npos) << all;
  EXPECT_NE(all.find("1 vertices with a weight on a joint that does not exist (first: vertex 11)"), std::string::npos) << all;
  EXPECT_NE(all.find("joints named as no skeleton node (first: elbow)"), std::string::npos) << all;
  EXPECT_NE(all.find("skeleton nodes without a joint (first: right)"), std::string::npos) << all;
  EXPECT_NE(all.find("non-finite position"), std::string::npos) << all;
  // And the comparison gates on them.
  const RigComparison c = compare_rig_outputs(a, plane_rig(), {}, RegressThresholds{});
  EXPECT_EQ(check(c, "validity").value, double(problems.size()));
  EXPECT_FALSE(check(c, "validity").passed());
}

TEST(ReadGlbRig, ReadsBackWhatWriteGltfWrote) {
  ScratchDir dir("regress_read_glb");
  const Rig rig = testing::cylinder_rig();
  write_gltf(rig, (dir / "c.glb").string());
  const Rig back = read_glb_rig(dir / "c.glb");
  ASSERT_EQ(back.mesh.positions.size(), rig.mesh.positions.size());
  EXPECT_EQ(back.mesh.triangles, rig.mesh.triangles);
  for (size_t v = 0; v < rig.mesh.positions.size(); ++v) {
    // Positions are stored quantised (write_gltf.h: normalised int16 metres): within half a step.
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(back.mesh.positions[v][a], rig.mesh.positions[v][a], 0.5 / 32767 + 1e-7);
    EXPECT_EQ(back.mesh.colors[v], rig.mesh.colors[v]);
    for (int k = 0; k < 4; ++k) {
      // Weights are stored as normalised uint16 summing to 65535 (write_gltf.h).
      EXPECT_NEAR(back.skin.weights[v][k], rig.skin.weights[v][k], 2.5 / 65535);
      if (rig.skin.weights[v][k] > 0) {
        EXPECT_EQ(back.skin.joints[v][k], rig.skin.joints[v][k]);
      }
    }
  }
  ASSERT_EQ(back.joints.size(), rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j) {
    EXPECT_EQ(back.joints[j].name, rig.joints[j].name);
    EXPECT_EQ(back.joints[j].parent, rig.joints[j].parent);
    // glTF stores joint translations as float32: a micron is far above its rounding.
    EXPECT_NEAR((back.joints[j].position - rig.joints[j].position).norm(), 0, 1e-6);
  }
  write_text(dir / "report.json", R"({"outputs": {"glb": "c.glb"}, "nodes": {}, "segmentation": {"voxels_per_bone": [4, 2]}})");
  EXPECT_EQ(read_rig_outputs((dir / "report.json").string()).rig.mesh.positions, back.mesh.positions);
  write_text(dir / "report.json", R"({"outputs": {"glb": "c.glb"}, "segmentation": {"voxels_per_bone": [4, "x"]}})");
  EXPECT_NE(error_of([&] { read_rig_outputs((dir / "report.json").string()); }).find("report.json:/segmentation/voxels_per_bone/1"),
            std::string::npos);
  write_text(dir / "report.json", R"({"outputs": {}})");
  EXPECT_NE(error_of([&] { read_rig_outputs((dir / "report.json").string()); }).find("report.json:/outputs/glb"),
            std::string::npos);
  write_text(dir / "bad.glb", "not a glb");
  EXPECT_NE(error_of([&] { read_glb_rig(dir / "bad.glb"); }).find("bad.glb: not a readable .glb"), std::string::npos);
}

TEST(ReadRegressThresholds, DefaultsFileAndErrors) {
  // configs/regress/thresholds.json is the defaults, verbatim.
  const nlohmann::json file = read_json_file(testing::repo_dir() / "configs/regress/thresholds.json");
  EXPECT_EQ(file, regress_thresholds_json(RegressThresholds{}));
  EXPECT_EQ(regress_thresholds_json(read_regress_thresholds(testing::repo_dir() / "configs/regress/thresholds.json")),
            file);

  // docs/regress.md's table ("| `key` | default | unit |") names every field with its default.
  const std::string doc = testing::read_text(testing::repo_dir() / "docs/regress.md");
  for (const auto& [key, value] : file.items()) {
    if (key == "format") continue;
    std::ostringstream row;
    row << "| `" << key << "` | " << value.get<double>() << " |";
    EXPECT_NE(doc.find(row.str()), std::string::npos) << row.str();
  }

  ScratchDir dir("regress_thresholds");
  write_text(dir / "some.json", R"({"surface_p95_mm": 2.5})");
  const RegressThresholds t = read_regress_thresholds(dir / "some.json");
  EXPECT_EQ(t.surface_p95_mm, 2.5);
  EXPECT_EQ(t.surface_mean_mm, RegressThresholds{}.surface_mean_mm);  // documented: left out = default

  write_text(dir / "typo.json", R"({"surface_mean": 1})");
  EXPECT_NE(error_of([&] { read_regress_thresholds(dir / "typo.json"); }).find("typo.json:/surface_mean: unknown field"),
            std::string::npos);
  write_text(dir / "neg.json", R"({"joint_position_mm": -1})");
  EXPECT_NE(error_of([&] { read_regress_thresholds(dir / "neg.json"); }).find("neg.json:/joint_position_mm"),
            std::string::npos);
  write_text(dir / "frac.json", R"({"dominant_joint_agreement": 1.5})");
  EXPECT_NE(error_of([&] { read_regress_thresholds(dir / "frac.json"); }).find("frac.json:/dominant_joint_agreement"),
            std::string::npos);
  write_text(dir / "fmt.json", R"({"format": "skelseg-config/1"})");
  EXPECT_NE(error_of([&] { read_regress_thresholds(dir / "fmt.json"); }).find("fmt.json:/format"), std::string::npos);
}

void fake_scan(const fs::path& dir, bool annotations = true) {
  fs::create_directories(dir);
  write_text(dir / "scan.json", "{}");
  if (annotations) write_text(dir / "annotations.json", "{}");
  fs::create_directories(dir / "depth");
  write_text(dir / "depth" / "scan.json", "{}");  // inside a scan: not a scan of its own
}

TEST(ReadRegressDatasets, FoldersAtAnyDepthAndManifests) {
  ScratchDir dir("regress_datasets");
  fake_scan(dir / "b");
  fake_scan(dir / "studio" / "a");
  const std::vector<RegressDataset> found = read_regress_datasets(dir.path());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].id, "b");
  EXPECT_EQ(found[1].id, "studio/a");
  EXPECT_EQ(found[1].annotations, fs::absolute(dir / "studio" / "a" / "annotations.json").lexically_normal());

  fake_scan(dir / "c", false);
  EXPECT_NE(error_of([&] { read_regress_datasets(dir.path()); }).find("without annotations.json"), std::string::npos);

  write_text(dir / "datasets.json", R"({"format": "skelseg-regress-datasets/1", "scans": [
      {"scan": "b", "annotations": "b/annotations.json"},
      {"id": "other", "scan": "studio/a/scan.json", "annotations": "studio/a/annotations.json"}]})");
  const std::vector<RegressDataset> listed = read_regress_datasets(dir.path());
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].id, "b");
  EXPECT_EQ(listed[1].id, "other");
  EXPECT_EQ(listed[1].scan, fs::absolute(dir / "studio/a/scan.json").lexically_normal());

  write_text(dir / "datasets.json", R"({"scans": [{"id": "../up", "scan": "b", "annotations": "b/annotations.json"}]})");
  EXPECT_NE(error_of([&] { read_regress_datasets(dir.path()); }).find("datasets.json:/scans/0/id"), std::string::npos);
  write_text(dir / "datasets.json", R"({"scans": [{"scan": "b", "annotations": "x", "out": "y"}]})");
  EXPECT_NE(error_of([&] { read_regress_datasets(dir.path()); }).find("datasets.json:/scans/0/out: unknown field"),
            std::string::npos);
  write_text(dir / "datasets.json", R"({"scans": [{"scan": "b", "annotations": "x"}, {"scan": "q/b", "annotations": "x"}]})");
  EXPECT_NE(error_of([&] { read_regress_datasets(dir.path()); }).find("two scans share the id \"b\""), std::string::npos);
  EXPECT_NE(error_of([&] { read_regress_datasets(dir / "nowhere"); }).find("not a folder"), std::string::npos);
}

TEST(ReadRegressBaseline, ErrorsNameTheFileAndField) {
  ScratchDir dir("regress_baseline_read");
  EXPECT_NE(error_of([&] { read_regress_baseline(dir.path()); }).find("baseline.json: no baseline here (run skelseg regress --update"),
            std::string::npos);
  write_text(dir / "baseline.json", R"({"format": "skelseg-regress-baseline/1", "scans": [{"id": "a", "report": "a/report.json"}]})");
  EXPECT_NE(error_of([&] { read_regress_baseline(dir.path()); }).find("baseline.json:/scans/0/report: no such file"),
            std::string::npos);
  fs::create_directories(dir / "a");
  write_text(dir / "a" / "report.json", "{}");
  EXPECT_EQ(read_regress_baseline(dir.path()).reports.at("a"), dir / "a" / "report.json");
}

TEST(WriteJunitXml, FailuresAndErrorsSayWhatMoved) {
  RegressSummary s;
  s.started_utc = "2026-01-01T00:00:00Z";
  RegressScanResult passed, regressed, bad;
  passed.dataset.id = "a";
  passed.status = RegressStatus::passed;
  regressed.dataset.id = "b<&>";
  regressed.status = RegressStatus::regressed;
  regressed.comparison = RigComparison{};
  regressed.comparison->checks.push_back({"surface_p95_mm.new_to_baseline", 3.2, 0.5, false, "mm", ""});
  regressed.comparison->checks.push_back({"dominant_joint_agreement", 0.9, 0.99, true, "", "x"});
  regressed.comparison->checks.push_back({"validity", 0, 0, false, "", ""});
  bad.dataset.id = "c";
  bad.status = RegressStatus::bad_input;
  bad.error = "c/scan.json:/frames: \"quoted\"";
  s.scans = {passed, regressed, bad};
  const std::string x = regress_junit_xml(s);
  EXPECT_NE(x.find("tests=\"3\" failures=\"1\" errors=\"1\""), std::string::npos) << x;
  EXPECT_NE(x.find("name=\"b&lt;&amp;&gt;\""), std::string::npos) << x;
  EXPECT_NE(x.find("<failure type=\"regression\" message=\"surface_p95_mm.new_to_baseline = 3.2 mm, limit &lt;= 0.5 mm: "
                   "2.7 mm beyond (6.4x the limit) (+1 more)\">"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("dominant_joint_agreement = 0.9, limit &gt;= 0.99: 0.09 beyond [x]"), std::string::npos) << x;
  EXPECT_NE(x.find("<error type=\"bad_input\" message=\"c/scan.json:/frames: &quot;quoted&quot;\"/>"), std::string::npos) << x;
  EXPECT_EQ(s.exit_code(), kExitBadInput);
  s.scans.pop_back();
  EXPECT_EQ(s.exit_code(), kExitRegression);
  s.scans.pop_back();
  EXPECT_EQ(s.exit_code(), kExitOk);
  EXPECT_EQ(xml_escape(std::string("a\x01\tb")), "a\tb");
}

TEST(DescribeSourceCommit, TheEnvironmentWinsAndSaysSo) {
  ::setenv("SKELSEG_BASELINE_COMMIT", "0123abc", 1);
  const nlohmann::json d = describe_source_commit();
  ::unsetenv("SKELSEG_BASELINE_COMMIT");
  EXPECT_EQ(d["commit"], "0123abc");
  EXPECT_EQ(d["commit_from"], "SKELSEG_BASELINE_COMMIT");
  EXPECT_EQ(d["skelseg_version"], SKELSEG_VERSION);
  const nlohmann::json g = describe_source_commit();  // git, or an honest "unknown"
  EXPECT_TRUE(g["commit"].is_null() ? g["commit_from"].get<std::string>().rfind("unknown", 0) == 0
                                    : g["commit"].get<std::string>().size() == 40)
      << g.dump();
}

}  // namespace
}  // namespace skelseg
