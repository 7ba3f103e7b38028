// Fusion against an analytic scene: a 6 cm sphere on a plane seen from a ring of cameras.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "skelseg/core/error.h"
#include "skelseg/fusion/integrate_frame.h"
#include "support/sphere_scene.h"

namespace skelseg {
namespace {

using testing::SphereScene;

// The paper's volume: a 0.25 m cube at 128^3, here around the sphere.
VolumeGrid paper_grid(int resolution = 128) {
  VolumeGrid grid;
  grid.grid_to_world.translation() = Eigen::Vector3d(-0.125, -0.125, -0.04);
  grid.voxel_size = 0.25 / resolution;
  grid.dims = Eigen::Vector3i::Constant(resolution);
  return grid;
}

// A grid rotated about a skew axis, centred on the sphere.
VolumeGrid tilted_grid(const SphereScene& scene, Eigen::Vector3i dims, double voxel_size) {
  VolumeGrid grid;
  grid.voxel_size = voxel_size;
  grid.dims = dims;
  const Eigen::Vector3d half = dims.cast<double>() * voxel_size / 2;
  grid.grid_to_world = Eigen::Translation3d(scene.centre) *
                       Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 0.5).normalized()) *
                       Eigen::Translation3d(-half);
  return grid;
}

struct Rig {
  Intrinsics depth = testing::vga_intrinsics();
  Intrinsics color = testing::vga_intrinsics();
  Eigen::Isometry3d depth_to_color = Eigen::Isometry3d::Identity();
};

TsdfVolume fuse(const SphereScene& scene, const VolumeGrid& grid,
                const std::vector<Eigen::Isometry3d>& poses, const FuseOptions& options,
                const Rig& rig = {}, double noise = 0.0) {
  TsdfVolume volume = make_volume(grid, options);
  for (size_t f = 0; f < poses.size(); ++f) {
    cv::Mat rgb;
    const Eigen::Isometry3d color_pose = poses[f] * rig.depth_to_color.inverse();
    const cv::Mat depth = testing::render_depth(scene, rig.depth, poses[f], nullptr, noise, 7 + f);
    testing::render_depth(scene, rig.color, color_pose, &rgb);
    integrate_frame(volume, depth, rig.depth, poses[f], rgb, rig.color, rig.depth_to_color, options);
  }
  return volume;
}

// World positions where tsdf changes sign along a grid edge between two observed voxels,
// by linear interpolation.
std::vector<Eigen::Vector3d> zero_crossings(const TsdfVolume& v) {
  std::vector<Eigen::Vector3d> points;
  const VolumeGrid& g = v.grid;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const size_t a = g.index(i, j, k);
        if (v.weight[a] <= 0) continue;
        const Eigen::Vector3i here(i, j, k);
        for (int axis = 0; axis < 3; ++axis) {
          Eigen::Vector3i next = here;
          next[axis] += 1;
          if (next[axis] >= g.dims[axis]) continue;
          const size_t b = g.index(next.x(), next.y(), next.z());
          if (v.weight[b] <= 0) continue;
          const double ta = v.tsdf[a], tb = v.tsdf[b];
          if ((ta > 0) == (tb > 0)) continue;
          const double s = ta / (ta - tb);
          points.push_back((1 - s) * g.voxel_center_world(i, j, k) +
                           s * g.voxel_center_world(next.x(), next.y(), next.z()));
        }
      }
  return points;
}

struct SurfaceError {
  size_t count = 0;
  double mean = 0, max = 0;  // in voxels
};

// Distance of the crossings near the sphere (above the contact region) to the sphere.
SurfaceError sphere_error(const TsdfVolume& v, const SphereScene& scene) {
  SurfaceError e;
  for (const Eigen::Vector3d& p : zero_crossings(v)) {
    if (p.z() < 0.02 || (p - scene.centre).norm() > scene.radius + 0.02) continue;
    const double d = std::abs((p - scene.centre).norm() - scene.radius) / v.grid.voxel_size;
    e.mean += d, e.max = std::max(e.max, d), ++e.count;
  }
  if (e.count) e.mean /= e.count;
  return e;
}

