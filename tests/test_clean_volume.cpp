// clean_volume on fused synthetic scans, against the generator's truth: the solid
// matches the toy (inside solid, outside not, nothing below the ground), spurious
// inner surfaces injected into the depth (SynthOptions::internal_artifacts) are in
// the raw TSDF and gone after cleaning (one solid, one exterior, one closed
// surface including the bottom cap), in a tilted world too, with sane counts.
#include "skelseg/cleanup/clean_volume.h"

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>

#include "skelseg/cleanup/model_aligned_grid.h"
#include "skelseg/fusion/fuse_tsdf.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "support/solid_checks.h"
#include "support/testing.h"

using namespace skelseg;

namespace {

struct Fused {
  Truth truth;
  TsdfVolume volume;
  std::vector<double> distance;  // truth distance_to_surface per voxel centre (m)
  std::vector<double> height;    // model-frame y per voxel centre (m)
};

Fused fuse_synthetic(const std::string& toy, uint64_t seed, double tilt_deg, int artifacts) {
  skelseg::testing::ScratchDir dir("clean-volume-" + toy + std::to_string(seed) + "-" + std::to_string(artifacts));
  SynthOptions o;
  o.toy = toy;
  o.seed = seed;
  o.tilt_deg = tilt_deg;
  o.internal_artifacts = artifacts;
  o.cameras = 24;
  o.rings = 2;
  o.width = 320;
  o.height = 240;
  const SynthResult r = synth_scan(o, dir.path());
  Fused f;
  f.truth = read_truth(r.truth);
  VolumeGrid grid;  // the aligned grid fusion will use: a 0.25 m cube, bottom 2 cm under the ground
  grid.voxel_size = 0.25 / 128;
  grid.dims = Eigen::Vector3i(128, 128, 128);
  grid.grid_to_world = f.truth.world_to_model.inverse() * Eigen::Translation3d(-0.125, -0.02, -0.125);
  f.volume = fuse_tsdf(read_scan(r.scan_dir), grid, FuseOptions{});
  f.distance.resize(grid.count());
  f.height.resize(grid.count());
  tbb::parallel_for(tbb::blocked_range<int>(0, 128), [&](const tbb::blocked_range<int>& ks) {
    for (int k = ks.begin(); k < ks.end(); ++k)
      for (int j = 0; j < 128; ++j)
        for (int i = 0; i < 128; ++i) {
          const Eigen::Vector3d w = grid.voxel_center_world(i, j, k);
          f.distance[grid.index(i, j, k)] = f.truth.distance_to_surface(w);
          f.height[grid.index(i, j, k)] = (f.truth.world_to_model * w).y();
        }
  });
  return f;
}

// Observed-free voxels deep inside the toy (beyond the truncation band of the real
// surface plus two voxels), and adjacent pairs there whose observed signs differ:
// an inner zero level set.
struct InnerArtifacts {
  size_t deep_free = 0, deep_crossings = 0;
};

InnerArtifacts inner_artifacts(const Fused& f) {
  const VolumeGrid& g = f.volume.grid;
  const double deep = -(f.volume.truncation + 2 * g.voxel_size);
  InnerArtifacts a;
  for (int k = 0; k < 128; ++k)
    for (int j = 0; j < 128; ++j)
      for (int i = 0; i + 1 < 128; ++i) {
        const size_t v = g.index(i, j, k), w = v + 1;
        if (f.distance[v] >= deep) continue;
        const bool ov = f.volume.weight[v] > 0;
        a.deep_free += ov && f.volume.tsdf[v] >= 0;
        a.deep_crossings += f.distance[w] < deep && ov && f.volume.weight[w] > 0 &&
                            ((f.volume.tsdf[v] < 0) != (f.volume.tsdf[w] < 0));
      }
  return a;
}

void expect_clean_solid(const Fused& f, const CleanVolume& cv) {
  const VolumeGrid& g = cv.grid;
  const double vs = g.voxel_size;
  size_t inside = 0, inside_solid = 0, outside = 0, outside_solid = 0, band = 0, band_solid = 0,
         below_ground_solid = 0;
  for (size_t v = 0; v < g.count(); ++v) {
    const double d = f.distance[v];
    const bool s = cv.solid[v];
    if (f.height[v] <= 0) below_ground_solid += s;
    if (d < -1.5 * vs && f.height[v] > cv.cut_height + 1.5 * vs) {
      ++inside;
      inside_solid += s;
      if (!s && std::getenv("SKELSEG_DEBUG_CLEAN")) {
        std::printf("miss h=%.1fmm d=%.1fmm w=%.0f t=%.1fmm\n", f.height[v] * 1e3, d * 1e3, f.volume.weight[v], f.volume.tsdf[v] * 1e3);
      }
    }
    if (d > 1.5 * vs) {
      ++outside;
      outside_solid += s;
      if (d < 10 * vs) {
        ++band;
        band_solid += s;
      }
    }
    ASSERT_EQ(cv.sdf[v] < 0, s);
    ASSERT_LE(std::abs(cv.sdf[v]), cv.truncation);
  }
  std::printf("inside %zu (%.4f solid), outside %zu (%.5f not solid), near band %zu (%.4f not solid)\n", inside,
              double(inside_solid) / inside, outside, 1 - double(outside_solid) / outside, band,
              1 - double(band_solid) / band);
  // 98.5%, not 99.5%: the misses (about 1%) are never-observed voxels where two parts
  // touch (legs, arms on the belly, 43-75 mm up): the crevice leading to the contact
  // is never seen, so its voxels have weight 0, are transparent to the rays, and a
  // horizontal ray runs through the crevice into the parts' unobserved inside.
  // SKELSEG_DEBUG_CLEAN=1 prints them.
  EXPECT_GE(double(inside_solid), 0.985 * inside);
  EXPECT_LE(double(outside_solid), 0.005 * outside);
  EXPECT_LE(double(band_solid), 0.02 * band);  // within 20 mm of the toy: concavities, fusion blur
  EXPECT_EQ(below_ground_solid, 0u);

  // One solid, one exterior, one closed surface, its bottom cap at the cut.
  EXPECT_EQ(skelseg::testing::count_components(cv.solid, g.dims, 1), 1u);
  EXPECT_EQ(skelseg::testing::count_components(cv.solid, g.dims, 0), 1u);
  const skelseg::testing::SurfaceReport s = skelseg::testing::check_closed_surface(cv.sdf, g.dims, vs);
  const double bottom_y = model_aligned_grid(g, f.truth.world_to_model).bottom_y;
  std::printf("surface: %zu triangles, %zu components, volume %.1f cm^3 (solid %zu voxels = %.1f cm^3), "
              "lowest vertex %.2f mm above the ground; counts: ground %zu (%zu occupied), artifacts removed "
              "%zu, filled %zu (unobserved %zu), cap %zu\n",
              s.triangles, s.components, s.volume * 1e6, cv.counts.solid, cv.counts.solid * vs * vs * vs * 1e6,
              (s.min_y + bottom_y) * 1e3, cv.counts.ground_removed, cv.counts.ground_removed_occupied,
              cv.counts.interior_artifacts_removed, cv.counts.filled, cv.counts.filled_unobserved,
              cv.counts.bottom_cap);
  EXPECT_GT(s.triangles, 10000u);
  EXPECT_EQ(s.unmatched_directed_edges, 0u);
  EXPECT_EQ(s.non_manifold_edges, 0u);
  EXPECT_EQ(s.components, 1u);
  EXPECT_NEAR(s.min_y + bottom_y, cv.cut_height, 1e-6);  // the cap is at the cut ...
  EXPECT_GT(cv.counts.bottom_cap, 50u);                   // ... and there is one
  EXPECT_NEAR(s.volume, cv.counts.solid * vs * vs * vs, 0.1 * cv.counts.solid * vs * vs * vs);

  // Counts: the paper's toys have 52k-265k valid voxels at 128^3.
  EXPECT_GT(cv.counts.solid, 30000u);
  EXPECT_LT(cv.counts.solid, 400000u);
  EXPECT_EQ(cv.counts.ground_removed, size_t(cv.ground_layers) * 128 * 128);
  EXPECT_EQ(cv.counts.filled, cv.counts.interior_artifacts_removed + cv.counts.filled_unobserved);
  EXPECT_LE(cv.counts.filled, cv.counts.solid);
}

}  // namespace

