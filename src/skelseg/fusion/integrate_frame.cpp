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

// An AVX2 row kernel, chosen at run time (the portable build targets baseline x86-64).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SKELSEG_FUSION_AVX2 1
#include <immintrin.h>
#else
#define SKELSEG_FUSION_AVX2 0
#endif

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

// The depth image with invalid pixels replaced by -inf (plus one -inf sentinel after the
// last pixel, which lanes that project nowhere read, so the voxel loop needs no branch),
// and the maximum valid depth of every kTile x kTile tile (-inf when the tile has none),
// for conservative block culling.
struct CleanDepth {
  int width = 0, height = 0, tiles_x = 0, tiles_y = 0;
  std::vector<float> depth, tile_max;
  std::vector<float> tile_min;  // the minimum over all pixels, -inf when any is invalid
  float max_valid = kNoDepth;
  size_t sentinel() const { return size_t(width) * height; }
};

CleanDepth clean_depth(const cv::Mat& depth_m, const FuseOptions& options) {
  CleanDepth c;
  c.width = depth_m.cols;
  c.height = depth_m.rows;
  c.tiles_x = (c.width + kTile - 1) / kTile;
  c.tiles_y = (c.height + kTile - 1) / kTile;
  c.depth.resize(size_t(c.width) * c.height + 1);
  c.depth.back() = kNoDepth;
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
        out[x] = d >= lo && d <= hi ? d : kNoDepth;  // false for NaN
      }
      // Per tile: branch-free min/max over its pixels (invalid = -inf takes no max).
      for (int tx = 0; tx < c.tiles_x; ++tx) {
        float mx = tile_max[tx], mn = tile_min[tx];
        for (int x = tx * kTile; x < std::min(c.width, (tx + 1) * kTile); ++x) {
          mx = std::max(mx, out[x]);
          mn = std::min(mn, out[x]);
        }
        tile_max[tx] = mx, tile_min[tx] = mn;
      }
    }
  });
  for (float m : c.tile_max) c.max_valid = std::max(c.max_valid, m);
  return c;
}

// 1 where a depth silhouette (a valid pixel with a 4-neighbour that is invalid or more than
// `jump` away) lies within `margin` pixels (Chebyshev), else 0. Colour seen near a
// silhouette often belongs to the background (the colour camera sits elsewhere, pixels
// straddle the edge), so such observations do not colour voxels. O(pixels * margin), in
// branch-free row passes the compiler vectorises: edges, then a max filter along x, then
// one along y (a Chebyshev dilation is separable).
std::vector<uint8_t> silhouette_mask(const CleanDepth& c, float jump, int margin_px) {
  const int w = c.width, h = c.height;
  std::vector<uint8_t> rows(size_t(w) * h), mask(size_t(w) * h);
  // far(a, b) is true when b is invalid (-inf) or more than jump away from a.
  auto far = [jump](float a, float b) { return !(std::abs(a - b) <= jump); };
  // Each lambda copies what it reads into locals: its byte stores could alias anything
  // reached through the closure, which would stop the compiler from vectorising.
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& r) {
    const int w = c.width, h = c.height, margin = margin_px;
    const float* const depth = c.depth.data();
    uint8_t* const rows_out = rows.data();
    std::vector<uint8_t> edge(size_t(w) + 2 * margin, 0);  // padded by margin on both sides
    for (int y = r.begin(); y != r.end(); ++y) {
      const float* d = depth + size_t(y) * w;
      // A missing neighbour (image border) is never far: compare with the pixel itself.
      const float* up = y > 0 ? d - w : d;
      const float* down = y + 1 < h ? d + w : d;
      uint8_t* e = edge.data() + margin;
      for (int x = 1; x + 1 < w; ++x)
        // Bitwise on purpose (no branches in the hot loop); the int casts say so to clang.
        e[x] = uint8_t(int(d[x] != kNoDepth) & (int(far(d[x], d[x - 1])) | int(far(d[x], d[x + 1])) |
                                                int(far(d[x], up[x])) | int(far(d[x], down[x]))));
      for (int x : {0, w - 1}) {
        if (x < 0) continue;
        const float left = x > 0 ? d[x - 1] : d[x], right = x + 1 < w ? d[x + 1] : d[x];
        e[x] = (d[x] != kNoDepth) &&
               (far(d[x], left) || far(d[x], right) || far(d[x], up[x]) || far(d[x], down[x]));
      }
      uint8_t* out = rows_out + size_t(y) * w;
      for (int x = 0; x < w; ++x) out[x] = 0;
      for (int dx = -margin; dx <= margin; ++dx)
        for (int x = 0; x < w; ++x) out[x] |= e[x + dx];  // the padding is 0
    }
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& r) {
    const int w = c.width, h = c.height, margin = margin_px;
    const uint8_t* const rows_in = rows.data();
    uint8_t* const mask_out = mask.data();
    for (int y = r.begin(); y != r.end(); ++y) {
      uint8_t* m = mask_out + size_t(y) * w;
      for (int x = 0; x < w; ++x) m[x] = 0;
      for (int yy = std::max(0, y - margin); yy <= std::min(h - 1, y + margin); ++yy) {
        const uint8_t* row = rows_in + size_t(yy) * w;
        for (int x = 0; x < w; ++x) m[x] |= row[x];
      }
    }
  });
  return mask;
}

