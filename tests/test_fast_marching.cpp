// Fast marching against analytic distances: a plane front along a bar (exact), a point
// source in a box (Euclidean; first order overestimates oblique directions, bounded
// here, and far better than the 6-neighbour city block a Dijkstra search gives), an L
// corridor (the geodesic bends around the inner corner), a U whose arms nearly touch
// (the far tip is far), unreachable parts, thread-count independence, and agreement
// with a plain textbook implementation (exact order, decrease-key) on irregular solids, to
// the untidy queue's hundredth of a voxel.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <set>

#include "distance_solids.h"
#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/fast_marching.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(SolidIndex, ListsSolidVoxelsInDenseOrderWithNeighbours) {
  const VolumeGrid g = make_grid(5, 4, 3, 0.01);
  const auto mask = make_mask(g, [](int i, int j, int k) { return (i + 2 * j + 3 * k) % 4 != 0; });
  const SolidIndex idx = make_solid_index(g, mask);
  int64_t count = 0;
  for (auto m : mask) count += m;
  ASSERT_EQ(idx.size(), count);
  for (int32_t s = 1; s < idx.size(); ++s) EXPECT_LT(idx.dense[s - 1], idx.dense[s]);
  const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int32_t s = 0; s < idx.size(); ++s) {
    const Eigen::Vector3i v = idx.voxel(s);
    EXPECT_EQ(idx.find(v.x(), v.y(), v.z()), s);
    for (int d = 0; d < 6; ++d) {
      const int32_t expected = idx.find(v.x() + off[d][0], v.y() + off[d][1], v.z() + off[d][2]);
      EXPECT_EQ(idx.neighbours[s][d], expected);
      if (expected >= 0) {
        EXPECT_EQ(idx.neighbours[expected][d ^ 1], s);
      }
    }
  }
  EXPECT_THROW(make_solid_index(g, std::vector<uint8_t>(10, 1)), std::invalid_argument);
}

// A sparse set away from the grid's walls (its bounding box smaller than the grid, voxels
// on that box's faces) built from a mask and from its dense indices: the same index, with
// every neighbour as a brute-force search finds it.
TEST(SolidIndex, FromDenseIndicesMatchesTheMaskAndABruteForceSearch) {
  const VolumeGrid g = make_grid(12, 9, 7, 0.01);
  std::mt19937 random(5);
  std::vector<uint8_t> mask(g.count(), 0);
  std::vector<int64_t> dense;
  for (int k = 2; k <= 5; ++k)
    for (int j = 3; j <= 7; ++j)
      for (int i = 1; i <= 9; ++i)
        if (random() % 3 != 0) mask[g.index(i, j, k)] = 1;
  for (size_t d = 0; d < mask.size(); ++d)
    if (mask[d]) dense.push_back(int64_t(d));
  const SolidIndex from_mask = make_solid_index(g, mask);
  const SolidIndex from_ids = make_solid_index(g, dense);
  ASSERT_EQ(from_ids.dense, dense);
  ASSERT_EQ(from_mask.dense, dense);
  const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int32_t s = 0; s < from_ids.size(); ++s) {
    const Eigen::Vector3i v = from_ids.voxel(s);
    for (int d = 0; d < 6; ++d) {
      const Eigen::Vector3i w(v.x() + off[d][0], v.y() + off[d][1], v.z() + off[d][2]);
      int32_t expected = -1;
      for (int32_t t = 0; t < from_ids.size(); ++t)
        if (from_ids.voxel(t) == w) expected = t;
      EXPECT_EQ(from_ids.neighbours[s][d], expected) << "voxel " << v.transpose() << " direction " << d;
      EXPECT_EQ(from_mask.neighbours[s][d], expected) << "voxel " << v.transpose() << " direction " << d;
    }
  }
  EXPECT_EQ(make_solid_index(g, std::vector<int64_t>{}).size(), 0);
  EXPECT_THROW(make_solid_index(g, std::vector<int64_t>{4, 4}), std::invalid_argument);
  EXPECT_THROW(make_solid_index(g, std::vector<int64_t>{5, 3}), std::invalid_argument);
  EXPECT_THROW(make_solid_index(g, std::vector<int64_t>{-1}), std::invalid_argument);
  EXPECT_THROW(make_solid_index(g, std::vector<int64_t>{int64_t(g.count())}), std::invalid_argument);
}

