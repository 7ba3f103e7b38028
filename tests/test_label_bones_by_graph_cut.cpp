// The graph-cut labelling (segment/label_bones_by_graph_cut.h) on small solids whose true
// labels are known: a rod (a limb) lying along a slab (a body), fused along the contact.
// - With noisy costs (the costs a scan gives are not clean), least cost labels the contact
//   voxel by voxel in salt and pepper; the graph cut puts the whole boundary on the
//   contact plane.
// - Cores are held, and the result is a minimum: no single voxel's change lowers the
//   energy.
// - Mismatched inputs are caller bugs (std::invalid_argument).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "distance_solids.h"
#include "skelseg/distance/solid_depth.h"
#include "skelseg/segment/label_bones_by_graph_cut.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;

// A slab y in [0, 6) under a rod y in [6, 10), z in [4, 8), both x in [0, 24); bones 0
// (the slab) and 1 (the rod) one edge apart, so that with cut threshold 1 they are cut
// apart as touching far bones are. Truth: the rod's voxels are bone 1.
struct RodOnSlab {
  SolidIndex index;
  SkeletonTree tree;
  std::vector<int> truth;
  std::vector<std::vector<float>> costs;
  std::vector<std::vector<int32_t>> cores;
};

RodOnSlab rod_on_slab(double noise, unsigned seed) {
  RodOnSlab r;
  const VolumeGrid g = make_grid(24, 12, 12, 0.002);
  r.index = make_solid_index(g, make_mask(g, [](int, int j, int k) { return j < 6 || (j < 10 && k >= 4 && k < 8); }));
  r.tree.names = {"root", "slab", "rod"};
  r.tree.parent = {-1, 0, 1};
  std::mt19937 rng(seed);
  std::normal_distribution<float> jitter(0.0f, float(noise));
  r.costs.assign(2, std::vector<float>(size_t(r.index.size())));
  r.cores.assign(2, {});
  for (int32_t s = 0; s < r.index.size(); ++s) {
    const Eigen::Vector3i v = r.index.voxel(s);
    r.truth.push_back(v.y() >= 6 ? 1 : 0);
    // Relative costs of the kind relative_bone_costs gives: distance from the bone's axis
    // over its radius (the slab's mid-plane y = 3, half-thickness 3; the rod's axis y = 8,
    // z = 6, radius 2), plus noise.
    const float slab = float(std::abs(v.y() + 0.5 - 3.0) / 3.0);
    const float rod = float(std::hypot(v.y() + 0.5 - 8.0, v.z() + 0.5 - 6.0) / 2.0);
    r.costs[0][size_t(s)] = slab + jitter(rng);
    r.costs[1][size_t(s)] = rod + jitter(rng);
    if (slab < 0.5) r.cores[0].push_back(s);  // half the radius, as distance/bone_core_seeds.h
    if (rod < 0.5) r.cores[1].push_back(s);
  }
  return r;
}

double accuracy(const RodOnSlab& r, const std::vector<int32_t>& bone) {
  int64_t right = 0;
  for (size_t s = 0; s < bone.size(); ++s) right += bone[s] == r.truth[s];
  return double(right) / double(bone.size());
}

TEST(LabelBonesByGraphCut, PutsTheBoundaryOnTheContactWhereLeastCostScattersIt) {
  const RodOnSlab r = rod_on_slab(0.5, 7);
  std::vector<int32_t> least(r.truth.size());
  for (size_t s = 0; s < least.size(); ++s) least[s] = r.costs[1][s] < r.costs[0][s] ? 1 : 0;
  const double least_accuracy = accuracy(r, least);
  GraphCutLabelOptions o;
  o.depth_exponent = 0;  // the slab's and the rod's faces alike: the test is about the data
  const GraphCutLabels cut = label_bones_by_graph_cut(r.index, r.costs, r.tree, 1, r.cores, solid_depth(r.index), o);
  const double cut_accuracy = accuracy(r, cut.bone);
  std::printf("rod on slab, noisy costs: least cost %.4f, graph cut %.4f (%d cycles, %lld free voxels)\n", least_accuracy,
              cut_accuracy, cut.cycles, (long long)cut.free_voxels);
  EXPECT_LT(least_accuracy, 0.97);  // the noise scatters the boundary (else the test is void)
  EXPECT_GT(cut_accuracy, 0.995);
  EXPECT_GE(cut.cycles, 1);
  EXPECT_GT(cut.free_voxels, 0);
}

