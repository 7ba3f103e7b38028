// Cuts between far bones moved to the neck of the contact (segment/move_cuts_to_necks.h):
// a round body (radius 12 voxels) whose seeds are a ball 4 voxels inside its skin (a belly
// bulging out of its node spheres) touched by a limb (a capsule of radius 5 whose seeds
// fill it), overlapping by a voxel. Assignment by least geodesic distance gives the limb a
// rim of the body next to the contact; after the watershed of depth the cut lies at the
// neck, where the truth (the primitive of least signed distance) puts it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdio>
#include <set>

#include "distance_solids.h"
#include "skelseg/distance/fast_marching.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/move_cuts_to_necks.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;
using V3 = Eigen::Vector3d;

const V3 kBody(14, 16, 16), kLimbA(30, 16, 16), kLimbB(44, 16, 16);
constexpr double kBodyR = 12, kLimbR = 5, kSeedR = 8;

double body_sdf(const V3& p) { return (p - kBody).norm() - kBodyR; }
double limb_sdf(const V3& p) {
  const double t = std::clamp((p - kLimbA).dot(kLimbB - kLimbA) / (kLimbB - kLimbA).squaredNorm(), 0.0, 1.0);
  return (p - (kLimbA + t * (kLimbB - kLimbA))).norm() - kLimbR;
}
V3 centre(const SolidIndex& index, int32_t s) { return index.voxel(s).cast<double>(); }

struct Contact {
  SolidIndex index;
  std::vector<std::vector<float>> distances;
  std::vector<int32_t> truth;  // 0 body, 1 limb
};

Contact make_contact() {
  const VolumeGrid grid = make_grid(48, 32, 32, 1.0);
  Contact c;
  c.index = make_solid_index(grid, make_mask(grid, [](int i, int j, int k) {
    const V3 p(i, j, k);
    return body_sdf(p) < 0 || limb_sdf(p) < 0;
  }));
  std::vector<int32_t> body_seeds, limb_seeds;
  for (int32_t s = 0; s < c.index.size(); ++s) {
    const V3 p = centre(c.index, s);
    if ((p - kBody).norm() <= kSeedR) body_seeds.push_back(s);
    if (limb_sdf(p) <= 0) limb_seeds.push_back(s);
    c.truth.push_back(body_sdf(p) < limb_sdf(p) ? 0 : 1);
  }
  c.distances.resize(2);
  fast_marching(c.index, 1.0, body_seeds, c.distances[0]);
  fast_marching(c.index, 1.0, limb_seeds, c.distances[1]);
  return c;
}

int64_t wrong(const Contact& c, const std::vector<int32_t>& bone) {
  int64_t n = 0;
  for (size_t s = 0; s < bone.size(); ++s) n += bone[s] != c.truth[s];
  return n;
}

TEST(MoveCutsToNecks, BodyRimGoesBackToTheBody) {
  const Contact c = make_contact();
  std::vector<int32_t> bone = assign_bones(c.distances).bone;
  const int64_t before = wrong(c, bone);
  const NeckCounts counts = move_cuts_to_necks(c.index, bone, {{0, 3}, {3, 0}}, 3);
  const int64_t after = wrong(c, bone);
  std::printf("wrong voxels: %lld before, %lld after (%lld moved, band %lld)\n", (long long)before,
              (long long)after, (long long)counts.changed, (long long)counts.band);
  EXPECT_GT(before, 60);            // the limb took a rim of the body
  EXPECT_LT(after, before / 4);     // the neck decides
  EXPECT_GT(counts.far_pairs, 20);
  EXPECT_GE(counts.changed, before - after);
  for (size_t s = 0; s < bone.size(); ++s)  // far from the contact nothing moved
    if (std::abs(centre(c.index, int32_t(s)).x() - 26.5) > 9) {
      EXPECT_EQ(bone[s], c.truth[s]);
    }
}

