// Fuses N synthetic 640x480 frames (the analytic sphere-on-plane scene, cameras on a ring)
// into 128^3 and 256^3 volumes over the paper's 0.25 m cube and prints one JSON line per
// resolution: wall ms per frame (best of `repeats` passes, rendering excluded), the process
// CPU ms per frame (all threads), and the load average at the time.
// Usage: bench_integrate_frame [frames=24] [repeats=3] [threads=0 (all)]
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>

#include "../tests/support/sphere_scene.h"
#include "skelseg/fusion/integrate_frame.h"

// The machine's 1-minute load: wall times mean little when other jobs share the cores.
static double load_average() {
  double load = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

int main(int argc, char** argv) {
  using namespace skelseg;
  const int frames = argc > 1 ? std::atoi(argv[1]) : 24;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 0;
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  const testing::SphereScene scene;
  const Intrinsics in = testing::vga_intrinsics();
  const auto poses = testing::ring_cameras(frames);
  std::vector<cv::Mat> depth(frames), rgb(frames);
  for (int f = 0; f < frames; ++f) depth[f] = testing::render_depth(scene, in, poses[f], &rgb[f], 0.001, f);

  for (int resolution : {128, 256}) {
    VolumeGrid grid;
    grid.grid_to_world.translation() = Eigen::Vector3d(-0.125, -0.125, -0.04);
    grid.voxel_size = 0.25 / resolution;
    grid.dims = Eigen::Vector3i::Constant(resolution);
    for (bool color : {true, false}) {
      FuseOptions options;
      options.integrate_color = color;
      double best = 1e30, best_cpu = 1e30;
      for (int r = 0; r < repeats; ++r) {
        TsdfVolume volume = make_volume(grid, options);
        timespec c0, c1;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
        const auto t0 = std::chrono::steady_clock::now();
        for (int f = 0; f < frames; ++f)
          integrate_frame(volume, depth[f], in, poses[f], rgb[f], in, Eigen::Isometry3d::Identity(), options);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
        best = std::min(best, ms / frames);
        best_cpu = std::min(best_cpu, ((c1.tv_sec - c0.tv_sec) * 1e3 + (c1.tv_nsec - c0.tv_nsec) * 1e-6) / frames);
      }
      std::printf("{\"bench\":\"integrate_frame\",\"resolution\":%d,\"frames\":%d,\"color\":%s,"
                  "\"threads\":%d,\"ms_per_frame\":%.3f,\"cpu_ms_per_frame\":%.3f,\"load\":%.2f}\n",
                  resolution, frames, color ? "true" : "false",
                  threads > 0 ? threads : tbb::info::default_concurrency(), best, best_cpu, load_average());
    }
  }
  return 0;
}