TEST(FastMarching, PlaneFrontAlongABarIsExact) {
  const double h = 0.004;
  const VolumeGrid g = make_grid(80, 5, 5, h);
  const SolidIndex idx = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
  std::vector<int32_t> seeds;
  for (int32_t s = 0; s < idx.size(); ++s)
    if (idx.voxel(s).x() == 0) seeds.push_back(s);
  std::vector<float> d;
  fast_marching(idx, h, seeds, d);
  for (int32_t s = 0; s < idx.size(); ++s)
    EXPECT_NEAR(d[s], idx.voxel(s).x() * h, 0.01 * h) << "voxel " << idx.voxel(s).transpose();
}

TEST(FastMarching, PointSourceInABoxIsCloseToEuclideanAndFarBetterThanCityBlock) {
  const int n = 41, c = 20;
  const double h = 0.002;
  const VolumeGrid g = make_grid(n, n, n, h);
  const SolidIndex idx = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
  std::vector<float> d;
  fast_marching(idx, h, {idx.find(c, c, c)}, d);
  double worst_near = 0, worst_far = 0;
  for (int32_t s = 0; s < idx.size(); ++s) {
    const Eigen::Vector3i v = idx.voxel(s) - Eigen::Vector3i::Constant(c);
    const double r = v.cast<double>().norm(), e = r * h;
    EXPECT_GE(d[s], e * (1 - 1e-5)) << "first order never underestimates a point source";
    if (r >= 5) worst_near = std::max(worst_near, d[s] / e - 1);
    if (r >= 10) worst_far = std::max(worst_far, d[s] / e - 1);
  }
  // First-order FMM from a single voxel overestimates oblique directions; the relative
  // error shrinks with distance (measured worst: 18% beyond 5 voxels, 12% beyond 10;
  // on the body diagonal 13% at 8.7, 6% at 26). Bone seeds are volumes, so real fronts
  // start broad, not from a point.
  EXPECT_LT(worst_near, 0.20);
  EXPECT_LT(worst_far, 0.125);
  // Along an axis the front is planar: exact.
  EXPECT_NEAR(d[idx.find(c + 15, c, c)], 15 * h, 1e-5);
  // At the body diagonal (15,15,15) the city block (Dijkstra on 6 neighbours) says 45
  // voxels for a true 25.98: FMM's error must be under half of that.
  const double truth = std::sqrt(3.0) * 15 * h, l1 = 45 * h;
  const double fmm = d[idx.find(c + 15, c + 15, c + 15)];
  EXPECT_LT(std::abs(fmm - truth), 0.5 * std::abs(l1 - truth));
  EXPECT_LT(std::abs(fmm - truth) / truth, 0.07);
}

TEST(FastMarching, LCorridorGoesAroundTheInnerCorner) {
  // 2D (one voxel thick): a horizontal arm y < 12 and a vertical arm x >= 48.
  const VolumeGrid g = make_grid(60, 60, 1, 0.002);
  const SolidIndex idx =
      make_solid_index(g, make_mask(g, [](int i, int j, int) { return j < 12 || i >= 48; }));
  const Eigen::Vector2d seed(2, 5), corner(47.5, 11.5);  // the obstacle's corner (cell faces)
  std::vector<float> d;
  fast_marching(idx, g.voxel_size, {idx.find(2, 5, 0)}, d);
  double worst_rel = 0;
  int behind = 0;
  for (int32_t s = 0; s < idx.size(); ++s) {
    const Eigen::Vector3i v = idx.voxel(s);
    if (v.y() < 20) continue;  // compare up the vertical arm, out of the seed's sight
    const Eigen::Vector2d p(v.x(), v.y());
    // Visible iff the segment seed->p passes below the corner at x = 47.5.
    const double y_at_corner = seed.y() + (p.y() - seed.y()) * (corner.x() - seed.x()) / (p.x() - seed.x());
    const double geodesic = y_at_corner <= corner.y() ? (p - seed).norm()
                                                      : (corner - seed).norm() + (p - corner).norm();
    behind += y_at_corner > corner.y();
    worst_rel = std::max(worst_rel, std::abs(d[s] / (geodesic * g.voxel_size) - 1));
  }
  EXPECT_GT(behind, 300);
  EXPECT_LT(worst_rel, 0.06);
}

