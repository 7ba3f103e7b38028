// The harmonic bone weights (skin/harmonic_bone_weights.h) against the solutions known in
// closed form: on a bar seeded at both ends the weight is linear along it (with unequal
// conductances, piecewise linear with the series-resistor split); the weights of all
// bones sum to 1; a voxel two bones seed holds 1/2 for each; a cut face insulates; a
// piece no seed reaches is reported unreached with weight 0. Also the cores of
// distance/bone_core_seeds.h and the depth of skin/depth_conductance.h.
#include <gtest/gtest.h>

#include <cmath>

#include "distance_solids.h"
#include "skelseg/distance/bone_core_seeds.h"
#include "skelseg/skin/depth_conductance.h"
#include "skelseg/skin/harmonic_bone_weights.h"
#include "skelseg/skin/weigh_by_bone_radius.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;

// A bar of L x 3 x 3 voxels (1 mm) and the solid ids of its slab at x = i.
struct Bar {
  SolidIndex index;
  std::vector<int32_t> slab(int i) const {
    std::vector<int32_t> out;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) out.push_back(index.find(i, j, k));
    return out;
  }
};
Bar make_bar(int length, int gap_at = -1) {
  const VolumeGrid g = make_grid(length, 3, 3, 0.001);
  return {make_solid_index(g, make_mask(g, [&](int i, int, int) { return i != gap_at; }))};
}

TEST(HarmonicBoneWeights, LinearAlongABarSeededAtBothEnds) {
  const int L = 40;
  const Bar bar = make_bar(L);
  const HarmonicWeights w = harmonic_bone_weights(bar.index, {bar.slab(0), bar.slab(L - 1)});
  ASSERT_EQ(w.weight.size(), 2u);
  for (int i = 0; i < L; ++i)
    for (int32_t s : bar.slab(i)) {
      EXPECT_NEAR(w.weight[0][size_t(s)], double(L - 1 - i) / (L - 1), 1e-3) << i;
      EXPECT_NEAR(w.weight[0][size_t(s)] + w.weight[1][size_t(s)], 1.0, 1e-3) << i;
      EXPECT_EQ(w.reached[size_t(s)], 1);
    }
  EXPECT_LT(w.residual[0], HarmonicOptions{}.tolerance);
  EXPECT_GT(w.iterations[0], 0);
}

TEST(HarmonicBoneWeights, ConductancesSplitTheDropLikeResistorsInSeries) {
  // Voxels at x < 20 conduct 1, the rest 4: an edge between two voxels conducts their
  // harmonic mean, so the weight at x = k is 1 - R(k) / R, R(k) the resistance of the
  // edges before k.
  const int L = 40;
  const Bar bar = make_bar(L);
  std::vector<float> c(size_t(bar.index.size()));
  for (int32_t s = 0; s < bar.index.size(); ++s) c[size_t(s)] = bar.index.voxel(s).x() < 20 ? 1.f : 4.f;
  std::vector<double> edge_resistance;
  for (int e = 0; e + 1 < L; ++e) {
    const double a = e < 20 ? 1 : 4, b = e + 1 < 20 ? 1 : 4;
    edge_resistance.push_back(1.0 / (2 * a * b / (a + b)));
  }
  double total = 0;
  for (double r : edge_resistance) total += r;
  const HarmonicWeights w = harmonic_bone_weights(bar.index, {bar.slab(0), bar.slab(L - 1)}, c);
  double before = 0;
  for (int i = 0; i < L; ++i) {
    for (int32_t s : bar.slab(i)) EXPECT_NEAR(w.weight[0][size_t(s)], 1.0 - before / total, 1e-3) << i;
    if (i + 1 < L) before += edge_resistance[size_t(i)];
  }
}

TEST(HarmonicBoneWeights, SharedSeedsHoldOneOverTheirBonesAndTheSumIsOne) {
  const int L = 30;
  const Bar bar = make_bar(L);
  // Bones 0 and 1 share the middle slab; bone 2 is seeded at both ends.
  std::vector<int32_t> ends = bar.slab(0);
  for (int32_t s : bar.slab(L - 1)) ends.push_back(s);
  const HarmonicWeights w = harmonic_bone_weights(bar.index, {bar.slab(15), bar.slab(15), ends});
  for (int32_t s : bar.slab(15)) {
    EXPECT_FLOAT_EQ(w.weight[0][size_t(s)], 0.5f);
    EXPECT_FLOAT_EQ(w.weight[1][size_t(s)], 0.5f);
    EXPECT_FLOAT_EQ(w.weight[2][size_t(s)], 0.0f);
  }
  for (int32_t s = 0; s < bar.index.size(); ++s)
    EXPECT_NEAR(w.weight[0][size_t(s)] + w.weight[1][size_t(s)] + w.weight[2][size_t(s)], 1.0, 1e-3);
  // Between the middle and an end, linear: a quarter of the way from the end, 1/4 shared.
  for (int32_t s : bar.slab(L - 1 - 7)) EXPECT_NEAR(w.weight[0][size_t(s)], 0.5 * 7.0 / 14.0, 2e-3);
}

