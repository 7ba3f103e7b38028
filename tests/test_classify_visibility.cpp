// The cleanup functions on analytic volumes: ground layers, five-direction
// visibility against a brute-force ray march, spurious inner surfaces and a cavity
// open only at the bottom get filled, a cup open at the top does not, the bottom
// cap sits at the cut height and the surface is closed, misaligned grids are
// rejected, and the result does not depend on the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>

#include "skelseg/cleanup/classify_visibility.h"
#include "skelseg/cleanup/clean_volume.h"
#include "skelseg/cleanup/close_bottom.h"
#include "skelseg/cleanup/model_aligned_grid.h"
#include "skelseg/cleanup/remove_ground.h"
#include "skelseg/core/error.h"
#include "skelseg/synth/synth_random.h"
#include "support/solid_checks.h"

using namespace skelseg;

namespace {

constexpr double kVoxel = 0.002;

// A grid aligned with the model frame (= world here) whose bottom is at bottom_y.
VolumeGrid aligned_grid(int n, double bottom_y, const Eigen::Isometry3d& model_to_world = Eigen::Isometry3d::Identity()) {
  VolumeGrid g;
  g.voxel_size = kVoxel;
  g.dims = Eigen::Vector3i(n, n, n);
  g.grid_to_world = model_to_world * Eigen::Translation3d(-0.5 * n * kVoxel, bottom_y, -0.5 * n * kVoxel);
  return g;
}

Eigen::Vector3d centre_model(const VolumeGrid& g, int i, int j, int k, const Eigen::Isometry3d& world_to_model) {
  return world_to_model * g.voxel_center_world(i, j, k);
}

// What a fusion would give for a signed distance field (positive outside, model
// frame): observed wherever sdf >= -truncation, tsdf clamped; the deep inside unobserved.
TsdfVolume fake_fusion(const VolumeGrid& g, const std::function<double(const Eigen::Vector3d&)>& sdf,
                       const Eigen::Isometry3d& world_to_model = Eigen::Isometry3d::Identity()) {
  TsdfVolume v;
  const float trunc = static_cast<float>(4 * kVoxel);
  v.allocate(g, trunc);
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const double d = sdf(centre_model(g, i, j, k, world_to_model));
        const size_t idx = g.index(i, j, k);
        if (d >= -trunc) {
          v.tsdf[idx] = static_cast<float>(std::min<double>(d, trunc));
          v.weight[idx] = 10;
        }
      }
  return v;
}

double box_sdf(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// Brute force: is voxel (i,j,k) reached by a ray along one of the five directions?
bool reached(const std::vector<uint8_t>& occupied, const VolumeGrid& g, int i, int j, int k) {
  const int dirs[5][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}, {0, 1, 0}};  // towards the entry face
  for (const auto& d : dirs) {
    bool blocked = false;
    for (int a = i, b = j, c = k; a >= 0 && b >= 0 && c >= 0 && a < g.dims.x() && b < g.dims.y() && c < g.dims.z();
         a += d[0], b += d[1], c += d[2]) {
      if (occupied[g.index(a, b, c)]) {
        blocked = true;
        break;
      }
    }
    if (!blocked) return true;
  }
  return false;
}

}  // namespace

TEST(RemoveGround, LayersAtOrBelowTheCut) {
  for (double bottom : {-0.0201, -0.02, -0.0013, 0.0, 0.001, 0.05, -0.5}) {
    for (double margin : {0.0, 1.0, 2.5}) {
      const VolumeGrid g = aligned_grid(16, bottom);
      TsdfVolume v;
      v.allocate(g, 0.008f);
      RemoveGroundOptions o;
      o.margin_voxels = margin;
      const GroundRemoval r = remove_ground(v, Eigen::Isometry3d::Identity(), o);
      EXPECT_DOUBLE_EQ(r.cut_height, margin * kVoxel);
      int expected = 0;
      for (int j = 0; j < 16; ++j) expected += (bottom + (j + 0.5) * kVoxel <= r.cut_height + 1e-12) ? 1 : 0;
      EXPECT_EQ(r.ground_layers, expected) << "bottom " << bottom << " margin " << margin;
      EXPECT_EQ(r.removed, size_t(expected) * 16 * 16);
      EXPECT_EQ(r.removed_occupied, 0u);
    }
  }
  const VolumeGrid g = aligned_grid(8, -0.01);
  TsdfVolume v;
  v.allocate(g, 0.008f);
  RemoveGroundOptions bad;
  bad.margin_voxels = -1;
  EXPECT_THROW(remove_ground(v, Eigen::Isometry3d::Identity(), bad), InputError);
}

