// Fusion against truth: the fused zero level set of synthetic scans (with sensor noise)
// lies within one voxel of the true surface (toy or ground slab) on average, for both
// toys and a tilted world frame; and `skelseg fuse` on REAL RGB-D frames (a 7-Scenes
// style sample) gives a volume that agrees with the sensor's own depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "skelseg/fusion/choose_volume_grid.h"
#include "skelseg/fusion/fuse_tsdf.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/fusion/tsdf_vdb.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

// Zero crossings of the fused TSDF: along every grid edge between two observed voxels
// (weight > 0) inside the band (|tsdf| < truncation) whose values have opposite signs,
// the point where the linear interpolation of tsdf is zero (world, m).
std::vector<Eigen::Vector3d> zero_crossings(const TsdfVolume& v) {
  std::vector<Eigen::Vector3d> points;
  const VolumeGrid& g = v.grid;
  auto usable = [&](size_t i) { return v.weight[i] > 0 && std::abs(v.tsdf[i]) < v.truncation; };
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        size_t a = g.index(i, j, k);
        if (!usable(a)) continue;
        const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (const auto& s : step) {
          int i2 = i + s[0], j2 = j + s[1], k2 = k + s[2];
          if (i2 >= g.dims.x() || j2 >= g.dims.y() || k2 >= g.dims.z()) continue;
          size_t b = g.index(i2, j2, k2);
          if (!usable(b)) continue;
          float ta = v.tsdf[a], tb = v.tsdf[b];
          if ((ta < 0) == (tb < 0)) continue;
          double t = ta / double(ta - tb);
          points.push_back(g.voxel_center_world(i, j, k) +
                           t * (g.voxel_center_world(i2, j2, k2) - g.voxel_center_world(i, j, k)));
        }
      }
  return points;
}

struct TruthCase {
  const char* name;
  const char* toy;
  double tilt_deg;
};

void PrintTo(const TruthCase& c, std::ostream* os) { *os << c.name; }

class FuseTruth : public ::testing::TestWithParam<TruthCase> {};

