// The separated mesh of whole synthetic scans against the generator's truth: the
// built-in pipeline (fusion, clean-up, distances, cuts, meshing) runs in process on a
// `skelseg synth` scan of the humanoid (paws pressed on the belly, legs touching) and the
// quadruped (legs touching), and the mesh is judged by the truth surface and labels:
//   - every part closed (each edge in exactly two triangles, consistently wound);
//   - no triangle joins bones the cuts separate (graph distance >= threshold), so limb and
//     body are different components of the mesh of their bones where they touched, and
//     the contact really was there (vertices of far bones within a voxel of each other);
//   - mean distance to the truth surface within 1 voxel;
//   - label accuracy (vertex bone = label of the nearest truth surface sample), printed
//     and held to a floor.
// Diagnosis knobs (environment): SKELSEG_SEED=N (toy seed, default 3), SKELSEG_EXACT=1
// (no depth or click noise), SKELSEG_VOXELS=1 (print the segmentation's own accuracy on
// all and shell voxels, and the vertices' against the truth at their own voxel),
// SKELSEG_CONTACTS=1 (print every far-bone pair of vertices within a voxel),
// SKELSEG_WORST=N (print the N most frequent truth/got bone pairs, default 6),
// SKELSEG_DUMP=PREFIX (write PREFIX<toy>.csv: model position, nearest sample's label,
// nearest primitive's label, our label, distance to that sample, world position, per
// vertex; and PREFIX<toy>.truth.json, PREFIX<toy>.truth_surface.bin).
// The truth is drawn dense (1e6 candidate samples, ~0.3 mm apart): with the default 6e4
// the nearest sample's label disagreed with the nearest primitive's on 4% of vertices
// near part boundaries, a noise floor under the 97%; now 2%.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/mesh/check_mesh_edges.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/mesh/simplify_mesh.h"
#include "skelseg/regress/distances_to_surface.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "support/synth_pipeline.h"
#include "support/testing.h"

namespace {

using namespace skelseg;
using skelseg::testing::ScratchDir;

struct MeshRun {
  Mesh mesh;        // the mesher's full mesh (node "surface"): its labels are judged
  Mesh simplified;  // the pipeline's "mesh": the full one cut to the triangle budget
  Eigen::Isometry3d world_to_model;
  SkeletonTree tree;
  Truth truth;
};

MeshRun mesh_of_synth(const SynthOptions& o, const std::string& name) {
  ScratchDir dir(name);
  const SynthResult s = synth_scan(o, dir / "scan");
  const skelseg::testing::SynthPipelineRun pipeline = skelseg::testing::run_builtin_pipeline(s);
  const PipelineResult& result = pipeline.result;
  MeshRun run;
  run.mesh = value_of<Mesh>(*result.outputs.at("surface"));
  run.simplified = value_of<Mesh>(*result.outputs.at("mesh"));
  run.world_to_model = value_of<ModelFrame>(*result.outputs.at("frame")).world_to_model;
  run.tree = pipeline.annotations.tree;
  run.truth = read_truth(s.truth);
  if (const char* dump = std::getenv("SKELSEG_DUMP")) {  // the truth beside the dump, for offline analysis
    const auto overwrite = std::filesystem::copy_options::overwrite_existing;
    std::filesystem::copy_file(s.truth, std::string(dump) + run.truth.toy + ".truth.json", overwrite);
    std::filesystem::copy_file(s.truth.parent_path() / "truth_surface.bin",
                               std::string(dump) + run.truth.toy + ".truth_surface.bin", overwrite);
  }
  if (std::getenv("SKELSEG_VOXELS")) {  // diagnosis: the segmentation's own accuracy
    const SolidIndex& index = value_of<SolidIndex>(*result.outputs.at("index"));
    const Segmentation& seg = value_of<Segmentation>(*result.outputs.at("segment"));
    const auto bones = run.tree.bones();
    std::vector<int> label_of_bone(bones.size(), -1);
    for (size_t b = 0; b < bones.size(); ++b)
      for (size_t t = 0; t < run.truth.bone_names.size(); ++t)
        if (run.truth.bone_names[t] == run.tree.bone_name(bones[b])) label_of_bone[b] = int(t);
    int64_t all = 0, ok = 0, shell = 0, shell_ok = 0;
    for (int32_t v = 0; v < index.size(); ++v) {
      const int truth = run.truth.label_at(index.center_world(v));
      const bool good = seg.bone[size_t(v)] >= 0 && label_of_bone[size_t(seg.bone[size_t(v)])] == truth;
      ++all, ok += good;
      bool on_shell = false;
      for (int32_t n : index.neighbours[size_t(v)]) on_shell |= n < 0;
      if (on_shell) ++shell, shell_ok += good;
    }
    std::printf("voxels: all %.2f%%, shell %.2f%%\n", 100.0 * ok / all, 100.0 * shell_ok / shell);
    const Mesh& mesh = value_of<Mesh>(*result.outputs.at("mesh"));
    int64_t same = 0, voxel_truth = 0, oracle = 0;
    const skelseg::testing::NearestSurfaceSample nearest(run.truth);
    const Eigen::Isometry3d model_to_world = run.world_to_model.inverse();
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      const int32_t sv = mesh.solid_voxel[v];
      same += seg.bone[size_t(sv)] == mesh.bone[v];
      const int at_voxel = run.truth.label_at(index.center_world(sv));
      voxel_truth += label_of_bone[size_t(mesh.bone[v])] == at_voxel;
      const int s = nearest(model_to_world * mesh.positions[v].cast<double>());
      oracle += s >= 0 && run.truth.surface_labels[size_t(s)] == at_voxel;
    }
    // The last figure is a ceiling for any labelling that gives a vertex its voxel's bone:
    // the truth of the vertex's own voxel (the primitive deepest at its centre) against the
    // label the accuracy is judged by (the nearest truth surface sample's).
    std::printf("vertices: bone = own voxel's %.2f%%, = truth at own voxel %.2f%%; truth at own voxel = "
                "nearest sample's %.2f%%\n", 100.0 * same / mesh.positions.size(),
                100.0 * voxel_truth / mesh.positions.size(), 100.0 * oracle / mesh.positions.size());
  }
  return run;
}