TEST(CleanVolume, HumanoidWithInnerArtifacts) {
  const Fused f = fuse_synthetic("humanoid", 3, 20.0, 3);
  const InnerArtifacts raw = inner_artifacts(f);
  std::printf("raw: %zu observed-free voxels deep inside, %zu inner sign changes\n", raw.deep_free,
              raw.deep_crossings);
  EXPECT_GT(raw.deep_free, 1500u);  // the fused TSDF has spurious inner surfaces
  EXPECT_GT(raw.deep_crossings, 50u);
  const CleanVolume cv = clean_volume(f.volume, f.truth.world_to_model);
  EXPECT_GE(cv.counts.interior_artifacts_removed, raw.deep_free);
  expect_clean_solid(f, cv);
}

TEST(CleanVolume, QuadrupedInThirtyDegreeTiltedWorldWithInnerArtifacts) {
  const Fused f = fuse_synthetic("quadruped", 5, 30.0, 2);
  const InnerArtifacts raw = inner_artifacts(f);
  std::printf("raw: %zu observed-free voxels deep inside, %zu inner sign changes\n", raw.deep_free,
              raw.deep_crossings);
  EXPECT_GT(raw.deep_free, 800u);
  EXPECT_GT(raw.deep_crossings, 50u);
  expect_clean_solid(f, clean_volume(f.volume, f.truth.world_to_model));
}

TEST(CleanVolume, HumanoidWithoutArtifactsHasNoneToRemove) {
  // The control: without injected artefacts nothing deep inside is observed free,
  // so the artefact checks above can fail.
  const Fused f = fuse_synthetic("humanoid", 3, 30.0, 0);
  const InnerArtifacts raw = inner_artifacts(f);
  EXPECT_LT(raw.deep_free, 300u);  // fusion's own few (silhouette rays), far below the injected ones
  const CleanVolume cv = clean_volume(f.volume, f.truth.world_to_model);
  expect_clean_solid(f, cv);
}