TEST(HarmonicBoneWeights, ACutFaceInsulatesAndAnUnseededPieceIsUnreached) {
  const int L = 40;
  // A gap at x = 30 leaves a piece x > 30 that touches no seed.
  const Bar bar = make_bar(L, 30);
  std::vector<uint8_t> cut(size_t(bar.index.size()), 0);
  for (int32_t s : bar.slab(19)) cut[size_t(s)] |= 1u << 1;  // +x face of x = 19
  for (int32_t s : bar.slab(20)) cut[size_t(s)] |= 1u << 0;  // -x face of x = 20
  const HarmonicWeights w = harmonic_bone_weights(bar.index, {bar.slab(0), bar.slab(29)}, {}, cut);
  for (int i = 0; i < L; ++i) {
    if (i == 30) continue;
    for (int32_t s : bar.slab(i)) {
      const float a = w.weight[0][size_t(s)], b = w.weight[1][size_t(s)];
      if (i < 20) {
        EXPECT_NEAR(a, 1.0, 1e-3) << i;
        EXPECT_NEAR(b, 0.0, 1e-3) << i;
      } else if (i < 30) {
        EXPECT_NEAR(a, 0.0, 1e-3) << i;
        EXPECT_NEAR(b, 1.0, 1e-3) << i;
      } else {
        EXPECT_EQ(w.reached[size_t(s)], 0) << i;
        EXPECT_EQ(a, 0.f);
        EXPECT_EQ(b, 0.f);
      }
    }
  }
}

TEST(HarmonicBoneWeights, TheCoarseStartMeetsTheToleranceSoonerAcrossACut) {
  // A 24 x 24 x 6 slab seeded at x = 0 and x = 23, cut between x = 12 and 13 except for
  // y >= 18 (the way round): the weight jumps across the cut. The cut runs through the
  // coarse start's 2x2x2 blocks (x = 12 and 13 share one), which split there: the
  // result must be as close to a tight solve's as the start from 0's, in fewer iterations.
  const VolumeGrid g = make_grid(24, 24, 6, 0.001);
  const SolidIndex index = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
  std::vector<int32_t> left, right;
  std::vector<uint8_t> cut(size_t(index.size()), 0);
  for (int32_t s = 0; s < index.size(); ++s) {
    const Eigen::Vector3i v = index.voxel(s);
    if (v.x() == 0) left.push_back(s);
    if (v.x() == 23) right.push_back(s);
    if (v.y() < 18 && v.x() == 12) cut[size_t(s)] |= 1u << 1;
    if (v.y() < 18 && v.x() == 13) cut[size_t(s)] |= 1u << 0;
  }
  HarmonicOptions tight;
  tight.coarse_start = false;
  tight.tolerance = 1e-9;
  const HarmonicWeights ref = harmonic_bone_weights(index, {left, right}, {}, cut, tight);
  HarmonicOptions from_zero;
  from_zero.coarse_start = false;
  HarmonicOptions coarse;
  coarse.coarse_min_voxels = 0;
  const HarmonicWeights a = harmonic_bone_weights(index, {left, right}, {}, cut, from_zero);
  const HarmonicWeights b = harmonic_bone_weights(index, {left, right}, {}, cut, coarse);
  ASSERT_EQ(b.coarse_iterations.size(), 2u);
  EXPECT_TRUE(a.coarse_iterations.empty());
  auto worst = [&](const HarmonicWeights& w) {
    double e = 0;
    for (size_t k = 0; k < 2; ++k)
      for (size_t s = 0; s < w.weight[k].size(); ++s) e = std::max(e, double(std::abs(w.weight[k][s] - ref.weight[k][s])));
    return e;
  };
  EXPECT_LT(worst(b), 2e-3);
  EXPECT_LE(worst(b), worst(a) + 1e-4);
  EXPECT_LT(b.iterations[0], a.iterations[0]);
  EXPECT_LT(b.residual[0], coarse.tolerance);
  // Across the cut the weight jumps (the two sides see their own seeds first).
  const float near_left = b.weight[0][size_t(index.find(12, 2, 3))], near_right = b.weight[0][size_t(index.find(13, 2, 3))];
  EXPECT_GT(near_left - near_right, 0.2f);
}

TEST(HarmonicBoneWeights, BadInputsAreRefused) {
  const Bar bar = make_bar(10);
  EXPECT_THROW(harmonic_bone_weights(bar.index, {{bar.index.size()}}), std::invalid_argument);
  EXPECT_THROW(harmonic_bone_weights(bar.index, {bar.slab(0)}, std::vector<float>(3, 1.f)), std::invalid_argument);
  EXPECT_THROW(harmonic_bone_weights(bar.index, {bar.slab(0)}, std::vector<float>(size_t(bar.index.size()), 0.f)),
               std::invalid_argument);
  EXPECT_THROW(harmonic_bone_weights(bar.index, {bar.slab(0)}, {}, std::vector<uint8_t>(2, 0)), std::invalid_argument);
}

