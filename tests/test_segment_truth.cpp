// End to end against the generator's truth: the humanoid and quadruped toys are
// voxelised directly from their signed distance (a 128^3 grid over a 0.25 m cube in the
// model frame, as the paper scans), seeded from the true node positions and radii (or
// from radii estimated on the solid), distances by fast marching, voxels assigned (ties
// by bone shape depth); the label accuracy against the truth's nearest-primitive bone is
// printed over all solid voxels and over the shell (solid voxels with a non-solid
// 6-neighbour: the mesh's vertices take their bone from these), held above floors, and
// the fused contacts (legs, arm/belly) produce cuts.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>

#include "skelseg/distance/bone_core_seeds.h"
#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/distance/estimate_node_radius.h"
#include "skelseg/distance/solid_depth.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/label_bones_by_graph_cut.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/segment/relative_bone_costs.h"
#include "skelseg/synth/toy_model.h"

namespace {

using namespace skelseg;

struct VoxelToy {
  ToyModel model;
  VolumeGrid grid;
  std::vector<uint8_t> solid;
  std::vector<int> truth_bone;  // dense; -1 outside
  SolidIndex index;
};

VoxelToy voxelise(const std::string& kind) {
  VoxelToy t;
  t.model = make_toy_model(kind, 7);
  t.grid.dims = Eigen::Vector3i(128, 128, 128);  // the model frame is the world here
  t.grid.voxel_size = 0.25 / 128;
  t.grid.grid_to_world = Eigen::Translation3d(-0.125, 0.0, -0.125);
  t.solid.assign(t.grid.count(), 0);
  t.truth_bone.assign(t.grid.count(), -1);
  for (int k = 0; k < 128; ++k)
    for (int j = 0; j < 128; ++j)
      for (int i = 0; i < 128; ++i) {
        int nearest = -1;
        if (toy_sdf(t.model, t.grid.voxel_center_world(i, j, k), &nearest) < 0) {
          t.solid[t.grid.index(i, j, k)] = 1;
          t.truth_bone[t.grid.index(i, j, k)] = t.model.primitives[nearest].bone;
        }
      }
  t.index = make_solid_index(t.grid, t.solid);
  return t;
}

struct Labels {
  double all = 0, shell = 0;  // accuracy over all solid voxels, over the shell
  BoneAssignment assignment;
  std::vector<BoneShape> shapes;
  int fallbacks = 0;
};

// Seeds from the bones' shapes with the given node radii, fields, labels (the least-cost
// assignment with plain distances, or the pipeline's default: the graph cut on relative
// costs, label_bones_by_graph_cut.h), accuracy.
Labels label(const VoxelToy& t, const std::vector<double>& radii, const char* what, bool graph_cut = false) {
  const auto bones = t.model.tree.bones();
  const SolidIndex& index = t.index;
  Labels l;
  std::vector<std::vector<int32_t>> seeds;
  for (const auto& [p, c] : bones) {
    l.shapes.emplace_back(t.model.nodes[p], radii[p], t.model.nodes[c], radii[c]);
    const BoneSeeds s = bone_seeds(index, l.shapes.back());
    l.fallbacks += s.fallback;
    seeds.push_back(s.voxels);
  }
  const auto fields = bone_distances(index, seeds);
  l.assignment = assign_bones(fields, &index, &l.shapes);
  if (graph_cut) {
    std::vector<int> children(size_t(t.model.tree.size()), 0);
    for (int p : t.model.tree.parent)
      if (p >= 0) ++children[size_t(p)];
    std::vector<std::vector<int32_t>> cores;
    for (size_t b = 0; b < bones.size(); ++b)
      cores.push_back(bone_core_seeds(index, l.shapes[b], children[size_t(bones[b].second)] == 0).voxels);
    l.assignment.bone = label_bones_by_graph_cut(index, relative_bone_costs(fields, index, l.shapes, kDefaultRelativeSofteningM),
                                                 t.model.tree, CutEdgesOptions{}.threshold, cores, solid_depth(index)).bone;
  }
  const auto& a = l.assignment;
  int64_t correct = 0, shell = 0, shell_correct = 0;
  std::map<std::pair<int, int>, int> confusion;
  for (int32_t s = 0; s < index.size(); ++s) {
    const int truth = t.truth_bone[index.dense[s]];
    const bool ok = a.bone[s] == truth;
    correct += ok;
    bool on_shell = false;
    for (int d = 0; d < 6; ++d) on_shell |= index.neighbours[s][d] < 0;
    if (!on_shell) continue;
    ++shell;
    shell_correct += ok;
    if (!ok) ++confusion[{truth, a.bone[s]}];
  }
  l.all = double(correct) / index.size();
  l.shell = double(shell_correct) / shell;
  std::printf("%s, %s radii%s: %d solid voxels (%lld on the shell), %zu bones, label accuracy "
              "%.4f over all solid voxels, %.4f on the shell, %d seed fallbacks\n",
              t.model.kind.c_str(), what, graph_cut ? ", graph cut" : "", index.size(), (long long)shell, bones.size(), l.all, l.shell,
              l.fallbacks);
  if (std::getenv("SKELSEG_CONFUSION"))
    for (const auto& [k, v] : confusion)
      if (v > 20)
        std::printf("  shell: truth %s got %s: %d\n", t.model.tree.bone_name(bones[k.first]).c_str(),
                    t.model.tree.bone_name(bones[k.second]).c_str(), v);
  return l;
}

void check_toy(const std::string& kind, double min_shell, double min_all, double max_estimate_loss, double min_cut_shell,
               double min_cut_all) {
  const VoxelToy t = voxelise(kind);
  const SolidIndex& index = t.index;
  const auto bones = t.model.tree.bones();
  const Labels given = label(t, t.model.node_radii, "given");
  EXPECT_EQ(given.assignment.unreachable, 0);
  EXPECT_EQ(given.fallbacks, 0);
  EXPECT_GE(given.shell, min_shell);
  EXPECT_GE(given.all, min_all);

  // Issue 4 item 1: radii estimated from the solid (estimate_node_radius, as for nodes
  // annotated without a size) against the generator's: the loss in accuracy is bounded.
  std::vector<double> estimated;
  for (const auto& node : t.model.nodes) estimated.push_back(estimate_node_radius(t.grid, t.solid, node));
  const Labels est = label(t, estimated, "estimated");
  EXPECT_EQ(est.fallbacks, 0);
  EXPECT_GE(est.shell, given.shell - max_estimate_loss);
  EXPECT_GE(est.all, given.all - max_estimate_loss);

  // A cut pair whose two voxels truly belong to one bone would tear a part apart.
  auto wrong_cuts_of = [&](const Labels& l, const char* what) {
    const CutEdges cuts = cut_edges(index, l.assignment.bone, bone_graph_distances(t.model.tree));
    EXPECT_GT(cuts.cut_pairs, 100) << what;  // the toys' contacts are fused on purpose
    int64_t wrong_cuts = 0;
    std::map<std::tuple<int, int, int>, int> wrong_by;
    const auto& bone = l.assignment.bone;
    for (int32_t s = 0; s < index.size(); ++s)
      for (int dir = 1; dir < 6; dir += 2)
        if (cuts.cut_mask[s] >> dir & 1) {
          const int truth = t.truth_bone[index.dense[s]];
          if (truth == t.truth_bone[index.dense[index.neighbours[s][dir]]]) {
            ++wrong_cuts;
            ++wrong_by[{truth, bone[s], bone[index.neighbours[s][dir]]}];
          }
        }
    if (std::getenv("SKELSEG_CONFUSION"))
      for (const auto& [k, v] : wrong_by)
        if (v > 20)
          std::printf("  wrong cut in %s: %s | %s: %d\n", t.model.tree.bone_name(bones[std::get<0>(k)]).c_str(),
                      t.model.tree.bone_name(bones[std::get<1>(k)]).c_str(),
                      t.model.tree.bone_name(bones[std::get<2>(k)]).c_str(), v);
    std::printf("%s, %s: %lld of %lld pairs cut, %lld of them join voxels of one true bone\n", kind.c_str(), what,
                (long long)cuts.cut_pairs, (long long)cuts.adjacent_pairs, (long long)wrong_cuts);
    return std::pair<int64_t, int64_t>(wrong_cuts, cuts.cut_pairs);
  };
  wrong_cuts_of(given, "least cost");
  // The pipeline's labels (the graph cut): floors under what seed 7 gives (this toy is
  // exact: no scan noise), and their cuts rarely split one true bone (least cost: the
  // humanoid's 648 of 776, the quadruped's 0 of 198; the graph cut 68 of 344 and 0 of 150,
  // the humanoid's along the hands and forearms lying on the belly, where the truth's
  // primitives overlap).
  const Labels cut = label(t, t.model.node_radii, "given", true);
  EXPECT_EQ(cut.assignment.unreachable, 0);
  EXPECT_GE(cut.shell, min_cut_shell);
  EXPECT_GE(cut.all, min_cut_all);
  const auto [wrong, pairs] = wrong_cuts_of(cut, "graph cut");
  EXPECT_LE(double(wrong), 0.25 * double(pairs));
}

// Regression floors just under what is measured at seed 7 (given radii: humanoid shell
// 0.8975, all 0.8684; quadruped shell 0.9665, all 0.9635), NOT the 97% target,
// which the humanoid misses: see assign_bones.h for where its errors are. Estimated radii
// (humanoid 0.8405 shell, 0.8150 all; quadruped 0.9423, 0.9485) lose up to 6 points: the
// estimate is the inscribed sphere at the node, and the generator's pelvis and hand
// spheres are larger than that (they poke out of the body, the hands' into the belly),
// which changes how the tie rule splits the pelvis sphere between the belly and the hips.
// SKELSEG_CONFUSION=1 prints the confused bone pairs on the shell and where cuts split one
// true bone.
// The graph cut (2026-12-25): humanoid shell 0.9230, all 0.8995; quadruped 0.9082, 0.8828,
// under least cost there: its Potts boundaries move the joints of the quadruped's thick
// body (hips, shoulders) towards narrower places, away from where this generator's
// primitives cross (label_bones_by_graph_cut.h gives the figures on artist rigs, which
// it wins).
TEST(SegmentTruth, Humanoid) { check_toy("humanoid", 0.89, 0.86, 0.065, 0.92, 0.895); }
TEST(SegmentTruth, Quadruped) { check_toy("quadruped", 0.96, 0.96, 0.03, 0.90, 0.875); }

}  // namespace