TEST(ModelAlignedGrid, RejectsATiltedGridAcceptsAYawedOne) {
  const Eigen::Isometry3d model_to_world(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  // Aligned, with grid x/z turned about up: fine, the bottom height is recovered.
  VolumeGrid yawed = aligned_grid(8, -0.013, model_to_world * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(model_aligned_grid(yawed, model_to_world.inverse()).bottom_y, -0.013, 1e-12);
  // A grid in world axes of a tilted world: rejected, naming grid_to_world.
  VolumeGrid world_axes = aligned_grid(8, -0.013);
  try {
    model_aligned_grid(world_axes, model_to_world.inverse());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "grid_to_world");
  }
  // Upside down is not aligned either.
  VolumeGrid flipped = aligned_grid(8, 0.0, Eigen::Isometry3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())));
  EXPECT_THROW(model_aligned_grid(flipped, Eigen::Isometry3d::Identity()), InputError);
}

TEST(ClassifyVisibility, MatchesBruteForceRayMarch) {
  VolumeGrid g;
  g.voxel_size = kVoxel;
  g.dims = Eigen::Vector3i(19, 23, 17);
  for (int trial = 0; trial < 4; ++trial) {
    TsdfVolume v;
    v.allocate(g, 0.008f);
    SynthRng rng(stream_key(77, {uint64_t(trial)}));
    const double p_occupied = 0.03 + 0.05 * trial;
    for (size_t idx = 0; idx < g.count(); ++idx) {
      const double u = rng.uniform();
      if (u < p_occupied) {
        v.tsdf[idx] = -0.001f;
        v.weight[idx] = 3;
      } else if (u < 0.5) {
        v.tsdf[idx] = 0.002f;
        v.weight[idx] = 2;
      } else if (u < 0.55) {
        v.tsdf[idx] = -0.004f;  // negative but never observed: not occupied
      }
    }
    const int ground = trial;  // 0..3 ground layers: transparent, exterior
    std::vector<uint8_t> occupied(g.count(), 0);
    for (int k = 0; k < g.dims.z(); ++k)
      for (int j = ground; j < g.dims.y(); ++j)
        for (int i = 0; i < g.dims.x(); ++i) {
          const size_t idx = g.index(i, j, k);
          occupied[idx] = v.weight[idx] > 0 && v.tsdf[idx] < 0;
        }
    const auto solid = classify_visibility(v, ground);
    ASSERT_EQ(solid.size(), g.count());
    size_t mismatches = 0, n_solid = 0;
    for (int k = 0; k < g.dims.z(); ++k)
      for (int j = 0; j < g.dims.y(); ++j)
        for (int i = 0; i < g.dims.x(); ++i) {
          const bool expect_solid = j >= ground && !reached(occupied, g, i, j, k);
          mismatches += (solid[g.index(i, j, k)] != 0) != expect_solid ? 1 : 0;
          n_solid += expect_solid ? 1 : 0;
        }
    EXPECT_EQ(mismatches, 0u) << "trial " << trial;
    EXPECT_GT(n_solid, 0u);
  }
}