TEST(BoneWeightSeeds, TheCoreIsThinnerAndStopsShortOfAJointButNotOfALeaf) {
  // A 60 x 21 x 21 solid; a bone along x from 10.5 to 50.5 mm (voxel centres 10 and 50)
  // of radius 7 mm: its core has radius 3.5 mm.
  const VolumeGrid g = make_grid(60, 21, 21, 0.001);
  const SolidIndex index = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
  const BoneShape shape(Eigen::Vector3d(0.0105, 0.0105, 0.0105), 0.007, Eigen::Vector3d(0.0505, 0.0105, 0.0105), 0.007);
  for (const bool leaf : {false, true}) {
    const BoneSeeds seeds = bone_core_seeds(index, shape, leaf);
    ASSERT_FALSE(seeds.fallback);
    int lo = 1000, hi = -1;
    double widest = 0;
    for (int32_t s : seeds.voxels) {
      const Eigen::Vector3d p = index.center_world(s);
      lo = std::min(lo, index.voxel(s).x()), hi = std::max(hi, index.voxel(s).x());
      widest = std::max(widest, std::hypot(p.y() - 0.0105, p.z() - 0.0105));
    }
    EXPECT_LE(widest, 0.0035 + 1e-9);  // scale 0.5
    EXPECT_GE(widest, 0.0035 - 0.0015);
    // Trim 0.15 of 40 mm = 6 mm off the parent end: the core starts at 16.5 mm, its cap
    // reaching 13.0 (voxel 13's centre at 13.5 mm is inside, voxel 12's at 12.5 is not).
    EXPECT_EQ(lo, 13);
    // Off the child end too (44.5 + 3.5 = 48 mm: voxel 47), unless it is a leaf (54 mm: 53).
    EXPECT_EQ(hi, leaf ? 53 : 47);
  }
}

TEST(WeighByBoneRadius, SkinFarOutsideAThinBonesTubeGoesToTheFatBoneItIsInside) {
  // A thin bone (radius 2 mm) along x at y = 2.5 mm and a fat one (radius 20 mm) along x
  // at y = 20.5 mm; voxel centres at 0.5 mm + i.
  const VolumeGrid g = make_grid(40, 40, 3, 0.001);
  const SolidIndex index = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
  const std::vector<BoneShape> judged = {
      BoneShape(Eigen::Vector3d(0.0, 0.0025, 0.0015), 0.002, Eigen::Vector3d(0.04, 0.0025, 0.0015), 0.002),
      BoneShape(Eigen::Vector3d(0.0, 0.0205, 0.0015), 0.02, Eigen::Vector3d(0.04, 0.0205, 0.0015), 0.02)};
  std::vector<std::vector<float>> w(2, std::vector<float>(size_t(index.size()), 0.5f));
  const int32_t lone = index.find(5, 39, 0);
  w[0][size_t(lone)] = 0.f, w[1][size_t(lone)] = 1.f;  // a voxel only the fat bone weighs
  const std::vector<std::vector<float>> before = w;
  weigh_by_bone_radius(w, index, judged, 2.0);
  for (int32_t v = 0; v < index.size(); ++v) EXPECT_NEAR(w[0][size_t(v)] + w[1][size_t(v)], 1.0, 1e-6);
  // On the thin bone's axis, inside both tubes: unchanged.
  EXPECT_FLOAT_EQ(w[0][size_t(index.find(10, 2, 1))], 0.5f);
  // 12 mm off the thin bone's axis (4 of its softened radii, 3 outside), 6 mm off the fat
  // one's: the thin bone keeps exp(-(3 / 2)^2) of its share.
  const double kept = std::exp(-1.5 * 1.5);
  EXPECT_NEAR(w[0][size_t(index.find(10, 14, 1))], kept / (1 + kept), 1e-4);
  // Zero stays zero.
  EXPECT_EQ(w[0][size_t(lone)], 0.f);
  EXPECT_EQ(w[1][size_t(lone)], 1.f);
  EXPECT_THROW(weigh_by_bone_radius(w, index, judged, 0.0), std::invalid_argument);
  EXPECT_THROW(weigh_by_bone_radius(w, index, {judged[0]}, 2.0), std::invalid_argument);
  (void)before;
}

TEST(DepthConductance, GrowsInwardsFromTheSurface) {
  const VolumeGrid g = make_grid(15, 15, 15, 0.001);
  const SolidIndex index = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
  const std::vector<float> c = depth_conductance(index, 2.0);
  EXPECT_FLOAT_EQ(c[size_t(index.find(0, 7, 7))], 0.25f);                 // boundary: (0 + 1/2)^2
  EXPECT_FLOAT_EQ(c[size_t(index.find(3, 7, 7))], 3.5f * 3.5f);           // 3 voxels in
  // The centre is 7 voxels from every face; first-order marching from all six faces at
  // once reads it a little short (its upwind update mixes three axes).
  EXPECT_NEAR(std::sqrt(c[size_t(index.find(7, 7, 7))]), 7.5, 0.75);
  EXPECT_GT(c[size_t(index.find(7, 7, 7))], c[size_t(index.find(5, 7, 7))]);
  EXPECT_THROW(depth_conductance(index, -1.0), std::invalid_argument);
}

}  // namespace