class SphereFusion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    volume_ = new TsdfVolume(fuse(SphereScene{}, paper_grid(), testing::ring_cameras(16), FuseOptions{}));
  }
  static void TearDownTestSuite() { delete volume_; }
  static TsdfVolume* volume_;
  SphereScene scene_;
};
TsdfVolume* SphereFusion::volume_ = nullptr;

TEST_F(SphereFusion, ZeroLevelSetLiesOnTheAnalyticSphere) {
  const SurfaceError e = sphere_error(*volume_, scene_);
  // 4 pi r^2 / voxel^2 is ~12000 surface voxels; most of the upper part is seen.
  EXPECT_GT(e.count, 8000u);
  EXPECT_LT(e.mean, 1.0);
  // Exact depths: the residual comes from nearest-pixel sampling and the projective
  // (not Euclidean) distance, both far below a voxel.
  EXPECT_LT(e.mean, 0.15);
  EXPECT_LT(e.max, 0.75);
}

TEST_F(SphereFusion, ZeroLevelSetLiesOnTheAnalyticPlane) {
  size_t count = 0;
  double worst = 0;
  for (const Eigen::Vector3d& p : zero_crossings(*volume_)) {
    if (Eigen::Vector2d(p.x(), p.y()).norm() < scene_.radius + 0.03) continue;
    worst = std::max(worst, std::abs(p.z()) / volume_->grid.voxel_size), ++count;
  }
  EXPECT_GT(count, 5000u);
  EXPECT_LT(worst, 0.2);
}

TEST_F(SphereFusion, FreeSpaceIsPositiveAndJustInsideIsNegative) {
  const TsdfVolume& v = *volume_;
  const VolumeGrid& g = v.grid;
  size_t outside = 0, inside = 0, observed_inside = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3d p = g.voxel_center_world(i, j, k);
        const size_t idx = g.index(i, j, k);
        if (p.z() < 0.03) continue;  // away from the plane and the contact
        const double s = ((p - scene_.centre).norm() - scene_.radius) / g.voxel_size;
        if (v.weight[idx] <= 0) continue;
        if (s > 1.5 && s < 15) {
          ++outside;
          EXPECT_GT(v.tsdf[idx], 0.0f) << i << " " << j << " " << k;
          if (s > 5) {
            EXPECT_EQ(v.tsdf[idx], v.truncation) << i << " " << j << " " << k;
          }
        } else if (s < -1.5 && s > -3) {
          ++inside;
          EXPECT_LT(v.tsdf[idx], 0.0f) << i << " " << j << " " << k;
        }
        if (s < -6) ++observed_inside;  // deeper than truncation: never observed
      }
  EXPECT_GT(outside, 50000u);
  EXPECT_GT(inside, 3000u);
  EXPECT_EQ(observed_inside, 0u);
  // Unobserved voxels keep their initial state.
  for (size_t idx = 0; idx < g.count(); ++idx)
    if (v.weight[idx] == 0) {
      ASSERT_EQ(v.tsdf[idx], v.truncation);
      ASSERT_EQ(v.color[3 * idx] + v.color[3 * idx + 1] + v.color[3 * idx + 2], 0);
      ASSERT_EQ(v.color_weight[idx], 0.0f);
    }
  // Weights: 16 frames, at most one observation each.
  EXPECT_EQ(*std::max_element(v.weight.begin(), v.weight.end()), 16.0f);
}

// Fraction of near-surface sphere voxels whose colour is the rendered one (within 10).
double colour_agreement(const TsdfVolume& v, const SphereScene& scene) {
  const VolumeGrid& g = v.grid;
  size_t checked = 0, good = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const size_t idx = g.index(i, j, k);
        const Eigen::Vector3d p = g.voxel_center_world(i, j, k);
        if (v.color_weight[idx] < 4 || std::abs(v.tsdf[idx]) > 0.5 * g.voxel_size) continue;
        if (p.z() < 0.04 || std::abs(p.x() - scene.centre.x()) < 0.01) continue;
        if ((p - scene.centre).norm() > scene.radius + 0.01) continue;
        const cv::Vec3b want = p.x() > scene.centre.x() ? scene.red : scene.blue;
        const uint8_t* got = &v.color[3 * idx];
        int err = 0;
        for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(int(got[c]) - int(want[c])));
        ++checked;
        good += err <= 10;
      }
  EXPECT_GT(checked, 500u);
  return checked ? double(good) / checked : 0.0;
}