// One row of up to kBlock voxels along x, seen by a pinhole depth camera: voxel l of the
// row sits at (rx, ry, rz) + (lo_x + l) * (dix, diy, diz) in the camera frame.
struct RowKernel {
  double rx, ry, rz, dix, diy, diz;      // m
  double fx, fy, cx, cy, max_u, max_v;   // pixels
  double trunc_m;
  float trunc_f, cap;
  int lo_x, width_px, sentinel;
  const float* depth;  // cleaned, with the -inf sentinel at index `sentinel`
};

// Fuses lanes [0, n) of a row into tsdf t[] and weight w[] (the row's first voxel at index
// 0); writes each lane's depth pixel (y * width + x, or the sentinel) to pixel[] and
// returns a bit mask of the lanes observed within truncation (which may take colour).
// Branch-free lane loops: every lane is projected (a lane that sees no pixel reads the
// -inf sentinel, which observes nothing), then all lanes are updated with selects.
unsigned fuse_row_scalar(const RowKernel& k, int n, float* t, float* w, int* pixel) {
  double sdf[kBlock];
  bool any = false;
  for (int l = 0; l < n; ++l) {
    const double fi = double(k.lo_x + l);
    const double px = k.rx + fi * k.dix, py = k.ry + fi * k.diy, z = k.rz + fi * k.diz;
    const double inv_z = 1.0 / z;
    const double u = k.fx * px * inv_z + k.cx, v = k.fy * py * inv_z + k.cy;
    const bool in = (z > 0) & (u >= -0.5) & (u < k.max_u) & (v >= -0.5) & (v < k.max_v);
    // u, v >= -0.5 inside, so truncation rounds to the nearest pixel; outside lanes
    // convert 0 (an out-of-range double to int would be undefined).
    const int x = int((in ? u : 0.0) + 0.5), y = int((in ? v : 0.0) + 0.5);
    pixel[l] = in ? y * k.width_px + x : k.sentinel;
    sdf[l] = double(k.depth[pixel[l]]) - z;  // -inf where no data
    any |= sdf[l] >= -k.trunc_m;
  }
  if (!any) return 0;
  unsigned near_lanes = 0;
  for (int l = 0; l < n; ++l) {
    const bool observed_here = sdf[l] >= -k.trunc_m;
    const bool near = sdf[l] < k.trunc_m;
    const float observed = near ? float(sdf[l]) : k.trunc_f;
    const float w_old = w[l], w_new = w_old + 1.0f;
    const float old = t[l];
    // An increment, so that free space seen as free space (observed == tsdf ==
    // truncation, most voxels) stays exactly +truncation.
    const float updated = old + (observed - old) / w_new;
    t[l] = (observed_here & (observed != old)) ? updated : old;
    w[l] = observed_here ? std::min(w_new, k.cap) : w_old;
    near_lanes |= unsigned(observed_here & near) << l;
  }
  return near_lanes;
}