TEST(CleanVolume, SpuriousInnerSurfaceIsFilled) {
  // A ball floating above the ground whose inside holds a spurious observed shell
  // (free space around an inner ball): the free side must become solid.
  const VolumeGrid g = aligned_grid(48, -0.01);
  const Eigen::Vector3d c(0, 0.05, 0);
  const double R = 0.035, r = 0.012;
  auto outer = [&](const Eigen::Vector3d& p) { return (p - c).norm() - R; };
  TsdfVolume v = fake_fusion(g, outer);
  size_t spurious_free = 0;
  for (size_t idx = 0; idx < g.count(); ++idx) {
    const int i = idx % 48, j = (idx / 48) % 48, k = idx / (48 * 48);
    const double d_inner = (centre_model(g, i, j, k, Eigen::Isometry3d::Identity()) - c).norm() - r;
    if (v.weight[idx] == 0 && d_inner > -v.truncation && d_inner < 0.008) {  // the inner surface, observed
      v.tsdf[idx] = static_cast<float>(std::min<double>(d_inner, v.truncation));
      v.weight[idx] = 2;
      spurious_free += d_inner >= 0 ? 1 : 0;
    }
  }
  ASSERT_GT(spurious_free, 500u);
  const CleanVolume cv = clean_volume(v, Eigen::Isometry3d::Identity());
  size_t wrong = 0, inside = 0;
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i) {
        const bool in = outer(centre_model(g, i, j, k, Eigen::Isometry3d::Identity())) < 0;
        inside += in;
        wrong += (cv.solid[g.index(i, j, k)] != 0) != in;
      }
  EXPECT_EQ(wrong, 0u);  // a ball is reached along some axis from everywhere outside it
  EXPECT_EQ(cv.counts.solid, inside);
  EXPECT_EQ(cv.counts.interior_artifacts_removed, spurious_free);
  EXPECT_EQ(cv.counts.filled, cv.counts.interior_artifacts_removed + cv.counts.filled_unobserved);
  EXPECT_GT(cv.counts.filled_unobserved, 0u);
  EXPECT_EQ(cv.counts.bottom_cap, 0u);  // it floats
  EXPECT_EQ(skelseg::testing::count_components(cv.solid, g.dims, 1), 1u);
  EXPECT_EQ(skelseg::testing::count_components(cv.solid, g.dims, 0), 1u);
  for (size_t idx = 0; idx < g.count(); ++idx) {
    ASSERT_EQ(cv.sdf[idx] < 0, cv.solid[idx] == 1);
    ASSERT_LE(std::abs(cv.sdf[idx]), cv.truncation);
  }
  const auto s = skelseg::testing::check_closed_surface(cv.sdf, g.dims, g.voxel_size);
  EXPECT_EQ(s.components, 1u);  // the inner spurious surface is gone
  EXPECT_EQ(s.unmatched_directed_edges, 0u);
  EXPECT_NEAR(s.volume, 4.0 / 3.0 * M_PI * R * R * R, 0.03 * 4.0 / 3.0 * M_PI * R * R * R);
}

TEST(CleanVolume, CavityOpenOnlyAtTheBottomIsFilledOpenAtTheTopIsNot) {
  // A hollow box with 4-voxel walls standing on the ground (the fused floor merges
  // with it: the sdf continues below the ground), open at the bottom or at the top.
  const VolumeGrid g = aligned_grid(40, -0.01);
  const Eigen::Vector3d lo(-0.02, -0.02, -0.02), hi(0.02, 0.04, 0.02);
  const Eigen::Vector3d wall = Eigen::Vector3d::Constant(0.008);
  const Eigen::Isometry3d w2m = Eigen::Isometry3d::Identity();
  for (bool open_top : {false, true}) {
    const Eigen::Vector3d cav_lo = lo + wall - Eigen::Vector3d(0, open_top ? 0 : 0.05, 0);
    const Eigen::Vector3d cav_hi = hi - wall + Eigen::Vector3d(0, open_top ? 0.05 : 0, 0);
    auto shell = [&](const Eigen::Vector3d& p) { return std::max(box_sdf(p, lo, hi), -box_sdf(p, cav_lo, cav_hi)); };
    const TsdfVolume v = fake_fusion(g, shell);
    const CleanVolume cv = clean_volume(v, w2m);
    size_t wrong = 0;
    for (int k = 0; k < 40; ++k)
      for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 40; ++i) {
          const Eigen::Vector3d p = centre_model(g, i, j, k, w2m);
          const bool expect = p.y() > cv.cut_height && (open_top ? shell(p) < 0 : box_sdf(p, lo, hi) < 0);
          wrong += (cv.solid[g.index(i, j, k)] != 0) != expect;
        }
    EXPECT_EQ(wrong, 0u) << (open_top ? "open top" : "open bottom");
    if (!open_top) {
      EXPECT_GT(cv.counts.interior_artifacts_removed, 1000u);  // the cavity, observed free
    }
    EXPECT_EQ(skelseg::testing::count_components(cv.solid, g.dims, 1), 1u);
    EXPECT_EQ(skelseg::testing::count_components(cv.solid, g.dims, 0), 1u);
    const auto s = skelseg::testing::check_closed_surface(cv.sdf, g.dims, g.voxel_size);
    EXPECT_EQ(s.unmatched_directed_edges, 0u);
    EXPECT_EQ(s.non_manifold_edges, 0u);
    EXPECT_EQ(s.components, 1u);
    // The bottom cap is at the cut height (grid-local y = cut - bottom_y).
    EXPECT_NEAR(s.min_y, cv.cut_height + 0.01, 1e-6);
  }
}