TEST_F(SphereFusion, SurfaceColourMatchesTheRenderedColour) {
  // Grazing views may see the plane behind a voxel on the silhouette; nearly all agree.
  EXPECT_GT(colour_agreement(*volume_, scene_), 0.97);
}

TEST(IntegrateFrame, SeparateColourCameraWithDistortion) {
  SphereScene scene;
  Rig rig;
  rig.depth.distortion = {0.08, -0.05, 0.001, -0.0005, 0.0};
  rig.color.width = 480, rig.color.height = 360, rig.color.fx = 430, rig.color.fy = 430;
  rig.color.cx = 240.2, rig.color.cy = 179.7;
  rig.color.distortion = {-0.1, 0.02, 0.0, 0.0, 0.0};
  rig.depth_to_color = Eigen::Translation3d(-0.025, 0.002, 0.001) *
                       Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY());
  const TsdfVolume v = fuse(scene, paper_grid(96), testing::ring_cameras(10), FuseOptions{}, rig);
  const SurfaceError e = sphere_error(v, scene);
  EXPECT_GT(e.count, 4000u);
  EXPECT_LT(e.mean, 0.15);
  EXPECT_GT(colour_agreement(v, scene), 0.95);
}

TEST(IntegrateFrame, NoisyDepthStillWithinOneVoxel) {
  SphereScene scene;
  const TsdfVolume v = fuse(scene, paper_grid(), testing::ring_cameras(24), FuseOptions{}, {},
                            /*noise=*/0.001);
  const SurfaceError e = sphere_error(v, scene);
  EXPECT_GT(e.count, 8000u);
  EXPECT_LT(e.mean, 1.0);
  // 1 mm noise (half a voxel) averaged over the views that see a point.
  EXPECT_LT(e.mean, 0.25);
}

TEST(IntegrateFrame, TiltedGridGivesTheSameSurface) {
  SphereScene scene;
  const VolumeGrid grid = tilted_grid(scene, Eigen::Vector3i(100, 90, 110), 0.25 / 128);
  const TsdfVolume v = fuse(scene, grid, testing::ring_cameras(16), FuseOptions{});
  const SurfaceError e = sphere_error(v, scene);
  EXPECT_GT(e.count, 8000u);
  EXPECT_LT(e.mean, 0.15);
  EXPECT_LT(e.max, 0.75);
}

TEST(IntegrateFrame, IdenticalForOneAndTwoThreadsAndAnyGrain) {
  SphereScene scene;
  const auto poses = testing::ring_cameras(4);
  const VolumeGrid grid = tilted_grid(scene, Eigen::Vector3i(70, 61, 83), 0.003);
  auto run = [&](int threads, int grain) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    FuseOptions options;
    options.grain = grain;
    return fuse(scene, grid, poses, options);
  };
  const TsdfVolume one = run(1, 0), two = run(2, 0), two_grain = run(2, 3);
  for (const TsdfVolume* other : {&two, &two_grain}) {
    ASSERT_EQ(0, std::memcmp(one.tsdf.data(), other->tsdf.data(), one.tsdf.size() * sizeof(float)));
    ASSERT_EQ(0, std::memcmp(one.weight.data(), other->weight.data(), one.weight.size() * sizeof(float)));
    ASSERT_EQ(one.color, other->color);
    ASSERT_EQ(one.color_weight, other->color_weight);
  }
}