TEST(LabelBonesByGraphCut, HoldsCoresAndEndsAtALocalMinimum) {
  const RodOnSlab r = rod_on_slab(0.25, 11);
  const std::vector<float> depth = solid_depth(r.index);
  const GraphCutLabelOptions o;
  const GraphCutLabels cut = label_bones_by_graph_cut(r.index, r.costs, r.tree, 1, r.cores, depth, o);
  for (int b = 0; b < 2; ++b)
    for (int32_t s : r.cores[size_t(b)]) {
      const size_t v = size_t(s);
      const int other = 1 - b;
      if (r.costs[size_t(b)][v] <= r.costs[size_t(other)][v]) {
        EXPECT_EQ(cut.bone[v], b) << "core voxel " << s;
      }
    }
  // The energy of label_bones_by_graph_cut.h, voxel by voxel: flipping any one free voxel
  // (not a held core, within the band) must not lower it.
  auto face = [&](size_t u, size_t v) { return std::pow(double(std::min(depth[u], depth[v])) + 0.5, o.depth_exponent); };
  int64_t improvable = 0;
  for (int32_t s = 0; s < r.index.size(); ++s) {
    const size_t v = size_t(s);
    const int b = cut.bone[v], other = 1 - b;
    bool core = false;
    for (int32_t c : r.cores[size_t(b)]) core = core || c == s;
    if (core) continue;
    const double least = std::min(r.costs[0][v], r.costs[1][v]);
    if (r.costs[size_t(other)][v] - least > o.band) continue;
    double delta = o.data_weight * (double(r.costs[size_t(other)][v]) - double(r.costs[size_t(b)][v]));
    for (int32_t t : r.index.neighbours[v]) {
      if (t < 0) continue;
      const double w = face(v, size_t(t));
      delta += (cut.bone[size_t(t)] != other ? w : 0.0) - (cut.bone[size_t(t)] != b ? w : 0.0);
    }
    improvable += delta < -1e-6;
  }
  EXPECT_EQ(improvable, 0);
}

TEST(LabelBonesByGraphCut, RejectsMismatchedInputs) {
  const RodOnSlab r = rod_on_slab(0.0, 1);
  const std::vector<float> depth = solid_depth(r.index);
  auto short_costs = r.costs;
  short_costs[1].pop_back();
  EXPECT_THROW(label_bones_by_graph_cut(r.index, short_costs, r.tree, 1, r.cores, depth), std::invalid_argument);
  EXPECT_THROW(label_bones_by_graph_cut(r.index, r.costs, r.tree, 1, {r.cores[0]}, depth), std::invalid_argument);
  EXPECT_THROW(label_bones_by_graph_cut(r.index, r.costs, r.tree, 1, r.cores, std::vector<float>(3, 0.0f)),
               std::invalid_argument);
  auto bad_core = r.cores;
  bad_core[0].push_back(r.index.size());
  EXPECT_THROW(label_bones_by_graph_cut(r.index, r.costs, r.tree, 1, bad_core, depth), std::invalid_argument);
  SkeletonTree one_bone;
  one_bone.names = {"root", "slab"};
  one_bone.parent = {-1, 0};
  EXPECT_THROW(label_bones_by_graph_cut(r.index, r.costs, one_bone, 1, r.cores, depth), std::invalid_argument);
}

}  // namespace
