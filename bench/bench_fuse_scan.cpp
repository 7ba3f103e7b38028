// Fusion benchmark, skelseg's side: integrates every frame of a skelseg-scan/1 folder
// into the scan's volume (or --resolution N over the same cube) and prints one JSON
// line: milliseconds per frame (integration only: images are decoded before the clock
// starts, as on the Open3D side), best of --repeat passes, and the thread count.
//
//   bench_fuse_scan SCAN_DIR [--resolution N] [--truncation-voxels T] [--repeat R] [--threads K]
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/fusion/choose_volume_grid.h"
#include "skelseg/fusion/fuse_tsdf.h"
#include "skelseg/fusion/integrate_frame.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_scan.h"

using namespace skelseg;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCAN_DIR [--resolution N] [--truncation-voxels T] [--repeat R] [--threads K]\n", argv[0]);
    return 2;
  }
  std::string scan_dir = argv[1];
  int resolution = 0, repeat = 3, threads = 0;
  double truncation_voxels = 4.0;
  for (int i = 2; i + 1 < argc; i += 2) {
    std::string k = argv[i];
    if (k == "--resolution") resolution = std::atoi(argv[i + 1]);
    else if (k == "--truncation-voxels") truncation_voxels = std::atof(argv[i + 1]);
    else if (k == "--repeat") repeat = std::atoi(argv[i + 1]);
    else if (k == "--threads") threads = std::atoi(argv[i + 1]);
    else { std::fprintf(stderr, "unknown option %s\n", k.c_str()); return 2; }
  }
  try {
    int hw = static_cast<int>(std::thread::hardware_concurrency());
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads > 0 ? threads : hw);
    Scan scan = read_scan(scan_dir);
    if (!scan.volume) throw InputError(scan_dir, "/volume", "the benchmark needs the scan's volume hint");
    VolumeHint hint = *scan.volume;
    if (resolution > 0) hint.resolution = resolution;
    VolumeGrid grid = choose_volume_grid(hint, scan_dir);
    FuseOptions options;
    options.truncation_voxels = truncation_voxels;
    std::vector<cv::Mat> depth, color;
    for (size_t f = 0; f < scan.frames.size(); ++f) {
      depth.push_back(depth_to_metres(load_depth(scan, f), scan.depth_scale));
      color.push_back(load_color(scan, f));
    }
    double best = 1e30;
    size_t surface = 0;
    for (int r = 0; r < repeat; ++r) {
      TsdfVolume volume = make_volume(grid, options);
      auto t0 = std::chrono::steady_clock::now();
      for (size_t f = 0; f < depth.size(); ++f)
        integrate_frame(volume, depth[f], scan.depth_intrinsics, scan.frames[f].camera_to_world,
                        color[f], scan.color_intrinsics, scan.depth_to_color, options);
      double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      best = std::min(best, ms / depth.size());
      surface = 0;
      for (size_t v = 0; v < volume.weight.size(); ++v)
        if (volume.weight[v] > 0 && std::abs(volume.tsdf[v]) < volume.truncation) ++surface;
    }
    nlohmann::json out = {{"project", "skelseg"}, {"frames", depth.size()},
                          {"width", scan.depth_intrinsics.width}, {"height", scan.depth_intrinsics.height},
                          {"resolution", grid.dims.x()}, {"threads", threads > 0 ? threads : hw},
                          {"ms_per_frame", std::round(best * 1000) / 1000}, {"surface_voxels", surface},
                          {"origin", {hint.origin.x(), hint.origin.y(), hint.origin.z()}}, {"size", hint.size}};
    std::cout << out.dump() << std::endl;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