// The silhouette rule by its definition: an edge pixel (valid, with a 4-neighbour invalid or
// more than truncation away) within color_silhouette_margin pixels (Chebyshev).
bool near_silhouette(const cv::Mat& depth, const FuseOptions& o, float trunc, int x0, int y0) {
  auto valid = [&](int x, int y) {
    const float d = depth.at<float>(y, x);
    return d >= o.min_depth && d <= o.max_depth;
  };
  const int m = o.color_silhouette_margin;
  for (int y = std::max(0, y0 - m); y <= std::min(depth.rows - 1, y0 + m); ++y)
    for (int x = std::max(0, x0 - m); x <= std::min(depth.cols - 1, x0 + m); ++x) {
      if (!valid(x, y)) continue;
      const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= depth.cols || n[1] >= depth.rows) continue;
        if (!valid(n[0], n[1]) || std::abs(depth.at<float>(n[1], n[0]) - depth.at<float>(y, x)) > trunc)
          return true;
      }
    }
  return false;
}

// The definition, voxel by voxel, with the camera model's own projection.
void reference_integrate(TsdfVolume& v, const cv::Mat& depth, const Intrinsics& din,
                         const Eigen::Isometry3d& camera_to_world, const cv::Mat& rgb,
                         const Intrinsics& cin, const Eigen::Isometry3d& depth_to_color,
                         const FuseOptions& o) {
  const VolumeGrid& g = v.grid;
  const Eigen::Isometry3d world_to_camera = camera_to_world.inverse();
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3d p = world_to_camera * g.voxel_center_world(i, j, k);
        Eigen::Vector2d px;
        if (!din.project(p, &px) || !din.contains(px)) continue;
        const float d = depth.at<float>(int(std::floor(px.y() + 0.5)), int(std::floor(px.x() + 0.5)));
        if (!(d >= o.min_depth && d <= o.max_depth)) continue;
        const double sdf = double(d) - p.z();
        if (sdf < -double(v.truncation)) continue;
        const size_t idx = g.index(i, j, k);
        const float w = v.weight[idx], w_new = w + 1;
        const float observed = float(std::min(sdf, double(v.truncation)));
        if (observed != v.tsdf[idx]) v.tsdf[idx] += (observed - v.tsdf[idx]) / w_new;
        v.weight[idx] = std::min(w_new, o.max_weight);
        Eigen::Vector2d cpx;
        if (rgb.empty() || sdf >= double(v.truncation)) continue;
        if (o.color_silhouette_margin >= 0 && near_silhouette(depth, o, v.truncation, int(std::floor(px.x() + 0.5)),
                                                             int(std::floor(px.y() + 0.5))))
          continue;
        if (!cin.project(depth_to_color * p, &cpx) || !cin.contains(cpx)) continue;
        const cv::Vec3b c = rgb.at<cv::Vec3b>(int(std::floor(cpx.y() + 0.5)), int(std::floor(cpx.x() + 0.5)));
        const float cw = v.color_weight[idx], cw_new = cw + 1;
        for (int ch = 0; ch < 3; ++ch)
          v.color[3 * idx + ch] = uint8_t((float(v.color[3 * idx + ch]) * cw + float(c[ch])) / cw_new + 0.5f);
        v.color_weight[idx] = std::min(cw_new, o.max_weight);
      }
}

void expect_same_as_reference(const Rig& rig, const VolumeGrid& grid, double max_depth,
                              int silhouette_margin = 2) {
  SphereScene scene;
  FuseOptions options;
  options.color_silhouette_margin = silhouette_margin;
  options.max_depth = max_depth;
  options.max_weight = 3;  // exercise the cap
  TsdfVolume fast = make_volume(grid, options), slow = make_volume(grid, options);
  auto poses = testing::ring_cameras(5);
  poses.push_back(testing::look_at({0.02, 0.01, 0.09}, {0.3, 0.2, 0.0}));  // inside the volume
  poses.push_back(testing::look_at({0.0, -0.3, 0.02}, {0.0, 0.0, 0.06}));  // low, grazing
  for (size_t f = 0; f < poses.size(); ++f) {
    cv::Mat rgb;
    cv::Mat depth = testing::render_depth(scene, rig.depth, poses[f], nullptr, 0.0005, 3 + f);
    depth.at<float>(100, 100) = std::numeric_limits<float>::quiet_NaN();
    testing::render_depth(scene, rig.color, poses[f] * rig.depth_to_color.inverse(), &rgb);
    integrate_frame(fast, depth, rig.depth, poses[f], rgb, rig.color, rig.depth_to_color, options);
    reference_integrate(slow, depth, rig.depth, poses[f], rgb, rig.color, rig.depth_to_color, options);
  }
  size_t observed = 0;
  for (size_t i = 0; i < grid.count(); ++i) {
    ASSERT_EQ(fast.weight[i], slow.weight[i]) << i;
    ASSERT_EQ(fast.color_weight[i], slow.color_weight[i]) << i;
    ASSERT_NEAR(fast.tsdf[i], slow.tsdf[i], 1e-7) << i;
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(fast.color[3 * i + c], slow.color[3 * i + c], 1) << i;
    observed += fast.weight[i] > 0;
  }
  EXPECT_GT(observed, grid.count() / 10);
}

