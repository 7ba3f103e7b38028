#include "skelseg/fusion/integrate_frame.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "skelseg/core/error.h"

namespace skelseg {

void FuseOptions::check() const {
  auto bad = [](const char* field, const std::string& message) {
    throw InputError("", field, message);
  };
  if (!(truncation_voxels > 0) || !std::isfinite(truncation_voxels))
    bad("truncation_voxels", "expected a positive number, got " + std::to_string(truncation_voxels));
  if (!(max_weight >= 1) || !std::isfinite(max_weight))
    bad("max_weight", "expected a number >= 1, got " + std::to_string(max_weight));
  if (!(min_depth >= 0) || !(max_depth > min_depth) || !std::isfinite(max_depth))
    bad("max_depth", "expected 0 <= min_depth < max_depth, got " + std::to_string(min_depth) +
                         " and " + std::to_string(max_depth));
  if (color_silhouette_margin > 64)
    bad("color_silhouette_margin", "expected -1 (off) or 0..64 pixels, got " +
                                       std::to_string(color_silhouette_margin));
  if (grain < 0) bad("grain", "expected 0 (auto) or a positive number, got " + std::to_string(grain));
}

TsdfVolume make_volume(const VolumeGrid& grid, const FuseOptions& options) {
  options.check();
  TsdfVolume volume;
  volume.allocate(grid, float(options.truncation_voxels * grid.voxel_size));
  return volume;
}

namespace {

constexpr int kBlock = 8;        // voxels per block edge (the culling unit, as an OpenVDB leaf)
constexpr int kTile = 8;         // pixels per depth tile edge (the max-depth pyramid's cell)
constexpr float kNoDepth = -std::numeric_limits<float>::infinity();  // d - z < -trunc always

// An affine map from voxel indices to a camera frame: p(i,j,k) = origin + i*di + j*dj + k*dk.
// Voxel (i,j,k)'s centre is evaluated as row(j,k) + i*di with row(j,k) computed directly
// (no running sums), so every voxel's coordinates depend on its indices only.
struct VoxelToCamera {
  Eigen::Vector3d origin, di, dj, dk;
  VoxelToCamera(const VolumeGrid& grid, const Eigen::Isometry3d& world_to_camera) {
    const Eigen::Isometry3d grid_to_camera = world_to_camera * grid.grid_to_world;
    const Eigen::Matrix3d r = grid_to_camera.linear();
    di = r.col(0) * grid.voxel_size;
    dj = r.col(1) * grid.voxel_size;
    dk = r.col(2) * grid.voxel_size;
    origin = grid_to_camera * grid.voxel_center_local(0, 0, 0);
  }
  Eigen::Vector3d row(int j, int k) const { return origin + double(j) * dj + double(k) * dk; }
  Eigen::Vector3d at(int i, int j, int k) const { return row(j, k) + double(i) * di; }
};

// Pinhole projection to the nearest pixel; false when behind the camera or outside.
struct Pinhole {
  double fx, fy, cx, cy, max_u, max_v;
  explicit Pinhole(const Intrinsics& in)
      : fx(in.fx), fy(in.fy), cx(in.cx), cy(in.cy), max_u(in.width - 0.5),
        max_v(in.height - 0.5) {}
  bool pixel(const Eigen::Vector3d& p, int* x, int* y) const {
    if (!(p.z() > 0)) return false;
    const double inv_z = 1.0 / p.z();
    const double u = fx * p.x() * inv_z + cx, v = fy * p.y() * inv_z + cy;
    if (!(u >= -0.5 && u < max_u && v >= -0.5 && v < max_v)) return false;
    *x = int(u + 0.5);  // u, v >= -0.5, so truncation rounds to the nearest pixel
    *y = int(v + 0.5);
    return true;
  }
};

// Nearest pixel through the full camera model (distortion): the slow path.
bool model_pixel(const Intrinsics& in, const Eigen::Vector3d& p, int* x, int* y) {
  Eigen::Vector2d px;
  if (!in.project(p, &px) || !in.contains(px)) return false;
  *x = int(px.x() + 0.5);
  *y = int(px.y() + 0.5);
  return true;
}

// The depth image with invalid pixels replaced by -inf, and the maximum valid depth of
// every kTile x kTile tile (-inf when the tile has none), for conservative block culling.
struct CleanDepth {
  int width = 0, height = 0, tiles_x = 0, tiles_y = 0;
  std::vector<float> depth, tile_max;
  std::vector<float> tile_min;  // the minimum over all pixels, -inf when any is invalid
  float max_valid = kNoDepth;
};

CleanDepth clean_depth(const cv::Mat& depth_m, const FuseOptions& options) {
  CleanDepth c;
  c.width = depth_m.cols;
  c.height = depth_m.rows;
  c.tiles_x = (c.width + kTile - 1) / kTile;
  c.tiles_y = (c.height + kTile - 1) / kTile;
  c.depth.resize(size_t(c.width) * c.height);
  c.tile_max.assign(size_t(c.tiles_x) * c.tiles_y, kNoDepth);
  c.tile_min.assign(size_t(c.tiles_x) * c.tiles_y, std::numeric_limits<float>::infinity());
  const float lo = float(options.min_depth), hi = float(options.max_depth);
  tbb::parallel_for(0, c.tiles_y, [&](int ty) {
    float* tile_max = &c.tile_max[size_t(ty) * c.tiles_x];
    float* tile_min = &c.tile_min[size_t(ty) * c.tiles_x];
    for (int y = ty * kTile; y < std::min(c.height, (ty + 1) * kTile); ++y) {
      const float* in = depth_m.ptr<float>(y);
      float* out = &c.depth[size_t(y) * c.width];
      for (int x = 0; x < c.width; ++x) {
        const float d = in[x];
        const bool valid = d >= lo && d <= hi;  // false for NaN
        out[x] = valid ? d : kNoDepth;
        if (valid) tile_max[x / kTile] = std::max(tile_max[x / kTile], d);
        tile_min[x / kTile] = std::min(tile_min[x / kTile], out[x]);
      }
    }
  });
  for (float m : c.tile_max) c.max_valid = std::max(c.max_valid, m);
  return c;
}

// 1 where a depth silhouette (a valid pixel with a 4-neighbour that is invalid or more than
// `jump` away) lies within `margin` pixels (Chebyshev), else 0. Colour seen near a
// silhouette often belongs to the background (the colour camera sits elsewhere, pixels
// straddle the edge), so such observations do not colour voxels.
std::vector<uint8_t> silhouette_mask(const CleanDepth& c, float jump, int margin) {
  const int w = c.width, h = c.height;
  std::vector<uint8_t> edge(size_t(w) * h, 0), rows(size_t(w) * h, 0), mask(size_t(w) * h, 0);
  auto far = [&](float a, float b) { return !(std::abs(a - b) <= jump); };  // true for -inf
  tbb::parallel_for(0, h, [&](int y) {
    const float* d = &c.depth[size_t(y) * w];
    uint8_t* e = &edge[size_t(y) * w];
    for (int x = 0; x < w; ++x) {
      if (d[x] == kNoDepth) continue;
      e[x] = (x > 0 && far(d[x], d[x - 1])) || (x + 1 < w && far(d[x], d[x + 1])) ||
             (y > 0 && far(d[x], d[x - w])) || (y + 1 < h && far(d[x], d[x + w]));
    }
  });
  tbb::parallel_for(0, h, [&](int y) {  // dilate along x
    const uint8_t* e = &edge[size_t(y) * w];
    uint8_t* r = &rows[size_t(y) * w];
    int last_edge = -1 - 2 * margin;  // x of the latest edge at or before x + margin
    for (int x = 0; x < std::min(w, margin); ++x)
      if (e[x]) last_edge = x;
    for (int x = 0; x < w; ++x) {
      if (x + margin < w && e[x + margin]) last_edge = x + margin;
      r[x] = last_edge >= x - margin;
    }
  });
  tbb::parallel_for(0, h, [&](int y) {  // dilate along y
    uint8_t* m = &mask[size_t(y) * w];
    for (int yy = std::max(0, y - margin); yy <= std::min(h - 1, y + margin); ++yy) {
      const uint8_t* r = &rows[size_t(yy) * w];
      for (int x = 0; x < w; ++x) m[x] |= r[x];
    }
  });
  return mask;
}

void check_image(const cv::Mat& image, int type, const Intrinsics& in, const char* field,
                 const char* type_name) {
  if (image.type() != type)
    throw InputError("", field, std::string("expected a ") + type_name + " image");
  if (image.cols != in.width || image.rows != in.height)
    throw InputError("", field,
                     "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " but the intrinsics say " + std::to_string(in.width) + "x" +
                         std::to_string(in.height));
}

}  // namespace

void integrate_frame(TsdfVolume& volume, const cv::Mat& depth_m, const Intrinsics& depth_intrinsics,
                     const Eigen::Isometry3d& camera_to_world, const cv::Mat& color_rgb,
                     const Intrinsics& color_intrinsics, const Eigen::Isometry3d& depth_to_color,
                     const FuseOptions& options) {
  options.check();
  check_image(depth_m, CV_32FC1, depth_intrinsics, "depth", "CV_32FC1 (metres)");
  const bool use_color = options.integrate_color && !color_rgb.empty();
  if (use_color) check_image(color_rgb, CV_8UC3, color_intrinsics, "color", "CV_8UC3 RGB");
  const VolumeGrid& grid = volume.grid;
  if (volume.tsdf.size() != grid.count() || volume.weight.size() != grid.count() ||
      volume.color.size() != 3 * grid.count() || volume.color_weight.size() != grid.count())
    throw InternalError("integrate_frame: volume is not allocated for its grid");

  const CleanDepth depth = clean_depth(depth_m, options);
  if (depth.max_valid == kNoDepth) return;  // nothing observed in this frame
  const std::vector<uint8_t> near_silhouette =
      use_color && options.color_silhouette_margin >= 0
          ? silhouette_mask(depth, volume.truncation, options.color_silhouette_margin)
          : std::vector<uint8_t>();
  const uint8_t* no_color = near_silhouette.empty() ? nullptr : near_silhouette.data();

  const VoxelToCamera to_camera(grid, camera_to_world.inverse());
  const VoxelToCamera to_color(grid, depth_to_color * camera_to_world.inverse());
  const bool depth_pinhole = !depth_intrinsics.has_distortion();
  const bool color_pinhole = !color_intrinsics.has_distortion();
  // Registered colour (the common case): the colour pixel is the depth pixel.
  const bool registered = use_color && depth_pinhole && color_pinhole &&
                          depth_to_color.matrix() == Eigen::Matrix4d::Identity() &&
                          color_intrinsics.width == depth_intrinsics.width &&
                          color_intrinsics.height == depth_intrinsics.height &&
                          color_intrinsics.fx == depth_intrinsics.fx &&
                          color_intrinsics.fy == depth_intrinsics.fy &&
                          color_intrinsics.cx == depth_intrinsics.cx &&
                          color_intrinsics.cy == depth_intrinsics.cy;
  const Pinhole depth_cam(depth_intrinsics), color_cam(color_intrinsics);
  const double trunc = volume.truncation;
  const float max_weight = options.max_weight;
  // Culling margins absorb the rounding of the block tests (metres and pixels).
  const double z_margin = 1e-5;
  const int px_margin = 1;

  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  const int bx = (nx + kBlock - 1) / kBlock, by = (ny + kBlock - 1) / kBlock,
            bz = (nz + kBlock - 1) / kBlock;
  const size_t n_blocks = size_t(bx) * by * bz;
  float* tsdf = volume.tsdf.data();
  float* weight = volume.weight.data();
  uint8_t* color = volume.color.data();
  float* color_weight = volume.color_weight.data();
  const uint8_t* color_pixels = use_color ? color_rgb.ptr<uint8_t>(0) : nullptr;
  const size_t color_step = use_color ? color_rgb.step[0] : 0;

  // kSkip when no voxel of the block [lo, hi) can receive an observation; kFreeSpace when
  // every voxel projects inside the image onto a valid depth at least truncation beyond it
  // (so each observes exactly +truncation, without colour); else kVoxels.
  enum BlockCase { kSkip, kFreeSpace, kVoxels };
  auto classify_block = [&](const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
    double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
    double u_min = z_min, v_min = z_min, u_max = -z_min, v_max = -z_min;
    bool all_in_front = true;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p = to_camera.at(c & 1 ? hi.x() - 1 : lo.x(),
                                             c & 2 ? hi.y() - 1 : lo.y(),
                                             c & 4 ? hi.z() - 1 : lo.z());
      z_min = std::min(z_min, p.z());
      z_max = std::max(z_max, p.z());
      if (p.z() <= 1e-9) {
        all_in_front = false;
        continue;
      }
      const double u = depth_cam.fx * p.x() / p.z() + depth_cam.cx;
      const double v = depth_cam.fy * p.y() / p.z() + depth_cam.cy;
      u_min = std::min(u_min, u), u_max = std::max(u_max, u);
      v_min = std::min(v_min, v), v_max = std::max(v_max, v);
    }
    // Voxel centres are convex combinations of the corners, so z >= z_min everywhere.
    if (double(depth.max_valid) - (z_min - z_margin) < -trunc) return kSkip;
    if (!depth_pinhole || !all_in_front) return kVoxels;
    // With every corner in front, the block's projection lies in the corners' bounding box
    // (perspective projection keeps straight lines straight).
    const int ux0 = int(std::floor(u_min + 0.5)) - px_margin, ux1 = int(std::floor(u_max + 0.5)) + px_margin;
    const int vy0 = int(std::floor(v_min + 0.5)) - px_margin, vy1 = int(std::floor(v_max + 0.5)) + px_margin;
    const int x0 = std::max(0, ux0), x1 = std::min(depth.width - 1, ux1);
    const int y0 = std::max(0, vy0), y1 = std::min(depth.height - 1, vy1);
    if (x0 > x1 || y0 > y1) return kSkip;  // entirely outside the image
    float d_max = kNoDepth, d_min = std::numeric_limits<float>::infinity();
    for (int ty = y0 / kTile; ty <= y1 / kTile; ++ty)
      for (int tx = x0 / kTile; tx <= x1 / kTile; ++tx) {
        d_max = std::max(d_max, depth.tile_max[size_t(ty) * depth.tiles_x + tx]);
        d_min = std::min(d_min, depth.tile_min[size_t(ty) * depth.tiles_x + tx]);
      }
    if (double(d_max) - (z_min - z_margin) < -trunc) return kSkip;
    const bool inside = ux0 >= 0 && vy0 >= 0 && ux1 < depth.width && vy1 < depth.height;
    if (inside && double(d_min) - (z_max + z_margin) >= trunc) return kFreeSpace;
    return kVoxels;
  };

