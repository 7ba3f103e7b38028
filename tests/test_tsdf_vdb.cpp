// TSDF <-> OpenVDB: lossless round trips, the index-to-world map, files OpenVDB's tools read.
#include <gtest/gtest.h>

#include <openvdb/openvdb.h>

#include <cstring>
#include <fstream>

#include "skelseg/core/error.h"
#include "skelseg/fusion/integrate_frame.h"
#include "skelseg/fusion/tsdf_vdb.h"
#include "support/sphere_scene.h"
#include "support/testing.h"

namespace skelseg {
namespace {

// A small fused volume on a tilted grid with odd dims (partial OpenVDB leaves).
const TsdfVolume& fused_volume() {
  static const TsdfVolume volume = [] {
    testing::SphereScene scene;
    VolumeGrid grid;
    grid.voxel_size = 0.004;
    grid.dims = Eigen::Vector3i(45, 38, 51);
    grid.grid_to_world = Eigen::Translation3d(scene.centre) *
                         Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1, 0.2).normalized()) *
                         Eigen::Translation3d(-0.5 * grid.dims.cast<double>() * grid.voxel_size);
    TsdfVolume v = make_volume(grid, FuseOptions{});
    const Intrinsics in = testing::vga_intrinsics();
    for (const Eigen::Isometry3d& pose : testing::ring_cameras(6)) {
      cv::Mat rgb;
      const cv::Mat depth = testing::render_depth(scene, in, pose, &rgb, 0.001);
      integrate_frame(v, depth, in, pose, rgb, in, Eigen::Isometry3d::Identity(), FuseOptions{});
    }
    return v;
  }();
  return volume;
}

void expect_identical(const TsdfVolume& a, const TsdfVolume& b) {
  EXPECT_TRUE(a.grid == b.grid);
  EXPECT_EQ(0, std::memcmp(a.grid.grid_to_world.matrix().data(), b.grid.grid_to_world.matrix().data(),
                           16 * sizeof(double)));
  EXPECT_EQ(a.truncation, b.truncation);
  ASSERT_EQ(a.tsdf.size(), b.tsdf.size());
  EXPECT_EQ(0, std::memcmp(a.tsdf.data(), b.tsdf.data(), a.tsdf.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.weight.data(), b.weight.data(), a.weight.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.color_weight.data(), b.color_weight.data(), a.weight.size() * sizeof(float)));
  EXPECT_EQ(a.color, b.color);
}

TEST(TsdfVdb, GridsHoldTheObservedVoxelsOnly) {
  const TsdfVolume& v = fused_volume();
  const openvdb::GridPtrVec grids = tsdf_to_vdb(v);
  ASSERT_EQ(grids.size(), 4u);
  size_t observed = 0;
  for (float w : v.weight) observed += w > 0;
  ASSERT_GT(observed, 1000u);
  ASSERT_LT(observed, v.grid.count());
  auto tsdf = openvdb::gridPtrCast<openvdb::FloatGrid>(grids[0]);
  auto color = openvdb::gridPtrCast<openvdb::Vec3SGrid>(grids[2]);
  ASSERT_TRUE(tsdf && color);
  EXPECT_EQ(tsdf->getName(), "tsdf");
  EXPECT_EQ(tsdf->background(), v.truncation);
  for (const auto& g : grids) EXPECT_EQ(g->activeVoxelCount(), observed) << g->getName();
  // Values and colours at some observed voxels.
  auto acc = tsdf->getConstAccessor();
  auto cacc = color->getConstAccessor();
  size_t checked = 0;
  for (size_t idx = 0; idx < v.grid.count(); idx += 97) {
    const int i = int(idx % v.grid.dims.x()), j = int(idx / v.grid.dims.x() % v.grid.dims.y()),
              k = int(idx / (size_t(v.grid.dims.x()) * v.grid.dims.y()));
    const openvdb::Coord c(i, j, k);
    EXPECT_EQ(acc.isValueOn(c), v.weight[idx] > 0);
    EXPECT_EQ(acc.getValue(c), v.tsdf[idx]);
    EXPECT_FLOAT_EQ(cacc.getValue(c).x(), v.color[3 * idx] / 255.0f);
    ++checked;
  }
  EXPECT_GT(checked, 500u);
}