TEST(IntegrateFrame, SameAsBruteForceReferenceRegistered) {
  SphereScene scene;
  expect_same_as_reference(Rig{}, tilted_grid(scene, Eigen::Vector3i(61, 53, 47), 0.004), 0.6, 3);
}

TEST(IntegrateFrame, SameAsBruteForceReferenceSeparateColourCamera) {
  SphereScene scene;
  Rig rig;
  rig.color.width = 320, rig.color.height = 240, rig.color.fx = 290, rig.color.fy = 285;
  rig.color.cx = 160, rig.color.cy = 120;
  rig.depth_to_color = Eigen::Translation3d(-0.025, 0, 0) * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX());
  expect_same_as_reference(rig, tilted_grid(scene, Eigen::Vector3i(40, 64, 41), 0.005), 4.0);
}

TEST(IntegrateFrame, SameAsBruteForceReferenceWithDistortion) {
  SphereScene scene;
  Rig rig;
  rig.depth.width = 320, rig.depth.height = 240, rig.depth.fx = 285, rig.depth.fy = 285;
  rig.depth.cx = 159.5, rig.depth.cy = 119.5;
  rig.depth.distortion = {0.1, -0.02, 0.001, 0.002, 0.01};
  rig.color = rig.depth;
  expect_same_as_reference(rig, paper_grid(40), 4.0, /*silhouette_margin=*/-1);
}

TEST(IntegrateFrame, EmptyDepthChangesNothing) {
  const VolumeGrid grid = paper_grid(32);
  TsdfVolume v = make_volume(grid, FuseOptions{});
  const TsdfVolume before = v;
  const Intrinsics in = testing::vga_intrinsics();
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0));
  depth.at<float>(10, 10) = 100.0f;  // beyond max_depth: ignored
  integrate_frame(v, depth, in, testing::ring_cameras(1)[0], cv::Mat(), in,
                  Eigen::Isometry3d::Identity(), FuseOptions{});
  EXPECT_EQ(v.tsdf, before.tsdf);
  EXPECT_EQ(v.weight, before.weight);
  EXPECT_FLOAT_EQ(v.truncation, float(4 * grid.voxel_size));
}

TEST(IntegrateFrame, BadImagesAndOptionsAreInputErrors) {
  TsdfVolume v = make_volume(paper_grid(16), FuseOptions{});
  const Intrinsics in = testing::vga_intrinsics();
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  EXPECT_THROW(integrate_frame(v, cv::Mat(480, 640, CV_16UC1), in, id, cv::Mat(), in, id, {}), InputError);
  EXPECT_THROW(integrate_frame(v, cv::Mat(240, 320, CV_32FC1), in, id, cv::Mat(), in, id, {}), InputError);
  EXPECT_THROW(integrate_frame(v, cv::Mat(480, 640, CV_32FC1, cv::Scalar(1)), in, id,
                               cv::Mat(480, 640, CV_8UC1), in, id, {}),
               InputError);
  FuseOptions bad;
  bad.truncation_voxels = -1;
  EXPECT_THROW(make_volume(paper_grid(16), bad), InputError);
  bad = FuseOptions{};
  bad.max_depth = 0.01;
  EXPECT_THROW(bad.check(), InputError);
}

}  // namespace
}  // namespace skelseg
