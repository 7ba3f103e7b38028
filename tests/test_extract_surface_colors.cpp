// extract_surface_colors keeps what meshing and the report need from the fused TSDF:
// on a whole synthetic scan (built-in pipeline, in process), the mesh's vertex colours
// sampled from the kept colours equal those sampled from the whole TSDF, bit for bit;
// the kept removed-voxel lists equal a dense recomputation from the TSDF; and the band
// is a small part of the volume (the point of the artifact).
#include <gtest/gtest.h>

#include "skelseg/cleanup/extract_surface_colors.h"
#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/mesh/sample_fused_colors.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "support/synth_pipeline.h"
#include "support/testing.h"

namespace {

using namespace skelseg;

TEST(ExtractSurfaceColors, MeshColoursEqualTheWholeTsdfs) {
  skelseg::testing::ScratchDir dir("surface-colors");
  SynthOptions o;
  o.toy = "quadruped";
  o.seed = 5;
  o.cameras = 24;
  o.rings = 2;
  const SynthResult s = synth_scan(o, dir / "scan");
  const auto run = skelseg::testing::run_builtin_pipeline(s);
  const TsdfVolume& tsdf = value_of<TsdfVolume>(*run.result.outputs.at("fuse"));
  const CleanVolume& clean = value_of<CleanVolume>(*run.result.outputs.at("clean"));
  const SurfaceColors& kept = value_of<SurfaceColors>(*run.result.outputs.at("colors"));
  const Mesh& mesh = value_of<Mesh>(*run.result.outputs.at("mesh"));
  const Eigen::Isometry3d w2m = value_of<ModelFrame>(*run.result.outputs.at("frame")).world_to_model;

  Mesh from_tsdf = mesh;
  sample_fused_colors(tsdf, w2m, from_tsdf);
  ASSERT_EQ(from_tsdf.colors.size(), mesh.colors.size());
  size_t differ = 0;
  for (size_t v = 0; v < mesh.colors.size(); ++v) differ += from_tsdf.colors[v] != mesh.colors[v];
  EXPECT_EQ(differ, 0u) << "of " << mesh.colors.size() << " vertices";

  std::vector<int32_t> ground, filled;
  size_t coloured = 0;
  for (int k = 0; k < tsdf.grid.dims.z(); ++k)
    for (int j = 0; j < tsdf.grid.dims.y(); ++j)
      for (int i = 0; i < tsdf.grid.dims.x(); ++i) {
        const size_t v = tsdf.grid.index(i, j, k);
        coloured += tsdf.color_weight[v] > 0;
        if (tsdf.weight[v] > 0 && j < clean.ground_layers && tsdf.tsdf[v] < 0) ground.push_back(int32_t(v));
        if (tsdf.weight[v] > 0 && clean.solid[v] && tsdf.tsdf[v] >= 0) filled.push_back(int32_t(v));
      }
  EXPECT_EQ(kept.ground_observed, ground);
  EXPECT_EQ(kept.filled_observed_free, filled);
  EXPECT_GT(kept.voxel.size(), 1000u);
  EXPECT_LT(kept.voxel.size(), coloured);  // the floor's far colours are dropped
  // Under a twentieth of the TSDF's 15 bytes a voxel.
  EXPECT_LT(ArtifactTraits<SurfaceColors>::serialize(kept).size() * 20, 15 * tsdf.grid.count());
  EXPECT_TRUE(std::is_sorted(kept.voxel.begin(), kept.voxel.end()));

  // The artifact round-trips through the cache's bytes.
  const SurfaceColors back = ArtifactTraits<SurfaceColors>::deserialize(ArtifactTraits<SurfaceColors>::serialize(kept));
  EXPECT_TRUE(back.grid == kept.grid);
  EXPECT_EQ(back.voxel, kept.voxel);
  EXPECT_EQ(back.color, kept.color);
  EXPECT_EQ(back.weight, kept.weight);
  EXPECT_EQ(back.ground_observed, kept.ground_observed);
}

TEST(ExtractSurfaceColors, RejectsMismatchedGrids) {
  TsdfVolume v;
  VolumeGrid g;
  g.dims = Eigen::Vector3i(4, 4, 4);
  v.allocate(g, 0.01f);
  CleanVolume c;
  c.grid = g;
  c.grid.dims = Eigen::Vector3i(4, 4, 5);
  c.solid.assign(c.grid.count(), 0);
  EXPECT_THROW(extract_surface_colors(v, c), std::invalid_argument);
}

}  // namespace