// The mesher groups a Kuhn tetrahedron's corners through bones near each other, so a
// tetrahedron holding bones a, b, c with a far from c but b near both would let a
// triangle join a and c. The body's upper half is given a third bone, near both the body
// (1) and the limb (2), the body 3 from the limb: every change that would make such a
// tetrahedron is undone, so none is left that was not there before.
std::set<std::array<int, 4>> chained_tetrahedra(const SolidIndex& index, const std::vector<int32_t>& bone,
                                                const std::vector<std::vector<int>>& graph) {
  static constexpr int kKuhn[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  auto far = [&](int a, int b) { return a >= 0 && b >= 0 && graph[size_t(a)][size_t(b)] >= 3; };
  std::set<std::array<int, 4>> out;
  const Eigen::Vector3i dims = index.grid.dims;
  for (int k = 0; k + 1 < dims.z(); ++k)
    for (int j = 0; j + 1 < dims.y(); ++j)
      for (int i = 0; i + 1 < dims.x(); ++i) {
        int at[8];
        for (int c = 0; c < 8; ++c) {
          const int32_t u = index.find(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
          at[c] = u >= 0 ? bone[size_t(u)] : -1;
        }
        for (int t = 0; t < 6; ++t)
          for (int a = 0; a < 4; ++a)
            for (int c = 0; c < 4; ++c)
              for (int b = 0; b < 4; ++b)
                if (far(at[kKuhn[t][a]], at[kKuhn[t][c]]) && at[kKuhn[t][b]] >= 0 &&
                    !far(at[kKuhn[t][a]], at[kKuhn[t][b]]) && !far(at[kKuhn[t][b]], at[kKuhn[t][c]]))
                  out.insert({i, j, k, t});
      }
  return out;
}

TEST(MoveCutsToNecks, NoNewTetrahedronChainsFarBones) {
  const Contact c = make_contact();
  std::vector<int32_t> bone = assign_bones(c.distances).bone;
  for (int32_t s = 0; s < c.index.size(); ++s)
    if (bone[size_t(s)] == 0 && centre(c.index, s).y() > 16) bone[size_t(s)] = 2;
  const std::vector<std::vector<int>> graph = {{0, 3, 1}, {3, 0, 2}, {1, 2, 0}};
  const auto before = chained_tetrahedra(c.index, bone, graph);
  const NeckCounts counts = move_cuts_to_necks(c.index, bone, graph, 3);
  const auto after = chained_tetrahedra(c.index, bone, graph);
  std::printf("%lld moved, %lld undone; chained tetrahedra %zu before, %zu after\n", (long long)counts.changed,
              (long long)counts.reverted, before.size(), after.size());
  EXPECT_GT(counts.changed, 20);
  EXPECT_GT(counts.reverted, 0);
  for (const auto& t : after) EXPECT_TRUE(before.count(t)) << "new chain at cube " << t[0] << " " << t[1] << " " << t[2];
}

TEST(MoveCutsToNecks, NearbyBonesAndBandZeroAreLeftAlone) {
  const Contact c = make_contact();
  const std::vector<int32_t> assigned = assign_bones(c.distances).bone;
  std::vector<int32_t> bone = assigned;
  EXPECT_EQ(move_cuts_to_necks(c.index, bone, {{0, 1}, {1, 0}}, 3).changed, 0);  // sharing a node
  EXPECT_EQ(bone, assigned);
  NeckOptions off;
  off.band_voxels = 0;
  EXPECT_EQ(move_cuts_to_necks(c.index, bone, {{0, 3}, {3, 0}}, 3, off).changed, 0);
  EXPECT_EQ(bone, assigned);
  std::vector<int32_t> short_bones(3, 0);
  EXPECT_THROW(move_cuts_to_necks(c.index, short_bones, {{0, 3}, {3, 0}}, 3), std::invalid_argument);
  std::vector<int32_t> bad = assigned;
  bad[0] = 5;
  EXPECT_THROW(move_cuts_to_necks(c.index, bad, {{0, 3}, {3, 0}}, 3), std::invalid_argument);
}

}  // namespace