void check_mesh(const MeshRun& run, double min_accuracy, const std::vector<std::pair<std::string, std::string>>& contacts) {
  const Mesh& mesh = run.mesh;
  ASSERT_GT(mesh.triangles.size(), 1000u);
  const MeshEdgeCheck edges = check_mesh_edges(mesh);
  EXPECT_TRUE(edges.watertight()) << edges.open_edges << " open, " << edges.overshared_edges << " overshared, "
                                  << edges.misoriented_edges << " misoriented";

  // Bones of the mesh (annotation tree) against the truth's bone labels, by name.
  const auto bones = run.tree.bones();
  std::vector<int> truth_label_of_bone(bones.size(), -1);
  for (size_t b = 0; b < bones.size(); ++b)
    for (size_t t = 0; t < run.truth.bone_names.size(); ++t)
      if (run.truth.bone_names[t] == run.tree.bone_name(bones[b])) truth_label_of_bone[b] = int(t);
  const Eigen::Isometry3d model_to_world = run.world_to_model.inverse();
  const skelseg::testing::NearestSurfaceSample nearest(run.truth);
  const double voxel = 0.25 / 128;
  int64_t correct = 0, correct_primitive = 0;
  double distance = 0;
  std::map<std::string, int> wrong;
  FILE* dump = std::getenv("SKELSEG_DUMP") ? std::fopen((std::string(std::getenv("SKELSEG_DUMP")) + run.truth.toy + ".csv").c_str(), "w") : nullptr;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d w = model_to_world * mesh.positions[v].cast<double>();
    distance += std::abs(run.truth.distance_to_surface(w));
    const int s = nearest(w);
    const int label = s < 0 ? -1 : run.truth.surface_labels[size_t(s)];
    const int mine = mesh.bone[v] < 0 ? -2 : truth_label_of_bone[size_t(mesh.bone[v])];
    correct_primitive += mine == run.truth.label_at(w);
    if (dump) std::fprintf(dump, "%f,%f,%f,%d,%d,%d,%f,%f,%f,%f\n", mesh.positions[v].x(), mesh.positions[v].y(), mesh.positions[v].z(), label, run.truth.label_at(w), mine, s < 0 ? -1.0 : (run.truth.surface_points[size_t(s)].cast<double>() - w).norm(), w.x(), w.y(), w.z());
    if (mine == label) {
      ++correct;
    } else if (label >= 0) {
      ++wrong[run.truth.bone_names[size_t(label)] + " as " +
              (mesh.bone[v] < 0 ? std::string("none") : run.tree.bone_name(bones[size_t(mesh.bone[v])]))];
    }
  }
  if (dump) std::fclose(dump);
  {  // diagnosis: how much of the error lies at joints (within one radius of a node where
     // bones meet), where the truth's boundary is the crossing of overlapping primitives
    std::vector<int> degree(run.truth.nodes_world.size(), 0);
    for (const auto& [a, b] : run.truth.bones) ++degree[size_t(a)], ++degree[size_t(b)];
    int64_t away = 0, away_ok = 0;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      const Eigen::Vector3d w = model_to_world * mesh.positions[v].cast<double>();
      bool at_joint = false;
      for (size_t n = 0; n < degree.size() && !at_joint; ++n)
        at_joint = degree[n] >= 2 && (w - run.truth.nodes_world[n]).norm() < run.truth.model.node_radii[n];
      if (at_joint) continue;
      const int s = nearest(w);
      ++away;
      away_ok += s >= 0 && mesh.bone[v] >= 0 && truth_label_of_bone[size_t(mesh.bone[v])] == run.truth.surface_labels[size_t(s)];
    }
    std::printf("%s: away from joints (%.1f%% of vertices): label accuracy %.2f%%\n", run.truth.toy.c_str(),
                100.0 * double(away) / double(mesh.positions.size()), 100.0 * double(away_ok) / double(std::max<int64_t>(away, 1)));
  }
  const double accuracy = double(correct) / double(mesh.positions.size());
  const double mean_distance = distance / double(mesh.positions.size());
  std::printf("%s: %zu vertices, %zu triangles, label accuracy %.2f%% (by nearest primitive %.2f%%), "
              "mean |distance| %.3f voxel\n",
              run.truth.toy.c_str(), mesh.positions.size(), mesh.triangles.size(), 100 * accuracy,
              100.0 * double(correct_primitive) / double(mesh.positions.size()), mean_distance / voxel);
  std::vector<std::pair<int, std::string>> worst;
  for (const auto& [what, n] : wrong) worst.push_back({n, what});
  std::sort(worst.rbegin(), worst.rend());
  const size_t shown = std::getenv("SKELSEG_WORST") ? size_t(std::atoi(std::getenv("SKELSEG_WORST"))) : 6;
  for (size_t i = 0; i < worst.size() && i < shown; ++i) std::printf("  %6d %s\n", worst[i].first, worst[i].second.c_str());
  EXPECT_GE(accuracy, min_accuracy);
  EXPECT_LT(mean_distance, voxel);

  // No triangle spans a cut.
  {
    std::map<int, std::map<int, int>> parts;  // part -> bone -> vertices
    for (size_t v = 0; v < mesh.positions.size(); ++v) ++parts[mesh.part[v]][mesh.bone[v]];
    for (const auto& [p, by_bone] : parts) {
      int n = 0;
      std::string what;
      for (const auto& [b, c] : by_bone) {
        n += c;
        what += " " + (b < 0 ? std::string("none") : run.tree.bone_name(bones[size_t(b)])) + ":" + std::to_string(c);
      }
      if (parts.size() > 1) std::printf("  part %d: %d vertices,%s\n", p, n, n < 2000 ? what.c_str() : "");
    }
  }
  // One piece: the cuts open slits, they cut no limb off (specks are dropped).
  EXPECT_EQ(1 + *std::max_element(mesh.part.begin(), mesh.part.end()), 1);
  const auto graph = bone_graph_distances(run.tree);
  int64_t spanning = 0;
  std::map<std::string, int> spanning_pairs;
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.bone[size_t(t[c])], b = mesh.bone[size_t(t[(c + 1) % 3])];
      if (a >= 0 && b >= 0 && graph[size_t(a)][size_t(b)] >= 3) {
        ++spanning;
        ++spanning_pairs[run.tree.bone_name(bones[size_t(std::min(a, b))]) + " | " +
                         run.tree.bone_name(bones[size_t(std::max(a, b))])];
      }
    }
  std::string spanned;
  for (const auto& [pair, n] : spanning_pairs) spanned += " " + pair + ": " + std::to_string(n) + ";";
  EXPECT_EQ(spanning, 0) << "triangle edges joining bones 3 or more apart:" << spanned;

  // The triangle budget (simplify_mesh.h) keeps all of that: closed, no triangle across a
  // cut, the full surface within a quarter voxel of it on average (issue 24 item 1).
  {
    const Mesh& simple = run.simplified;
    EXPECT_TRUE(check_mesh_edges(simple).watertight());
    if (mesh.triangles.size() > size_t(SimplifyMeshOptions{}.target_triangles)) {
      EXPECT_LE(simple.triangles.size(), size_t(SimplifyMeshOptions{}.target_triangles) * 11 / 10);
    }
    int64_t simple_spanning = 0;
    for (const auto& t : simple.triangles)
      for (int c = 0; c < 3; ++c) {
        const int a = simple.bone[size_t(t[c])], b = simple.bone[size_t(t[(c + 1) % 3])];
        simple_spanning += a >= 0 && b >= 0 && graph[size_t(a)][size_t(b)] >= 3;
      }
    EXPECT_EQ(simple_spanning, 0) << "simplified: triangle edges joining bones 3 or more apart";
    const std::vector<double> d = distances_to_surface(mesh.positions, simple.positions, simple.triangles);
    const double mean_error = std::accumulate(d.begin(), d.end(), 0.0) / double(d.size());
    EXPECT_LT(mean_error, 0.25 * voxel);
    EXPECT_LE(welded_edge_faults(simple.positions, simple.triangles), welded_edge_faults(mesh.positions, mesh.triangles));
  }

  // Where the named bone groups touched, their vertices lie within a voxel of each other
  // and still no mesh edge joins them: separate sheets.
  auto bone_index = [&](const std::string& name) {
    for (size_t b = 0; b < bones.size(); ++b)
      if (run.tree.bone_name(bones[b]) == name) return int(b);
    ADD_FAILURE() << "no bone " << name;
    return -1;
  };
  if (std::getenv("SKELSEG_CONTACTS")) {
    std::map<std::pair<int, int>, int> close;
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      for (size_t u = 0; u < mesh.positions.size(); u += 1) {
        const int a = mesh.bone[v], b = mesh.bone[u];
        if (a < 0 || b < 0 || graph[size_t(a)][size_t(b)] < 3 || a >= b) continue;
        if ((mesh.positions[v] - mesh.positions[u]).norm() < voxel) ++close[{a, b}];
      }
    for (const auto& [ab, n] : close)
      std::printf("  close %s | %s: %d\n", run.tree.bone_name(bones[size_t(ab.first)]).c_str(),
                  run.tree.bone_name(bones[size_t(ab.second)]).c_str(), n);
  }
  for (const auto& [limb, body] : contacts) {
    const int a = bone_index(limb), b = bone_index(body);
    std::vector<Eigen::Vector3d> body_points;
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      if (mesh.bone[v] == b) body_points.push_back(mesh.positions[v].cast<double>());
    int touching = 0;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      if (mesh.bone[v] != a) continue;
      for (const auto& q : body_points)
        if ((q - mesh.positions[v].cast<double>()).norm() < voxel) {
          ++touching;
          break;
        }
    }
    std::printf("  contact %s | %s: %d vertices of the first within a voxel of the second\n", limb.c_str(),
                body.c_str(), touching);
    EXPECT_GT(touching, 10) << limb << " never touched " << body;
    EXPECT_GE(graph[size_t(a)][size_t(b)], 3);  // so the triangle check above covers them
  }
}

