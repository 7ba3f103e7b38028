// End to end against the generator's truth: the humanoid and quadruped toys are
// voxelised directly from their signed distance (a 128^3 grid over a 0.25 m cube in the
// model frame, as the paper scans), seeded from the true node positions and radii,
// distances by fast marching, voxels assigned (ties by bone shape depth); the label
// accuracy against the truth's nearest-primitive bone is printed and held above a floor,
// and the fused contacts (legs, arm/belly) produce cuts.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>

#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/synth/toy_model.h"

namespace {

using namespace skelseg;

void check_toy(const std::string& kind, double min_accuracy) {
  const ToyModel model = make_toy_model(kind, 7);
  VolumeGrid grid;  // the model frame is the world here
  grid.dims = Eigen::Vector3i(128, 128, 128);
  grid.voxel_size = 0.25 / 128;
  grid.grid_to_world = Eigen::Translation3d(-0.125, 0.0, -0.125);
  std::vector<uint8_t> solid(grid.count(), 0);
  std::vector<int> truth_bone(grid.count(), -1);
  for (int k = 0; k < 128; ++k)
    for (int j = 0; j < 128; ++j)
      for (int i = 0; i < 128; ++i) {
        int nearest = -1;
        if (toy_sdf(model, grid.voxel_center_world(i, j, k), &nearest) < 0) {
          solid[grid.index(i, j, k)] = 1;
          truth_bone[grid.index(i, j, k)] = model.primitives[nearest].bone;
        }
      }
  const SolidIndex index = make_solid_index(grid, solid);
  const auto bones = model.tree.bones();
  std::vector<std::vector<int32_t>> seeds;
  std::vector<BoneShape> shapes;
  int fallbacks = 0;
  for (const auto& [p, c] : bones) {
    shapes.emplace_back(model.nodes[p], model.node_radii[p], model.nodes[c], model.node_radii[c]);
    const BoneSeeds s = bone_seeds(index, shapes.back());
    fallbacks += s.fallback;
    seeds.push_back(s.voxels);
  }
  const BoneAssignment a = assign_bones(bone_distances(index, seeds), &index, &shapes);
  int64_t correct = 0;
  for (int32_t s = 0; s < index.size(); ++s) correct += a.bone[s] == truth_bone[index.dense[s]];
  const double accuracy = double(correct) / index.size();
  if (std::getenv("SKELSEG_CONFUSION")) {
    std::map<std::pair<int, int>, int> confusion;
    for (int32_t s = 0; s < index.size(); ++s)
      if (a.bone[s] != truth_bone[index.dense[s]]) ++confusion[{truth_bone[index.dense[s]], a.bone[s]}];
    for (const auto& [k, v] : confusion)
      if (v > 300)
        std::printf("  truth %s got %s: %d\n", model.tree.bone_name(bones[k.first]).c_str(),
                    model.tree.bone_name(bones[k.second]).c_str(), v);
  }
  const CutEdges cuts = cut_edges(index, a.bone, bone_graph_distances(model.tree));
  std::printf("%s: %d solid voxels, %zu bones, voxel label accuracy %.4f, %lld of %lld pairs cut, "
              "%d seed fallbacks\n",
              kind.c_str(), index.size(), bones.size(), accuracy, (long long)cuts.cut_pairs,
              (long long)cuts.adjacent_pairs, fallbacks);
  EXPECT_EQ(a.unreachable, 0);
  EXPECT_EQ(fallbacks, 0);
  EXPECT_GE(accuracy, min_accuracy);
  EXPECT_GT(cuts.cut_pairs, 100);  // the toys' contacts are fused on purpose
  // A cut pair whose two voxels truly belong to one bone would tear a part apart.
  int64_t wrong_cuts = 0;
  std::map<std::tuple<int, int, int>, int> wrong_by;
  for (int32_t s = 0; s < index.size(); ++s)
    for (int dir = 1; dir < 6; dir += 2)
      if (cuts.cut_mask[s] >> dir & 1)
      {
        const int t = truth_bone[index.dense[s]];
        if (t == truth_bone[index.dense[index.neighbours[s][dir]]]) {
          ++wrong_cuts;
          if (std::getenv("SKELSEG_CONFUSION")) ++wrong_by[{t, a.bone[s], a.bone[index.neighbours[s][dir]]}];
        }
      }
  for (const auto& [k, v] : wrong_by)
    if (v > 20)
      std::printf("  wrong cut in %s: %s | %s: %d\n", model.tree.bone_name(bones[std::get<0>(k)]).c_str(),
                  model.tree.bone_name(bones[std::get<1>(k)]).c_str(),
                  model.tree.bone_name(bones[std::get<2>(k)]).c_str(), v);
  std::printf("%s: %lld cut pairs join voxels of one true bone\n", kind.c_str(), (long long)wrong_cuts);
}

// Regression floors just under the measured accuracy at seed 7: humanoid 0.868,
// quadruped 0.964 (0.872 and 0.695 while ties were judged by the full bone hulls, which
// gave the head sphere to head->nose and the rump to pelvis->tail_mid). The humanoid's
// rest: the truth's belly sphere bulges out of the pelvis->spine hull where the paws
// press on it, so those belly voxels are geodesically nearer the forearm seeds (the wrong
// cuts), and the chest's neck end goes to neck->head. SKELSEG_CONFUSION=1 prints the
// confused bone pairs and where cuts split one true bone.
TEST(SegmentTruth, Humanoid) { check_toy("humanoid", 0.86); }
TEST(SegmentTruth, Quadruped) { check_toy("quadruped", 0.96); }

}  // namespace