TEST(FastMarching, UArmsThatNearlyTouchAreFarApartGeodesically) {
  // Arms x in [0,8) and [9,17), y < 50, joined by a base y < 8; a one-voxel gap at x = 8.
  const VolumeGrid g = make_grid(17, 50, 1, 0.002);
  const SolidIndex idx =
      make_solid_index(g, make_mask(g, [](int i, int j, int) { return i != 8 || j < 8; }));
  std::vector<float> d;
  fast_marching(idx, g.voxel_size, {idx.find(4, 48, 0)}, d);
  // Around the gap's bottom cell faces (7.5, 7.5) and (8.5, 7.5).
  const double around = 2 * std::hypot(3.5, 40.5) + 1.0;
  const double far_tip = d[idx.find(12, 48, 0)] / g.voxel_size;
  EXPECT_GT(far_tip, 0.98 * around);
  EXPECT_LT(far_tip, 1.08 * around);
  EXPECT_GT(far_tip, 9 * 8.0);  // vs 8 voxels straight across
}

TEST(FastMarching, UnreachablePartsAndMaxDistance) {
  const VolumeGrid g = make_grid(20, 3, 3, 0.01);
  const SolidIndex idx = make_solid_index(g, make_mask(g, [](int i, int, int) { return i != 10; }));
  std::vector<float> d;
  fast_marching(idx, 0.01, {idx.find(0, 1, 1)}, d);
  for (int32_t s = 0; s < idx.size(); ++s) {
    if (idx.voxel(s).x() > 10)
      EXPECT_EQ(d[s], kInf);
    else
      EXPECT_TRUE(std::isfinite(d[s]));
  }
  FastMarchingOptions o;
  o.max_distance = 0.045f;
  fast_marching(idx, 0.01, {idx.find(0, 1, 1)}, d, o);
  EXPECT_TRUE(std::isfinite(d[idx.find(4, 1, 1)]));
  EXPECT_EQ(d[idx.find(6, 1, 1)], kInf);
  fast_marching(idx, 0.01, {}, d);
  for (float x : d) EXPECT_EQ(x, kInf);
  EXPECT_THROW(fast_marching(idx, 0.01, {idx.size()}, d), std::invalid_argument);
}

// Textbook fast marching, kept simple as the reference for the optimised one: an ordered
// set as the priority queue with decrease-key, and each update re-reads the voxel's six
// neighbours' final distances through the neighbour table.
std::vector<float> reference_fast_marching(const SolidIndex& idx, float h,
                                           const std::vector<int32_t>& seeds, float max_distance = kInf) {
  const int32_t n = idx.size();
  std::vector<float> known(n, kInf), tentative(n, kInf);
  std::set<std::pair<float, int32_t>> front;
  for (int32_t s : seeds)
    if (tentative[s] > 0) {
      tentative[s] = 0;
      front.insert({0.0f, s});
    }
  auto at = [&](int32_t id) { return id < 0 ? kInf : known[id]; };
  while (!front.empty()) {
    const auto [dv, v] = *front.begin();
    front.erase(front.begin());
    if (dv > max_distance) break;
    known[v] = dv;
    for (int dir = 0; dir < 6; ++dir) {
      const int32_t u = idx.neighbours[v][dir];
      if (u < 0 || known[u] != kInf) continue;
      const auto& nu = idx.neighbours[u];
      float a = std::min(at(nu[0]), at(nu[1])), b = std::min(at(nu[2]), at(nu[3])),
            c = std::min(at(nu[4]), at(nu[5]));
      if (a > b) std::swap(a, b);
      if (b > c) std::swap(b, c);
      if (a > b) std::swap(a, b);
      float t = a + h;
      if (t > b) {
        t = 0.5f * (a + b + std::sqrt(2.0f * h * h - (a - b) * (a - b)));
        if (t > c) {
          const float sum = a + b + c, disc = sum * sum - 3.0f * (a * a + b * b + c * c - h * h);
          if (disc >= 0) t = (sum + std::sqrt(disc)) * (1.0f / 3.0f);
        }
      }
      if (t < tentative[u]) {
        if (tentative[u] != kInf) front.erase({tentative[u], u});
        tentative[u] = t;
        front.insert({t, u});
      }
    }
  }
  return known;
}