TEST(CloseBottom, CapSitsAtTheCutAndTheFieldAgreesWithTheLabels) {
  // A box merging with the floor slab (the raw field is negative all the way down).
  const VolumeGrid g = aligned_grid(32, -0.0137);
  const Eigen::Vector3d lo(-0.015, -0.03, -0.012), hi(0.015, 0.02, 0.012);
  auto box_and_floor = [&](const Eigen::Vector3d& p) { return std::min(box_sdf(p, lo, hi), p.y()); };
  const TsdfVolume v = fake_fusion(g, box_and_floor);
  for (double margin : {0.0, 1.0, 1.5}) {
    CleanVolumeOptions o;
    o.ground_margin_voxels = margin;
    const CleanVolume cv = clean_volume(v, Eigen::Isometry3d::Identity(), o);
    EXPECT_GT(cv.counts.ground_removed_occupied, 0u);
    EXPECT_GT(cv.counts.bottom_cap, 0u);
    const ModelAlignedGrid a = model_aligned_grid(g, Eigen::Isometry3d::Identity());
    size_t cap = 0;
    for (int k = 0; k < 32; ++k)
      for (int i = 0; i < 32; ++i) {
        const int j = cv.ground_layers;
        if (!cv.solid[g.index(i, j, k)]) continue;
        ++cap;
        ASSERT_FALSE(cv.solid[g.index(i, j - 1, k)]);
        // Where the raw field is at least a voxel deep (away from the box's walls), linear
        // interpolation between the two centres crosses 0 at h.
        const size_t raw = g.index(i, j, k);
        if (v.weight[raw] > 0 && v.tsdf[raw] > -kVoxel) continue;
        const double s1 = cv.sdf[g.index(i, j, k)], s0 = cv.sdf[g.index(i, j - 1, k)];
        const double y = a.layer_y(j - 1) + s0 / (s0 - s1) * kVoxel;
        EXPECT_NEAR(y, cv.cut_height, 1e-6);
      }
    EXPECT_EQ(cap, cv.counts.bottom_cap);
    const auto s = skelseg::testing::check_closed_surface(cv.sdf, g.dims, g.voxel_size);
    EXPECT_EQ(s.unmatched_directed_edges, 0u);
    EXPECT_EQ(s.components, 1u);
    const double expected_volume = (hi - lo).x() * (hi.y() - cv.cut_height) * (hi - lo).z();
    EXPECT_NEAR(s.volume, expected_volume, 0.04 * expected_volume) << "margin " << margin;
  }
}

TEST(CleanVolume, SameResultAnyThreadCountOrGrain) {
  const VolumeGrid g = aligned_grid(40, -0.01);
  auto blob = [](const Eigen::Vector3d& p) {
    return std::min((p - Eigen::Vector3d(0.01, 0.02, 0)).norm() - 0.02, (p - Eigen::Vector3d(-0.015, 0.03, 0.01)).norm() - 0.015);
  };
  const TsdfVolume v = fake_fusion(g, blob);
  const CleanVolume a = clean_volume(v, Eigen::Isometry3d::Identity());
  CleanVolumeOptions fine;
  fine.grain = 1;
  const CleanVolume b = clean_volume(v, Eigen::Isometry3d::Identity(), fine);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const CleanVolume c = clean_volume(v, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(a.sdf == b.sdf && a.sdf == c.sdf);
  EXPECT_TRUE(a.solid == b.solid && a.solid == c.solid);
  EXPECT_EQ(a.counts.solid, c.counts.solid);
}

TEST(CleanVolume, BadOptionsAreInputErrors) {
  const VolumeGrid g = aligned_grid(8, -0.01);
  TsdfVolume v;
  v.allocate(g, 0.008f);
  auto field_of = [&](CleanVolumeOptions o) {
    try {
      clean_volume(v, Eigen::Isometry3d::Identity(), o);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  CleanVolumeOptions o;
  o.ground_margin_voxels = std::nan("");
  EXPECT_EQ(field_of(o), "ground_margin_voxels");
  o = {};
  o.surface_epsilon_voxels = 0;
  EXPECT_EQ(field_of(o), "surface_epsilon_voxels");
  o = {};
  o.grain = -2;
  EXPECT_EQ(field_of(o), "grain");
  EXPECT_EQ(field_of({}), "no error");
}