TEST(TsdfVdb, TransformMapsIndexSpaceLikeVolumeGrid) {
  const TsdfVolume& v = fused_volume();
  const openvdb::GridPtrVec grids = tsdf_to_vdb(v);
  for (const auto& g : grids) {
    for (const Eigen::Vector3i& ijk : {Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(44, 37, 50),
                                      Eigen::Vector3i(7, 30, 12)}) {
      const openvdb::Vec3d w = g->transform().indexToWorld(openvdb::Vec3d(ijk.x(), ijk.y(), ijk.z()));
      const Eigen::Vector3d want = v.grid.voxel_center_world(ijk.x(), ijk.y(), ijk.z());
      EXPECT_NEAR((Eigen::Vector3d(w.x(), w.y(), w.z()) - want).norm(), 0.0, 1e-12);
    }
    EXPECT_NEAR(g->voxelSize().x(), v.grid.voxel_size, 1e-15);
  }
}

TEST(TsdfVdb, RoundTripIsBitIdentical) {
  expect_identical(fused_volume(), tsdf_from_vdb(tsdf_to_vdb(fused_volume())));
  // An empty volume too.
  VolumeGrid grid;
  grid.dims = Eigen::Vector3i(9, 8, 17);
  const TsdfVolume empty = make_volume(grid, FuseOptions{});
  expect_identical(empty, tsdf_from_vdb(tsdf_to_vdb(empty)));
}

TEST(TsdfVdb, FileRoundTripLeavesNoTemporaryFiles) {
  testing::ScratchDir dir("tsdf_vdb_file");
  const auto path = dir / "volume.vdb";
  write_tsdf_vdb(path, fused_volume());
  write_tsdf_vdb(path, fused_volume());  // overwriting is fine
  expect_identical(fused_volume(), read_tsdf_vdb(path));
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename(), "volume.vdb");
    ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(TsdfVdb, OpenVdbsOwnToolReadsTheFile) {
  const std::filesystem::path tool = "/usr/bin/vdb_print";
  if (!std::filesystem::exists(tool))
    GTEST_SKIP() << "vdb_print missing: install Debian's libopenvdb-tools to run this check";
  testing::ScratchDir dir("tsdf_vdb_print");
  write_tsdf_vdb(dir / "volume.vdb", fused_volume());
  const testing::CommandResult r = testing::run_shell(tool.string() + " -l " + (dir / "volume.vdb").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"tsdf", "weight", "color", "color_weight"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name << " not in:\n" << r.output;
  size_t observed = 0;
  for (float w : fused_volume().weight) observed += w > 0;
  EXPECT_NE(r.output.find(std::to_string(observed)), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skelseg_truncation"), std::string::npos) << r.output;
}

TEST(TsdfVdb, SerializedBytesRoundTripInBothFormats) {
  const std::string raw = serialize_tsdf(fused_volume());
  expect_identical(fused_volume(), deserialize_tsdf(raw));
  const std::string stream = serialize_tsdf_vdb_stream(fused_volume());
  expect_identical(fused_volume(), deserialize_tsdf(stream));
  EXPECT_THROW(deserialize_tsdf(raw.substr(0, raw.size() - 1)), InputError);
  EXPECT_THROW(deserialize_tsdf(raw.substr(0, 20)), InputError);
  // A stream cut in half: OpenVDB sizes a buffer from the garbage where a leaf's blosc
  // header should be and fails to allocate it (std::bad_alloc, made an InputError). Under
  // ThreadSanitizer operator new reports out-of-memory and ends the process instead of
  // throwing, whatever allocator_may_return_null says, so only the other builds check it.
#if defined(__SANITIZE_THREAD__)
  constexpr bool kThreadSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
  constexpr bool kThreadSanitizer = true;
#else
  constexpr bool kThreadSanitizer = false;
#endif
#else
  constexpr bool kThreadSanitizer = false;
#endif
  if (!kThreadSanitizer) {
    EXPECT_THROW(deserialize_tsdf(stream.substr(0, stream.size() / 2)), InputError);
  }
  EXPECT_THROW(deserialize_tsdf("not a volume"), InputError);
}

TEST(TsdfVdb, BadGridsAreInputErrorsNamingTheProblem) {
  openvdb::GridPtrVec grids = tsdf_to_vdb(fused_volume());
  openvdb::GridPtrVec missing(grids.begin(), grids.begin() + 2);
  try {
    tsdf_from_vdb(missing, "x.vdb");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.vdb:grid 'color'"), std::string::npos) << e.what();
  }
  grids[0]->removeMeta("skelseg_truncation");
  EXPECT_THROW(tsdf_from_vdb(grids), InputError);

  testing::ScratchDir dir("tsdf_vdb_bad");
  EXPECT_THROW(read_tsdf_vdb(dir / "absent.vdb"), InputError);
  testing::write_text(dir / "garbage.vdb", "this is not a vdb file");
  EXPECT_THROW(read_tsdf_vdb(dir / "garbage.vdb"), InputError);
}

}  // namespace
}  // namespace skelseg
