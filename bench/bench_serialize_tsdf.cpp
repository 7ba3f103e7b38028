// Cache bytes for a fused TSDF: raw dump vs in-memory VDB stream, at 128^3 and 256^3.
// Prints one JSON line per format and resolution (ms to serialize / deserialize, MB).
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "../tests/support/sphere_scene.h"
#include "skelseg/fusion/integrate_frame.h"
#include "skelseg/fusion/tsdf_vdb.h"

int main() {
  using namespace skelseg;
  using clock = std::chrono::steady_clock;
  const testing::SphereScene scene;
  const Intrinsics in = testing::vga_intrinsics();
  const auto poses = testing::ring_cameras(16);
  for (int resolution : {128, 256}) {
    VolumeGrid grid;
    grid.grid_to_world.translation() = Eigen::Vector3d(-0.125, -0.125, -0.04);
    grid.voxel_size = 0.25 / resolution;
    grid.dims = Eigen::Vector3i::Constant(resolution);
    TsdfVolume volume = make_volume(grid, FuseOptions{});
    for (const auto& pose : poses) {
      cv::Mat rgb;
      const cv::Mat depth = testing::render_depth(scene, in, pose, &rgb, 0.001);
      integrate_frame(volume, depth, in, pose, rgb, in, Eigen::Isometry3d::Identity(), FuseOptions{});
    }
    size_t observed = 0;
    for (float w : volume.weight) observed += w > 0;
    struct Format { const char* name; std::string (*write)(const TsdfVolume&); };
    for (const Format& format : {Format{"raw", serialize_tsdf}, Format{"vdb_stream", serialize_tsdf_vdb_stream}}) {
      double write_ms = 1e30, read_ms = 1e30;
      size_t bytes = 0;
      for (int r = 0; r < 3; ++r) {
        const auto t0 = clock::now();
        const std::string s = format.write(volume);
        const auto t1 = clock::now();
        const TsdfVolume back = deserialize_tsdf(s);
        const auto t2 = clock::now();
        if (back.tsdf != volume.tsdf || back.color != volume.color) return 1;
        bytes = s.size();
        write_ms = std::min(write_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
        read_ms = std::min(read_ms, std::chrono::duration<double, std::milli>(t2 - t1).count());
      }
      std::printf("{\"bench\":\"serialize_tsdf\",\"format\":\"%s\",\"resolution\":%d,"
                  "\"observed_fraction\":%.3f,\"serialize_ms\":%.2f,\"deserialize_ms\":%.2f,\"mb\":%.2f}\n",
                  format.name, resolution, double(observed) / volume.grid.count(), write_ms, read_ms,
                  bytes / 1e6);
    }
  }
  return 0;
}