#if SKELSEG_FUSION_AVX2
// fuse_row_scalar for a full row of 8 lanes in AVX2, the same IEEE operations in the same
// order (no FMA), so it gives the same bits; used when the CPU has AVX2.
__attribute__((target("avx2"))) unsigned fuse_row8_avx2(const RowKernel& k, float* t, float* w,
                                                       int* pixel) {
  static_assert(kBlock == 8, "the AVX2 row kernel handles 8 lanes");
  __m128 observed_f[2];
  __m256d sdf[2];
  int obs_bits = 0, near_bits = 0;
  for (int h = 0; h < 2; ++h) {
    const double base = double(k.lo_x + 4 * h);
    const __m256d fi = _mm256_add_pd(_mm256_set1_pd(base), _mm256_set_pd(3, 2, 1, 0));
    const __m256d px = _mm256_add_pd(_mm256_set1_pd(k.rx), _mm256_mul_pd(fi, _mm256_set1_pd(k.dix)));
    const __m256d py = _mm256_add_pd(_mm256_set1_pd(k.ry), _mm256_mul_pd(fi, _mm256_set1_pd(k.diy)));
    const __m256d z = _mm256_add_pd(_mm256_set1_pd(k.rz), _mm256_mul_pd(fi, _mm256_set1_pd(k.diz)));
    const __m256d inv_z = _mm256_div_pd(_mm256_set1_pd(1.0), z);
    const __m256d u = _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(k.fx), px), inv_z),
                                    _mm256_set1_pd(k.cx));
    const __m256d v = _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(k.fy), py), inv_z),
                                    _mm256_set1_pd(k.cy));
    const __m256d half = _mm256_set1_pd(-0.5);
    __m256d in = _mm256_cmp_pd(z, _mm256_setzero_pd(), _CMP_GT_OQ);
    in = _mm256_and_pd(in, _mm256_cmp_pd(u, half, _CMP_GE_OQ));
    in = _mm256_and_pd(in, _mm256_cmp_pd(u, _mm256_set1_pd(k.max_u), _CMP_LT_OQ));
    in = _mm256_and_pd(in, _mm256_cmp_pd(v, half, _CMP_GE_OQ));
    in = _mm256_and_pd(in, _mm256_cmp_pd(v, _mm256_set1_pd(k.max_v), _CMP_LT_OQ));
    const __m256d plus_half = _mm256_set1_pd(0.5);
    const __m128i x = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_and_pd(in, u), plus_half));
    const __m128i y = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_and_pd(in, v), plus_half));
    // The 64-bit lane masks, narrowed to 32-bit lanes.
    const __m128i in32 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
        _mm256_castpd_si256(in), _mm256_set_epi32(7, 5, 3, 1, 6, 4, 2, 0)));
    const __m128i pix = _mm_blendv_epi8(
        _mm_set1_epi32(k.sentinel),
        _mm_add_epi32(_mm_mullo_epi32(y, _mm_set1_epi32(k.width_px)), x), in32);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(pixel + 4 * h), pix);
    const __m256d d = _mm256_cvtps_pd(_mm_i32gather_ps(k.depth, pix, 4));
    sdf[h] = _mm256_sub_pd(d, z);
    const __m256d obs = _mm256_cmp_pd(sdf[h], _mm256_set1_pd(-k.trunc_m), _CMP_GE_OQ);
    const __m256d near = _mm256_cmp_pd(sdf[h], _mm256_set1_pd(k.trunc_m), _CMP_LT_OQ);
    obs_bits |= _mm256_movemask_pd(obs) << (4 * h);
    near_bits |= _mm256_movemask_pd(_mm256_and_pd(obs, near)) << (4 * h);
    // observed = near ? float(sdf) : trunc_f
    observed_f[h] = _mm_blendv_ps(_mm_set1_ps(k.trunc_f), _mm256_cvtpd_ps(sdf[h]),
                                  _mm_castsi128_ps(_mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
                                      _mm256_castpd_si256(near), _mm256_set_epi32(7, 5, 3, 1, 6, 4, 2, 0)))));
  }
  if (!obs_bits) return 0;
  const __m256i bit = _mm256_set_epi32(128, 64, 32, 16, 8, 4, 2, 1);
  const __m256 obs = _mm256_castsi256_ps(
      _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(obs_bits), bit), bit));
  const __m256 observed = _mm256_set_m128(observed_f[1], observed_f[0]);
  const __m256 w_old = _mm256_loadu_ps(w), old = _mm256_loadu_ps(t);
  const __m256 w_new = _mm256_add_ps(w_old, _mm256_set1_ps(1.0f));
  const __m256 updated = _mm256_add_ps(old, _mm256_div_ps(_mm256_sub_ps(observed, old), w_new));
  const __m256 change = _mm256_and_ps(obs, _mm256_cmp_ps(observed, old, _CMP_NEQ_UQ));
  _mm256_storeu_ps(t, _mm256_blendv_ps(old, updated, change));
  // std::min(w_new, cap) is (cap < w_new ? cap : w_new): _mm256_min_ps(cap, w_new).
  _mm256_storeu_ps(w, _mm256_blendv_ps(w_old, _mm256_min_ps(_mm256_set1_ps(k.cap), w_new), obs));
  return unsigned(near_bits);
}

bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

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
          float* const t = tsdf_out + row_index;
          float* const w = weight_out + row_index;
          for (int i = lo.x(); i < hi.x(); ++i) {  // a select, not a branch: vectorises
            const float w_new = w[i] + 1.0f;
            w[i] = std::min(w_new, cap);
            const float old = t[i];
            t[i] = old != trunc_f ? old + (trunc_f - old) / w_new : old;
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
    // Colour of voxel v (index (i, j, k)) from the observation at depth pixel (x, y), which
    // lies within truncation of the voxel: the rarer near-surface case, kept scalar.
    auto fuse_color = [&](size_t v, int x, int y, int i, int j, int k) {
      if (no_color && no_color[size_t(y) * depth_width + x]) return;
      if (!registered) {
        const Eigen::Vector3d q = to_color.row(j, k) + double(i) * to_color.di;
        if (color_pinhole ? !color_cam.pixel(q, &x, &y) : !model_pixel(color_intrinsics, q, &x, &y))
          return;
      }
      const uint8_t* rgb = color_pixels + size_t(y) * color_step + size_t(x) * 3;
      uint8_t* out = color + 3 * v;
      const float cw = color_weight[v], cw_new = cw + 1.0f;
      for (int c = 0; c < 3; ++c)
        out[c] = uint8_t((float(out[c]) * cw + float(rgb[c])) / cw_new + 0.5f);
      color_weight[v] = std::min(cw_new, cap);
    };
    if (depth_pinhole) {
      // The fast path: rows of up to kBlock voxels along x through the row kernels, then
      // colour for the lanes observed near the surface (the rarer case, scalar).
      const int n = hi.x() - lo.x();
#if SKELSEG_FUSION_AVX2
      const bool avx2 = n == kBlock && cpu_has_avx2();
#endif
      RowKernel kernel{0, 0, 0, di.x(), di.y(), di.z(), fx, fy, cx, cy, max_u, max_v, trunc_m,
                       trunc_f, cap, lo.x(), depth.width, int(depth.sentinel()), depth_in};
      int pixel[kBlock];
      for (int k = lo.z(); k < hi.z(); ++k) {
        for (int j = lo.y(); j < hi.y(); ++j) {
          const Eigen::Vector3d row = to_camera.row(j, k);
          kernel.rx = row.x(), kernel.ry = row.y(), kernel.rz = row.z();
          const size_t first = grid.index(lo.x(), j, k);
          unsigned near_lanes;
#if SKELSEG_FUSION_AVX2
          if (avx2)
            near_lanes = fuse_row8_avx2(kernel, tsdf_out + first, weight_out + first, pixel);
          else
#endif
            near_lanes = fuse_row_scalar(kernel, n, tsdf_out + first, weight_out + first, pixel);
          // Only an observation near the surface sees this voxel's colour: in free space
          // the pixel shows a surface farther than truncation (at a silhouette, the floor).
          if (!use_color) continue;
          for (int l = 0; near_lanes; ++l, near_lanes >>= 1)
            if (near_lanes & 1)
              fuse_color(first + l, pixel[l] % depth.width, pixel[l] / depth.width, lo.x() + l, j, k);
        }
      }
      return;
    }
    // The distorted-camera path: the camera model's projection voxel by voxel.
    for (int k = lo.z(); k < hi.z(); ++k) {
      for (int j = lo.y(); j < hi.y(); ++j) {
        const Eigen::Vector3d row = to_camera.row(j, k);
        const size_t row_index = grid.index(0, j, k);
        for (int i = lo.x(); i < hi.x(); ++i) {
          const double px = row.x() + double(i) * di.x(), py = row.y() + double(i) * di.y(),
                       pz = row.z() + double(i) * di.z();
          int x, y;
          if (!model_pixel(depth_intrinsics, Eigen::Vector3d(px, py, pz), &x, &y)) continue;
          const double sdf = double(depth_in[size_t(y) * depth_width + x]) - pz;
          if (sdf < -trunc_m) continue;  // also no data (-inf)
          const size_t v = row_index + i;
          const float w = weight_out[v];
          const float w_new = w + 1.0f;
          weight_out[v] = std::min(w_new, cap);
          const float observed = sdf < trunc_m ? float(sdf) : trunc_f;
          const float old = tsdf_out[v];
          if (observed != old) tsdf_out[v] = old + (observed - old) / w_new;
          if (use_color && sdf < trunc_m) fuse_color(v, x, y, i, j, k);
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