TEST(FastMarching, AgreesWithTheTextbookImplementationOnIrregularSolids) {
  // Random blobs with holes (obstacles the front must go around), several seed sets
  // (single voxels, scattered duplicates, a seed volume), with and without max_distance.
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 6; ++trial) {
    const int nx = 24 + trial * 3, ny = 20, nz = 16 + trial;
    const double h = 0.001 * (trial + 1);
    const VolumeGrid g = make_grid(nx, ny, nz, h);
    std::uniform_real_distribution<double> uni(0, 1);
    std::vector<Eigen::Vector4d> blobs, holes;
    for (int b = 0; b < 5; ++b) blobs.push_back(Eigen::Vector4d{uni(rng) * nx, uni(rng) * ny, uni(rng) * nz, 4 + 5 * uni(rng)});
    for (int b = 0; b < 6; ++b) holes.push_back(Eigen::Vector4d{uni(rng) * nx, uni(rng) * ny, uni(rng) * nz, 1 + 2 * uni(rng)});
    auto in = [](const std::vector<Eigen::Vector4d>& set, int i, int j, int k) {
      for (const auto& b : set)
        if (Eigen::Vector3d(i - b[0], j - b[1], k - b[2]).norm() < b[3]) return true;
      return false;
    };
    const SolidIndex idx = make_solid_index(g, make_mask(g, [&](int i, int j, int k) {
      return (in(blobs, i, j, k) || (j < 3 && k < 5)) && !in(holes, i, j, k);
    }));
    ASSERT_GT(idx.size(), 500);
    std::uniform_int_distribution<int32_t> pick(0, idx.size() - 1);
    std::vector<std::vector<int32_t>> seed_sets = {{pick(rng)}, {}, {}};
    for (int s = 0; s < 9; ++s) seed_sets[1].push_back(pick(rng));
    seed_sets[1].push_back(seed_sets[1][2]);
    const int32_t first = pick(rng);
    for (int32_t s = first; s < std::min(idx.size(), first + 200); s += 1 + s % 3) seed_sets[2].push_back(s);
    for (const auto& seeds : seed_sets)
      for (const float max_distance : {kInf, float(6 * h)}) {
        const std::vector<float> truth = reference_fast_marching(idx, float(h), seeds, max_distance);
        FastMarchingOptions o;
        o.max_distance = max_distance;
        std::vector<float> d;
        fast_marching(idx, h, seeds, d, o);
        ASSERT_EQ(d.size(), truth.size());
        int64_t reached = 0;
        // The untidy queue finalises by buckets 1/64 voxel wide: a hundredth of a voxel
        // bounds its error here (measured: 0.0016 voxel at most on the 266k-voxel toy),
        // and only a voxel within that of max_distance may fall on the other side of it.
        const double tolerance = 0.01 * h;
        for (int32_t s = 0; s < idx.size(); ++s) {
          reached += std::isfinite(truth[s]);
          if (std::isfinite(truth[s]) && std::isfinite(d[s])) {
            ASSERT_NEAR(d[s], truth[s], tolerance) << "trial " << trial << " voxel " << s;
          } else if (std::isfinite(truth[s]) || std::isfinite(d[s])) {
            const double finite = std::isfinite(truth[s]) ? truth[s] : d[s];
            ASSERT_NEAR(finite, max_distance, tolerance) << "trial " << trial << " voxel " << s;
          }
        }
        if (!seeds.empty()) {
          EXPECT_GT(reached, int64_t(seeds.size()));
        }
      }
  }
}

TEST(BoneDistances, IdenticalForOneAndTwoThreads) {
  const VolumeGrid g = make_grid(30, 24, 20, 0.002);
  const SolidIndex idx = make_solid_index(g, make_mask(g, [](int i, int j, int k) {
    return (i - 15) * (i - 15) + (j - 12) * (j - 12) + (k - 10) * (k - 10) < 120 || j < 4;
  }));
  std::vector<std::vector<int32_t>> seeds;
  for (int b = 0; b < 7; ++b) seeds.push_back({(b * 7919) % idx.size(), (b * 104729 + 13) % idx.size()});
  std::vector<std::vector<float>> one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = bone_distances(idx, seeds);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = bone_distances(idx, seeds);
  }
  ASSERT_EQ(one.size(), seeds.size());
  EXPECT_EQ(one, two);
  std::vector<float> single;
  fast_marching(idx, g.voxel_size, seeds[3], single);
  EXPECT_EQ(single, one[3]);
}

}  // namespace
