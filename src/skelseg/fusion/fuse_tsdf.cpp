#include "skelseg/fusion/fuse_tsdf.h"

#include <tbb/parallel_pipeline.h>

#include <atomic>
#include <chrono>

#include "skelseg/io/load_frame.h"

namespace skelseg {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct DecodedFrame {
  size_t index = 0;
  cv::Mat depth_m;
  cv::Mat color_rgb;
  size_t valid_pixels = 0;
};
}  // namespace

cv::Mat depth_to_metres(const cv::Mat& depth_u16, double depth_scale) {
  cv::Mat out;
  depth_u16.convertTo(out, CV_32F, 1.0 / depth_scale);
  return out;
}

TsdfVolume fuse_tsdf(const Scan& scan, const VolumeGrid& grid, const FuseOptions& options,
                     FuseStats* stats) {
  TsdfVolume volume = make_volume(grid, options);
  std::atomic<size_t> next{0};
  std::atomic<long long> decode_ns{0};
  size_t depth_pixels = 0;
  double integrate_s = 0;

  // Decoding PNGs costs more than integrating a frame, so frames are decoded in
  // parallel while integration (itself parallel over voxels) consumes them in order:
  // the result does not depend on the thread count.
  const size_t tokens = 4;
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                     [&](tbb::flow_control& fc) -> size_t {
                                       size_t i = next++;
                                       if (i >= scan.frames.size()) fc.stop();
                                       return i;
                                     }) &
          tbb::make_filter<size_t, DecodedFrame>(
              tbb::filter_mode::parallel,
              [&](size_t i) {
                auto t0 = std::chrono::steady_clock::now();
                DecodedFrame f;
                f.index = i;
                cv::Mat raw = load_depth(scan, i);
                f.valid_pixels = static_cast<size_t>(cv::countNonZero(raw));
                f.depth_m = depth_to_metres(raw, scan.depth_scale);
                if (options.integrate_color) f.color_rgb = load_color(scan, i);
                decode_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now() - t0)
                                 .count();
                return f;
              }) &
          tbb::make_filter<DecodedFrame, void>(
              tbb::filter_mode::serial_in_order, [&](const DecodedFrame& f) {
                auto t0 = std::chrono::steady_clock::now();
                integrate_frame(volume, f.depth_m, scan.depth_intrinsics,
                                scan.frames[f.index].camera_to_world, f.color_rgb,
                                scan.color_intrinsics, scan.depth_to_color, options);
                integrate_s += seconds_since(t0);
                depth_pixels += f.valid_pixels;
              }));

  if (stats) {
    stats->frames = scan.frames.size();
    stats->depth_pixels = depth_pixels;
    stats->decode_s = decode_ns.load() * 1e-9;
    stats->integrate_s = integrate_s;
    size_t observed = 0, surface = 0;
    for (size_t v = 0; v < volume.weight.size(); ++v) {
      if (volume.weight[v] > 0) {
        ++observed;
        if (std::abs(volume.tsdf[v]) < volume.truncation) ++surface;
      }
    }
    stats->observed_voxels = observed;
    stats->surface_voxels = surface;
  }
  return volume;
}

}  // namespace skelseg
