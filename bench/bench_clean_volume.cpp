// Benchmark of clean_volume (ground removal, five-direction visibility, bottom cap)
// on a fused-looking volume at 128^3 and 256^3 over the same 0.25 m cube: a
// multi-ball toy standing on the ground, observed within the truncation band,
// with a spurious inner shell. Prints one JSON line per resolution: best of
// --repeat runs in milliseconds, solid voxels, threads.
//
//   bench_clean_volume [--repeat R] [--threads K]
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "skelseg/cleanup/clean_volume.h"

using namespace skelseg;

namespace {

TsdfVolume make_test_volume(int n) {
  VolumeGrid g;
  g.voxel_size = 0.25 / n;
  g.dims = Eigen::Vector3i(n, n, n);
  g.grid_to_world = Eigen::Isometry3d(Eigen::Translation3d(-0.125, -0.02, -0.125));
  TsdfVolume v;
  const float trunc = static_cast<float>(4 * g.voxel_size);
  v.allocate(g, trunc);
  const Eigen::Vector3d balls[4] = {{0, 0.06, 0}, {0, 0.15, 0}, {0.05, 0.03, 0.02}, {-0.05, 0.03, -0.02}};
  const double radii[4] = {0.06, 0.045, 0.03, 0.03};
  tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& ks) {
    for (int k = ks.begin(); k < ks.end(); ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector3d p = g.voxel_center_world(i, j, k);
          double d = p.y();  // the floor
          for (int b = 0; b < 4; ++b) d = std::min(d, (p - balls[b]).norm() - radii[b]);
          const double inner = (p - balls[0]).norm() - 0.02;  // a spurious inner shell
          const size_t idx = g.index(i, j, k);
          if (d >= -trunc) {
            v.tsdf[idx] = static_cast<float>(std::min<double>(d, trunc));
            v.weight[idx] = 20;
          } else if (std::abs(inner) < trunc) {
            v.tsdf[idx] = static_cast<float>(inner);
            v.weight[idx] = 2;
          }
        }
  });
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5, threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--repeat") repeat = std::atoi(argv[i + 1]);
    else if (k == "--threads") threads = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s [--repeat R] [--threads K]\n", argv[0]);
      return 2;
    }
  }
  const int hw = static_cast<int>(std::thread::hardware_concurrency());
  const int used = threads > 0 ? threads : hw;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, used);
  for (int n : {128, 256}) {
    const TsdfVolume v = make_test_volume(n);
    double best = 1e30;
    size_t solid = 0;
    for (int r = 0; r < std::max(1, repeat); ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const CleanVolume cv = clean_volume(v, Eigen::Isometry3d::Identity());
      const auto t1 = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
      solid = cv.counts.solid;
    }
    std::printf("{\"bench\": \"clean_volume\", \"resolution\": %d, \"best_ms\": %.2f, \"solid\": %zu, \"threads\": %d}\n",
                n, best, solid, used);
  }
  return 0;
}