  auto fuse_block = [&](size_t b) {
    const int ib = int(b % bx), jb = int((b / bx) % by), kb = int(b / (size_t(bx) * by));
    const Eigen::Vector3i lo(ib * kBlock, jb * kBlock, kb * kBlock);
    const Eigen::Vector3i hi(std::min(nx, lo.x() + kBlock), std::min(ny, lo.y() + kBlock),
                             std::min(nz, lo.z() + kBlock));
    const BlockCase what = classify_block(lo, hi);
    if (what == kSkip) return;
    if (what == kFreeSpace) {
      // The voxel loop's result for observed = +truncation, without projecting.
      const float trunc_f = float(trunc), cap = max_weight;
      float* const tsdf_out = tsdf;
      float* const weight_out = weight;
      for (int k = lo.z(); k < hi.z(); ++k)
        for (int j = lo.y(); j < hi.y(); ++j) {
          const size_t row_index = grid.index(0, j, k);
          for (int i = lo.x(); i < hi.x(); ++i) {
            const size_t v = row_index + i;
            const float w_new = weight_out[v] + 1.0f;
            weight_out[v] = std::min(w_new, cap);
            const float old = tsdf_out[v];
            if (old != trunc_f) tsdf_out[v] = old + (trunc_f - old) / w_new;
          }
        }
      return;
    }
    // Locals, not captures: the stores below through float pointers could alias anything
    // reached through a reference, which would make the compiler reload it every voxel.
    float* const tsdf_out = tsdf;
    float* const weight_out = weight;
    const float* const depth_in = depth.depth.data();
    const size_t depth_width = size_t(depth.width);
    const double fx = depth_cam.fx, fy = depth_cam.fy, cx = depth_cam.cx, cy = depth_cam.cy;
    const double max_u = depth_cam.max_u, max_v = depth_cam.max_v;
    const double trunc_m = trunc;
    const float trunc_f = float(trunc), cap = max_weight;
    const Eigen::Vector3d di = to_camera.di;
    const bool fast = depth_pinhole;
    for (int k = lo.z(); k < hi.z(); ++k) {
      for (int j = lo.y(); j < hi.y(); ++j) {
        const Eigen::Vector3d row = to_camera.row(j, k);
        const size_t row_index = grid.index(0, j, k);
        for (int i = lo.x(); i < hi.x(); ++i) {
          const double px = row.x() + double(i) * di.x(), py = row.y() + double(i) * di.y(),
                       pz = row.z() + double(i) * di.z();
          int x, y;
          if (fast) {
            if (!(pz > 0)) continue;
            const double inv_z = 1.0 / pz;
            const double u = fx * px * inv_z + cx, v = fy * py * inv_z + cy;
            if (!(u >= -0.5 && u < max_u && v >= -0.5 && v < max_v)) continue;
            x = int(u + 0.5);  // u, v >= -0.5, so truncation rounds to the nearest pixel
            y = int(v + 0.5);
          } else if (!model_pixel(depth_intrinsics, Eigen::Vector3d(px, py, pz), &x, &y)) {
            continue;
          }
          const double sdf = double(depth_in[size_t(y) * depth_width + x]) - pz;
          if (sdf < -trunc_m) continue;  // also no data (-inf)
          const size_t v = row_index + i;
          const float w = weight_out[v];
          const float w_new = w + 1.0f;
          weight_out[v] = std::min(w_new, cap);
          // Written as an increment so that free space seen as free space (observed ==
          // tsdf == truncation, most voxels) stays exactly +truncation without a division.
          const float observed = sdf < trunc_m ? float(sdf) : trunc_f;
          const float old = tsdf_out[v];
          if (observed != old) tsdf_out[v] = old + (observed - old) / w_new;
          // Only an observation near the surface sees this voxel's colour: in free space
          // the pixel shows a surface farther than truncation (at a silhouette, the floor).
          if (!use_color || !(sdf < trunc_m)) continue;
          if (no_color && no_color[size_t(y) * depth_width + x]) continue;
          if (!registered) {
            const Eigen::Vector3d q = to_color.row(j, k) + double(i) * to_color.di;
            if (color_pinhole ? !color_cam.pixel(q, &x, &y)
                              : !model_pixel(color_intrinsics, q, &x, &y))
              continue;
          }
          const uint8_t* rgb = color_pixels + size_t(y) * color_step + size_t(x) * 3;
          uint8_t* out = color + 3 * v;
          const float cw = color_weight[v], cw_new = cw + 1.0f;
          for (int c = 0; c < 3; ++c)
            out[c] = uint8_t((float(out[c]) * cw + float(rgb[c])) / cw_new + 0.5f);
          color_weight[v] = std::min(cw_new, cap);
        }
      }
    }
  };

  const tbb::blocked_range<size_t> range(0, n_blocks, options.grain > 0 ? size_t(options.grain) : 1);
  auto body = [&](const tbb::blocked_range<size_t>& r) {
    for (size_t b = r.begin(); b != r.end(); ++b) fuse_block(b);
  };
  if (options.grain > 0)
    tbb::parallel_for(range, body, tbb::simple_partitioner());
  else
    tbb::parallel_for(range, body, tbb::auto_partitioner());
}

}  // namespace skelseg