// Floors of what the pipeline reaches today (issue 4 asks 97%), under the measured
// humanoid 85.2% (tilted 84.4%) and quadruped 84.0% at seed 3 since the graph-cut labels
// (segment/label_bones_by_graph_cut.h, 2026-12-25; 83.4%, 82.9% and 84.4% with the
// least-cost labels and the neck moves before; the quadruped at seeds 1, 5, 7: 83.2, 83.3,
// 84.4%). The vertex bones are re-judged by the bone shapes (relabel_by_bone_shapes.h:
// quadruped 78.7% -> 82.5%, the neck's and tail's skin where they leave the chest and
// rump). Most errors left are boundaries between nearby bones one to five voxels from
// where the truth's overlapping primitives cross (the chest's back, the thigh tops in the
// pelvis sphere, the neck below the head); SKELSEG_VOXELS=1 prints the ceiling of giving
// each vertex its voxel's bone (about 95%, so 97% needs the surface re-judged, not only
// the voxels).
constexpr double kHumanoidFloor = 0.805;
constexpr double kQuadrupedFloor = 0.835;

SynthOptions scan_options(const std::string& toy, double tilt) {
  SynthOptions o;
  o.toy = toy;
  o.seed = std::getenv("SKELSEG_SEED") ? std::atoi(std::getenv("SKELSEG_SEED")) : 3;
  o.cameras = 24;
  o.rings = 2;
  o.tilt_deg = tilt;
  o.surface_candidates = 1000000;
  if (std::getenv("SKELSEG_EXACT")) { o.click_noise_px = 0; o.noise = false; }
  return o;
}

TEST(MeshTruth, HumanoidPawsAndLegsComeApart) {
  check_mesh(mesh_of_synth(scan_options("humanoid", 20), "mesh-humanoid"), kHumanoidFloor,
             {{"l_wrist->l_hand", "pelvis->spine"}, {"r_wrist->r_hand", "pelvis->spine"},
              {"l_knee->l_foot", "r_knee->r_foot"}});
}

TEST(MeshTruth, QuadrupedLegsComeApart) {
  check_mesh(mesh_of_synth(scan_options("quadruped", 20), "mesh-quadruped"), kQuadrupedFloor,
             {{"fl_elbow->fl_paw", "fr_elbow->fr_paw"}, {"bl_knee->bl_paw", "br_knee->br_paw"}});
}

TEST(MeshTruth, HumanoidInAThirtyDegreeTiltedWorld) {
  check_mesh(mesh_of_synth(scan_options("humanoid", 30), "mesh-humanoid-tilted"), kHumanoidFloor,
             {{"l_wrist->l_hand", "pelvis->spine"}, {"l_knee->l_foot", "r_knee->r_foot"}});
}

}  // namespace
