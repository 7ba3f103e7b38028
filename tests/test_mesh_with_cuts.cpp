// mesh_with_cuts against analytic solids and random labellings: closed and consistently
// wound whatever the bones do, the real surface where the sdf puts it, cuts that
// separate, slits that stay one closed part.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <tbb/task_arena.h>

#include "skelseg/mesh/connected_parts.h"
#include "skelseg/mesh/mesh_with_cuts.h"
#include "skelseg/mesh/vertex_normals.h"

namespace {

using namespace skelseg;

// A chain of bones 0-1-2-...: graph distance |a - b|.
std::vector<std::vector<int>> chain(int bones) {
  std::vector<std::vector<int>> d(bones, std::vector<int>(bones));
  for (int a = 0; a < bones; ++a)
    for (int b = 0; b < bones; ++b) d[a][b] = std::abs(a - b);
  return d;
}

struct Volume {
  CleanVolume clean;
  std::vector<int> bone;  // per voxel, -2 exterior
};

Volume make_volume(int n, double voxel) {
  Volume v;
  v.clean.grid.dims = Eigen::Vector3i(n, n, n);
  v.clean.grid.voxel_size = voxel;
  v.clean.grid.grid_to_world = Eigen::Isometry3d::Identity();
  v.clean.truncation = float(3 * voxel);
  v.clean.sdf.assign(v.clean.grid.count(), float(voxel));
  v.clean.solid.assign(v.clean.grid.count(), 0);
  v.bone.assign(v.clean.grid.count(), -2);
  return v;
}

struct Result {
  Mesh mesh;
  MeshCutCounts counts;
  int parts = 0;
};

Result run(const Volume& v, int bones, int threshold, double gap = 0.2) {
  const SolidIndex index = make_solid_index(v.clean.grid, v.clean.solid);
  std::vector<int32_t> bone_of_solid(size_t(index.size()));
  for (int32_t s = 0; s < index.size(); ++s) bone_of_solid[s] = v.bone[size_t(index.dense[s])];
  MeshWithCutsOptions options;
  options.cut_threshold = threshold;
  options.cut_gap_voxels = gap;
  options.min_part_voxels = 0;  // random labellings make tiny parts on purpose
  Result r;
  r.mesh = mesh_with_cuts(v.clean, index, bone_of_solid, chain(bones), Eigen::Isometry3d::Identity(), options,
                          &r.counts);
  r.parts = 1 + *std::max_element(r.mesh.part.begin(), r.mesh.part.end());
  return r;
}

// Every directed edge once and its reverse once: closed and consistently wound.
void expect_closed_and_oriented(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) << "degenerate triangle";
    for (int c = 0; c < 3; ++c) ++directed[{t[c], t[(c + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [e, count] : directed) {
    auto reverse = directed.find({e.second, e.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << "of " << directed.size() << " directed edges";
}

// Signed volume of each part (divergence theorem): positive when wound outward.
std::vector<double> part_volumes(const Mesh& mesh, int parts) {
  std::vector<double> volume(parts, 0.0);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    volume[mesh.part[t[0]]] += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

int euler_characteristic(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) ++edges[{std::min(t[c], t[(c + 1) % 3]), std::max(t[c], t[(c + 1) % 3])}];
  return int(mesh.positions.size()) - int(edges.size()) + int(mesh.triangles.size());
}

void set_box(Volume& v, Eigen::Vector3i lo, Eigen::Vector3i hi, int bone) {
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const size_t idx = v.clean.grid.index(i, j, k);
        v.clean.solid[idx] = 1;
        v.clean.sdf[idx] = float(-0.5 * v.clean.grid.voxel_size);
        v.bone[idx] = bone;
      }
}

TEST(MeshWithCuts, SphereSurfaceIsWhereTheSdfPutsIt) {
  const int n = 24;
  const double voxel = 0.01, radius = 0.08;
  Volume v = make_volume(n, voxel);
  const Eigen::Vector3d centre = Eigen::Vector3d::Constant(n * voxel / 2);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const size_t idx = v.clean.grid.index(i, j, k);
        double d = (v.clean.grid.voxel_center_world(i, j, k) - centre).norm() - radius;
        if (std::abs(d) < 0.05 * voxel) d = d < 0 ? -0.05 * voxel : 0.05 * voxel;
        v.clean.sdf[idx] = float(d);
        v.clean.solid[idx] = d < 0;
        v.bone[idx] = d < 0 ? 0 : -2;
      }
  const Result r = run(v, 1, 3);
  EXPECT_EQ(r.parts, 1);
  expect_closed_and_oriented(r.mesh);
  EXPECT_EQ(euler_characteristic(r.mesh), 2);
  EXPECT_EQ(r.counts.cut_triangles, 0);
  double worst = 0, mean = 0;
  for (const auto& p : r.mesh.positions) {
    const double e = std::abs((p.cast<double>() - centre).norm() - radius);
    worst = std::max(worst, e);
    mean += e;
  }
  mean /= double(r.mesh.positions.size());
  EXPECT_LT(mean, 0.05 * voxel);
  EXPECT_LT(worst, 0.25 * voxel);  // linear interpolation along chords of a curved field
  const double volume = part_volumes(r.mesh, 1)[0];
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * std::pow(radius, 3), 0.03 * 4.0 / 3.0 * M_PI * std::pow(radius, 3));
  for (int b : r.mesh.bone) EXPECT_EQ(b, 0);
  Mesh m = r.mesh;
  vertex_normals(m);
  double alignment = 0;
  for (size_t i = 0; i < m.positions.size(); ++i)
    alignment += m.normals[i].cast<double>().dot((m.positions[i].cast<double>() - centre).normalized());
  EXPECT_GT(alignment / double(m.positions.size()), 0.99);  // outward
}

TEST(MeshWithCuts, TouchingBoxesOfFarBonesBecomeTwoClosedParts) {
  Volume v = make_volume(16, 0.01);
  set_box(v, {2, 2, 2}, {7, 12, 12}, 0);
  set_box(v, {8, 2, 2}, {13, 12, 12}, 3);  // face to face with bone 0
  const Result cut = run(v, 4, 3);
  EXPECT_EQ(cut.parts, 2);
  expect_closed_and_oriented(cut.mesh);
  EXPECT_GT(cut.counts.cut_triangles, 0);
  for (double vol : part_volumes(cut.mesh, cut.parts)) EXPECT_NEAR(vol, 6 * 11 * 11 * 1e-6, 0.15 * 6 * 11 * 11 * 1e-6);
  // The two sheets are the gap apart (0.2 voxel) around the mid plane x = 8 voxels.
  for (size_t i = 0; i < cut.mesh.positions.size(); ++i) {
    const double x = cut.mesh.positions[i].x() / 0.01 - 0.5;  // voxel coordinates
    if (cut.mesh.bone[i] == 0) {
      EXPECT_LE(x, 7.5 - 0.1 + 1e-4);
    } else {
      EXPECT_GE(x, 7.5 + 0.1 - 1e-4);
    }
  }
  // Bones closer than the threshold stay one part with no inner sheet.
  const Result joined = run(v, 4, 4);
  EXPECT_EQ(joined.parts, 1);
  EXPECT_EQ(joined.counts.cut_triangles, 0);
  expect_closed_and_oriented(joined.mesh);
  EXPECT_EQ(euler_characteristic(joined.mesh), 2);
}

TEST(MeshWithCuts, ACutThatEndsInsideTheSolidIsAClosedSlit) {
  // An L of three boxes: bone 0 and bone 2 touch along x = 8, and both join bone 1 at
  // the top; with threshold 2 the 0|2 contact is cut but the solid stays one part.
  Volume v = make_volume(18, 0.01);
  set_box(v, {2, 2, 2}, {7, 9, 12}, 0);
  set_box(v, {8, 2, 2}, {13, 9, 12}, 2);
  set_box(v, {2, 10, 2}, {13, 14, 12}, 1);
  const Result r = run(v, 3, 2);
  EXPECT_EQ(r.parts, 1);
  expect_closed_and_oriented(r.mesh);
  EXPECT_EQ(euler_characteristic(r.mesh), 2);  // still a sphere: the slit opens to the outside
  EXPECT_GT(r.counts.cut_triangles, 0);
  // No triangle joins bones the cut separates.
  for (const auto& t : r.mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const int a = r.mesh.bone[t[c]], b = r.mesh.bone[t[(c + 1) % 3]];
      EXPECT_FALSE((a == 0 && b == 2) || (a == 2 && b == 0));
    }
}

TEST(MeshWithCuts, RandomLabellingsAreAlwaysClosedAndOriented) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 24; ++trial) {
    const int n = 9;
    Volume v = make_volume(n, 0.01);
    std::uniform_real_distribution<double> u(0, 1);
    const int bones = 1 + trial % 6;
    std::uniform_int_distribution<int> pick(-1, bones - 1);  // -1: unreached voxels too
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const size_t idx = v.clean.grid.index(i, j, k);
          const bool inside = u(rng) < 0.6;
          v.clean.solid[idx] = inside;
          v.clean.sdf[idx] = float((inside ? -1 : 1) * (0.05 + 0.9 * u(rng)) * 0.01);
          v.bone[idx] = inside ? (u(rng) < 0.05 ? -1 : std::max(0, pick(rng))) : -2;
        }
    for (int threshold = 1; threshold <= 3; ++threshold) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " threshold " + std::to_string(threshold));
      const Result r = run(v, bones, threshold, trial % 2 ? 0.0 : 0.3);
      ASSERT_GT(r.mesh.triangles.size(), 0u);
      expect_closed_and_oriented(r.mesh);
      const std::vector<double> volumes = part_volumes(r.mesh, r.parts);
      for (int p = 0; p < r.parts; ++p) {
        if (volumes[p] > 0) continue;
        int vertices = 0, triangles = 0;
        for (int part : r.mesh.part) vertices += part == p;
        for (const auto& t : r.mesh.triangles) triangles += r.mesh.part[t[0]] == p;
        ADD_FAILURE() << "part " << p << " volume " << volumes[p] << " vertices " << vertices << " triangles "
                      << triangles;
        for (size_t v = 0; v < r.mesh.positions.size(); ++v)
          if (r.mesh.part[v] == p)
            std::printf("  v%zu (%g %g %g) bone %d\n", v, r.mesh.positions[v].x() / 0.01 - 0.5,
                        r.mesh.positions[v].y() / 0.01 - 0.5, r.mesh.positions[v].z() / 0.01 - 0.5, r.mesh.bone[v]);
      }
    }
  }
}

TEST(MeshWithCuts, SolidTouchingTheGridBorderIsClosedOutsideIt) {
  Volume v = make_volume(6, 0.01);
  set_box(v, {0, 0, 0}, {5, 2, 5}, 0);
  const Result r = run(v, 1, 3);
  EXPECT_EQ(r.parts, 1);
  expect_closed_and_oriented(r.mesh);
}

TEST(MeshWithCuts, ResultDoesNotDependOnTheThreadCount) {
  Volume v = make_volume(20, 0.01);
  set_box(v, {2, 2, 2}, {9, 17, 17}, 0);
  set_box(v, {10, 2, 2}, {17, 17, 17}, 3);
  const Result a = run(v, 4, 3);
  tbb::task_arena one(1);
  Result b;
  one.execute([&] { b = run(v, 4, 3); });
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
}

}  // namespace