TEST_P(FuseTruth, ZeroLevelSetWithinOneVoxelOfTruth) {
  const TruthCase c = GetParam();
  ScratchDir dir(std::string("fuse-truth-") + c.name);
  SynthOptions o;
  o.toy = c.toy;
  o.tilt_deg = c.tilt_deg;
  o.cameras = 36;
  o.rings = 3;
  o.width = 320;
  o.height = 240;
  o.noise = true;
  auto t0 = std::chrono::steady_clock::now();
  SynthResult synth = synth_scan(o, dir / "scan");
  auto t1 = std::chrono::steady_clock::now();

  Scan scan = read_scan(synth.scan_dir);
  ASSERT_TRUE(scan.volume.has_value());
  nlohmann::json fusion = default_fusion_options();
  fusion.update(default_world_volume_options());
  VolumeGrid grid = volume_grid_from_json(fusion, scan);  // the scan's hint, as `skelseg fuse` does
  TsdfVolume volume = fuse_tsdf(scan, grid, fuse_options_from_json(fusion));
  auto t2 = std::chrono::steady_clock::now();

  Truth truth = read_truth(synth.truth);
  std::vector<Eigen::Vector3d> crossings = zero_crossings(volume);
  ASSERT_GT(crossings.size(), 5000u);
  std::vector<double> dist;
  dist.reserve(crossings.size());
  size_t near_toy = 0;
  for (const auto& p : crossings) {
    double toy = std::abs(truth.distance_to_surface(p)), slab = std::abs(truth.distance_to_slab(p));
    if (toy <= slab) ++near_toy;
    dist.push_back(std::min(toy, slab));
  }
  double mean = 0;
  for (double d : dist) mean += d;
  mean /= dist.size();
  std::sort(dist.begin(), dist.end());
  const double voxel = grid.voxel_size;
  const double median = dist[dist.size() / 2], p95 = dist[dist.size() * 95 / 100];

  // Coverage, the other direction: the truth's surface samples that the cameras can see
  // (not the underside resting on the slab) have a crossing nearby. Sampled, for speed.
  std::vector<char> near(grid.count(), 0);
  for (const auto& p : crossings) {
    Eigen::Vector3d q = grid.world_to_voxel(p);
    int i = int(std::lround(q.x())), j = int(std::lround(q.y())), k = int(std::lround(q.z()));
    for (int dk = -2; dk <= 2; ++dk)
      for (int dj = -2; dj <= 2; ++dj)
        for (int di = -2; di <= 2; ++di) {
          int a = i + di, b = j + dj, cc = k + dk;
          if (a >= 0 && b >= 0 && cc >= 0 && a < grid.dims.x() && b < grid.dims.y() && cc < grid.dims.z())
            near[grid.index(a, b, cc)] = 1;
        }
  }
  size_t samples = 0, covered = 0;
  const double ground_clearance = 3 * voxel;  // samples this close to the slab may be hidden under the toy
  for (size_t s = 0; s < truth.surface_points.size(); s += 7) {
    Eigen::Vector3d p = truth.surface_points[s].cast<double>();
    if (truth.distance_to_slab(p) < ground_clearance) continue;
    Eigen::Vector3d q = grid.world_to_voxel(p);
    int i = int(std::lround(q.x())), j = int(std::lround(q.y())), k = int(std::lround(q.z()));
    if (i < 0 || j < 0 || k < 0 || i >= grid.dims.x() || j >= grid.dims.y() || k >= grid.dims.z()) continue;
    ++samples;
    covered += near[grid.index(i, j, k)];
  }
  const double coverage = samples ? double(covered) / samples : 0;

  std::printf("[ truth    ] %s: %zu crossings (%.0f%% nearer the toy), distance to truth mean %.3f voxel "
              "(%.2f mm), median %.3f, p95 %.3f voxel; %.1f%% of %zu visible truth samples within 2 voxels "
              "of a crossing; synth %.2f s, fuse %.2f s\n",
              c.name, crossings.size(), 100.0 * near_toy / crossings.size(), mean / voxel, mean * 1e3,
              median / voxel, p95 / voxel, 100 * coverage, samples,
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  EXPECT_LT(mean, voxel) << "mean distance of the zero level set to the truth, the issue's acceptance check";
  EXPECT_LT(median, 0.5 * voxel);
  EXPECT_GT(double(near_toy) / crossings.size(), 0.2) << "the toy itself must be in the surface, not just the slab";
  EXPECT_GT(coverage, 0.85);
}

INSTANTIATE_TEST_SUITE_P(Toys, FuseTruth,
                         ::testing::Values(TruthCase{"humanoid", "humanoid", 20.0},
                                           TruthCase{"quadruped", "quadruped", 20.0},
                                           TruthCase{"humanoid_tilt30", "humanoid", 30.0}),
                         [](const ::testing::TestParamInfo<TruthCase>& info) { return std::string(info.param.name); });

// --- Real frames -------------------------------------------------------------------

TEST(FuseRealFrames, AgreesWithTheSensorsDepth) {
  const fs::path sample = shared_dir() / "external" / "rgbd" / "tsdf-fusion-sample";
  if (!fs::is_directory(sample)) GTEST_SKIP() << "real RGB-D sample not found at " << sample;
  ScratchDir dir("fuse-real");
  const double size = 0.6;
  const int resolution = 128;
  write_text(dir / "config.json", nlohmann::json{{"fusion",
                                                  {{"volume",
                                                    {{"use_scan_hint", false},
                                                     {"size_m", size},
                                                     {"resolution", resolution},
                                                     {"origin", nlohmann::json::array()}}}}}}
                                      .dump());
  const fs::path vdb = dir / "real.vdb";
  auto t0 = std::chrono::steady_clock::now();
  auto r = run_skelseg({"fuse", "--scan", sample.string(), "--out", vdb.string(), "--config",
                        (dir / "config.json").string()});
  double fuse_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::is_regular_file(vdb));

  if (fs::exists("/usr/bin/vdb_print")) {
    auto p = run_shell("/usr/bin/vdb_print '" + vdb.string() + "'");
    EXPECT_EQ(p.exit_code, 0) << p.output;
    for (const char* g : {"tsdf", "weight", "color", "color_weight"})
      EXPECT_NE(p.output.find(g), std::string::npos) << g << " missing from vdb_print: " << p.output;
  } else {
    std::printf("[ note     ] /usr/bin/vdb_print not installed; grid listing not checked\n");
  }

  TsdfVolume v = read_tsdf_vdb(vdb);
  const VolumeGrid& g = v.grid;
  ASSERT_EQ(g.dims, Eigen::Vector3i::Constant(resolution));
  ASSERT_NEAR(g.voxel_size, size / resolution, 1e-12);
  size_t observed = 0, surface = 0;
  for (size_t i = 0; i < g.count(); ++i) {
    if (v.weight[i] <= 0) continue;
    ++observed;
    if (std::abs(v.tsdf[i]) < v.truncation) ++surface;
  }

  // Zero crossings of the fused TSDF, kept per voxel (the interpolated point on one of its
  // edges) so that nearest-crossing queries only look at a small neighbourhood.
  const float none = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> crossing(g.count(), Eigen::Vector3f::Constant(none));
  auto usable = [&](size_t i) { return v.weight[i] > 0 && std::abs(v.tsdf[i]) < v.truncation; };
  size_t crossing_voxels = 0;
  for (int k = 0; k + 1 < g.dims.z(); ++k)
    for (int j = 0; j + 1 < g.dims.y(); ++j)
      for (int i = 0; i + 1 < g.dims.x(); ++i) {
        size_t a = g.index(i, j, k);
        if (!usable(a)) continue;
        const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (const auto& s : step) {
          size_t b = g.index(i + s[0], j + s[1], k + s[2]);
          if (!usable(b) || (v.tsdf[a] < 0) == (v.tsdf[b] < 0) || !std::isnan(crossing[a].x())) continue;
          double t = v.tsdf[a] / double(v.tsdf[a] - v.tsdf[b]);
          Eigen::Vector3d ca = g.voxel_center_world(i, j, k);
          crossing[a] = (ca + t * (g.voxel_center_world(i + s[0], j + s[1], k + s[2]) - ca)).cast<float>();
          ++crossing_voxels;
        }
      }

  // Back-project frame 0's depth: how far is each pixel's 3D point (inside the volume)
  // from the fused zero level set? Within two truncation widths for most pixels, despite
  // the sensor's noise, holes and flying pixels; and close to it for the typical pixel.
  Scan scan = read_scan(sample);
  cv::Mat depth = load_depth(scan, 0);
  const Eigen::Isometry3d& pose = scan.frames[0].camera_to_world;
  const double reach = 2 * v.truncation;
  const int reach_voxels = int(std::ceil(reach / g.voxel_size));
  size_t inside = 0, agree = 0;
  std::vector<double> nearest;
  for (int y = 0; y < depth.rows; y += 4)
    for (int x = 0; x < depth.cols; x += 4) {
      uint16_t d = depth.at<uint16_t>(y, x);
      if (d == 0) continue;
      Eigen::Vector3d p = pose * scan.depth_intrinsics.unproject(Eigen::Vector2d(x, y), d / scan.depth_scale);
      Eigen::Vector3d q = g.world_to_voxel(p);
      if ((q.array() < reach_voxels).any() || (q.array() > g.dims.x() - 1 - reach_voxels).any()) continue;
      ++inside;
      int ci = int(std::lround(q.x())), cj = int(std::lround(q.y())), ck = int(std::lround(q.z()));
      double best = std::numeric_limits<double>::infinity();
      for (int dk = -reach_voxels; dk <= reach_voxels; ++dk)
        for (int dj = -reach_voxels; dj <= reach_voxels; ++dj)
          for (int di = -reach_voxels; di <= reach_voxels; ++di) {
            const Eigen::Vector3f& c = crossing[g.index(ci + di, cj + dj, ck + dk)];
            if (!std::isnan(c.x())) best = std::min(best, (c.cast<double>() - p).norm());
          }
      if (best <= reach) ++agree;
      nearest.push_back(best);
    }
  ASSERT_FALSE(nearest.empty());
  std::sort(nearest.begin(), nearest.end());
  const double agreement = inside ? double(agree) / inside : 0;
  const double median = nearest[nearest.size() / 2];
  std::printf("[ real     ] %zu frames fused in %.2f s (binary, 0.6 m at 128^3): %zu observed, %zu surface, "
              "%zu crossing voxels; frame 0: %zu of %zu sampled pixels inside the volume (%.1f%%) lie within "
              "2 truncation widths (%.1f mm) of the zero level set; median distance %.2f mm (%.2f voxel)\n",
              scan.frames.size(), fuse_s, observed, surface, crossing_voxels, agree, inside, 100 * agreement,
              reach * 1e3, median * 1e3, median / g.voxel_size);
  // A desk with a box seen from 0.3-1 m: a few square decimetres of surface, a band of
  // 2 truncation widths (8 voxels) thick. Far fewer means fusion lost the scene, far more
  // that free space was not carved.
  EXPECT_GT(surface, 20000u);
  EXPECT_LT(surface, 600000u);
  EXPECT_GT(inside, 2000u) << "frame 0 should see into the volume placed where the cameras look";
  EXPECT_GE(agreement, 0.80);
  EXPECT_LT(median, g.voxel_size) << "the typical depth pixel should lie within a voxel of the fused surface";
}

}  // namespace
