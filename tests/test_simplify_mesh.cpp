// simplify_mesh against the mesher's own output on analytic solids: each part simplified
// to its share and still closed and consistently wound (also welded by position), parts
// never merged, every kept vertex's attributes those of its source vertex, the geometric
// error well under the bound, a budget of 0 the input itself, deterministic.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <tbb/task_arena.h>

#include "skelseg/mesh/check_mesh_edges.h"
#include "skelseg/mesh/mesh_with_cuts.h"
#include "skelseg/mesh/simplify_mesh.h"
#include "skelseg/mesh/vertex_normals.h"
#include "skelseg/regress/distances_to_surface.h"

namespace {

using namespace skelseg;

constexpr double kVoxel = 0.002;
// The balls, in voxel coordinates (voxel centres at integers).
const Eigen::Vector3d kBallA(20, 24, 32), kBallB(38, 24, 32), kBallC(32, 48, 32);
constexpr double kRadiusA = 11, kRadiusB = 9, kRadiusC = 7;

// Distance of a model-frame point (m) to the true surface of the three balls' union (m).
double distance_to_true_surface(const Eigen::Vector3f& p) {
  VolumeGrid grid;  // as two_touching_balls_and_one_apart makes it (the voxel map only)
  grid.dims = Eigen::Vector3i(64, 64, 64);
  grid.voxel_size = kVoxel;
  grid.grid_to_world = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d v = grid.world_to_voxel(p.cast<double>());
  const double d = std::min({(v - kBallA).norm() - kRadiusA, (v - kBallB).norm() - kRadiusB, (v - kBallC).norm() - kRadiusC});
  return std::abs(d) * kVoxel;
}

// Two balls pressed into each other, labelled bones 0 and 2 of a chain 0-1-2 (2 edges
// apart: cut at threshold 2), so the mesher makes two closed parts with a cut between,
// plus a third ball alone (bone 1, joined to both: no cut, its own part by distance).
Mesh two_touching_balls_and_one_apart(int n = 64) {
  CleanVolume clean;
  clean.grid.dims = Eigen::Vector3i(n, n, n);
  clean.grid.voxel_size = kVoxel;
  clean.grid.grid_to_world = Eigen::Isometry3d::Identity();
  clean.truncation = float(3 * kVoxel);
  clean.sdf.assign(clean.grid.count(), float(kVoxel));
  clean.solid.assign(clean.grid.count(), 0);
  std::vector<int> bone(clean.grid.count(), -1);
  const Eigen::Vector3d a = kBallA, b = kBallB, c = kBallC;
  const double ra = kRadiusA, rb = kRadiusB, rc = kRadiusC;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p(i, j, k);
        const double da = (p - a).norm() - ra, db = (p - b).norm() - rb, dc = (p - c).norm() - rc;
        const double d = std::min({da, db, dc});
        const size_t at = clean.grid.index(i, j, k);
        clean.sdf[at] = float(std::clamp(d, -3.0, 3.0) * kVoxel);
        if (d < 0) {
          clean.solid[at] = 1;
          bone[at] = dc <= std::min(da, db) ? 1 : (da <= db ? 0 : 2);
        }
      }
  const SolidIndex index = make_solid_index(clean.grid, clean.solid);
  std::vector<int32_t> bone_of_solid(size_t(index.size()));
  for (int32_t s = 0; s < index.size(); ++s) bone_of_solid[size_t(s)] = bone[size_t(index.dense[size_t(s)])];
  std::vector<std::vector<int>> graph = {{0, 1, 2}, {1, 0, 1}, {2, 1, 0}};
  MeshWithCutsOptions options;
  options.cut_threshold = 2;
  Mesh mesh = mesh_with_cuts(clean, index, bone_of_solid, graph, Eigen::Isometry3d::Identity(), options);
  vertex_normals(mesh);
  mesh.colors.resize(mesh.positions.size());
  for (size_t v = 0; v < mesh.colors.size(); ++v) mesh.colors[v] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16)};
  return mesh;
}

int parts_of(const Mesh& m) { return 1 + *std::max_element(m.part.begin(), m.part.end()); }

TEST(SimplifyMesh, EachPartToItsShareClosedWithItsSourceAttributes) {
  const Mesh full = two_touching_balls_and_one_apart();
  ASSERT_EQ(parts_of(full), 3);
  ASSERT_TRUE(check_mesh_edges(full).watertight());
  SimplifyMeshOptions options;
  options.target_triangles = int64_t(full.triangles.size() / 6);
  const SimplifiedMesh s = simplify_mesh(full, kVoxel, options);
  EXPECT_EQ(s.triangles_before, int64_t(full.triangles.size()));
  EXPECT_EQ(s.parts_simplified, 3);
  EXPECT_EQ(s.parts_kept_whole, 0);
  EXPECT_EQ(s.parts_retried, 0);
  // The budget, give or take each part's rounding.
  EXPECT_LE(int64_t(s.mesh.triangles.size()), options.target_triangles + 3);
  EXPECT_GE(int64_t(s.mesh.triangles.size()), options.target_triangles * 8 / 10);

  // Closed and wound, by index and welded by position; still three parts, never mixed.
  const MeshEdgeCheck edges = check_mesh_edges(s.mesh);
  EXPECT_TRUE(edges.watertight()) << edges.open_edges << " open, " << edges.overshared_edges << " overshared";
  EXPECT_LE(welded_edge_faults(s.mesh.positions, s.mesh.triangles), welded_edge_faults(full.positions, full.triangles));
  EXPECT_EQ(parts_of(s.mesh), 3);
  for (const auto& t : s.mesh.triangles) {
    EXPECT_EQ(s.mesh.part[size_t(t[0])], s.mesh.part[size_t(t[1])]);
    EXPECT_EQ(s.mesh.part[size_t(t[0])], s.mesh.part[size_t(t[2])]);
  }

  // A subset of the input's vertices, in input order, each carrying its own attributes.
  ASSERT_EQ(s.source_vertex.size(), s.mesh.positions.size());
  EXPECT_TRUE(std::is_sorted(s.source_vertex.begin(), s.source_vertex.end()));
  for (size_t v = 0; v < s.source_vertex.size(); ++v) {
    const size_t from = size_t(s.source_vertex[v]);
    ASSERT_EQ(s.mesh.positions[v], full.positions[from]);
    ASSERT_EQ(s.mesh.normals[v], full.normals[from]);
    ASSERT_EQ(s.mesh.colors[v], full.colors[from]);
    ASSERT_EQ(s.mesh.bone[v], full.bone[from]);
    ASSERT_EQ(s.mesh.solid_voxel[v], full.solid_voxel[from]);
    ASSERT_EQ(s.mesh.part[v], full.part[from]);
  }

  // The full surface stays within the bound of the kept one (mean under 0.25 voxel).
  const std::vector<double> d = distances_to_surface(full.positions, s.mesh.positions, s.mesh.triangles);
  double mean = 0, worst = 0;
  for (double x : d) {
    mean += x;
    worst = std::max(worst, x);
  }
  mean /= double(d.size());
  EXPECT_LT(mean, 0.25 * kVoxel);
  EXPECT_LT(worst, 1.5 * kVoxel);

  // Against the truth, the balls themselves: the kept surface (its triangles' centres) lies
  // as close to it as the full mesh's does, within a tenth of a voxel on average.
  auto mean_truth_distance = [](const Mesh& m) {
    double sum = 0;
    for (const auto& t : m.triangles)
      sum += distance_to_true_surface((m.positions[size_t(t[0])] + m.positions[size_t(t[1])] + m.positions[size_t(t[2])]) / 3);
    return sum / double(m.triangles.size());
  };
  const double full_off = mean_truth_distance(full), kept_off = mean_truth_distance(s.mesh);
  EXPECT_LT(full_off, 0.25 * kVoxel);  // the mesher's own accuracy, for scale
  EXPECT_LT(kept_off, full_off + 0.1 * kVoxel) << full_off / kVoxel << " voxel before";
}

TEST(SimplifyMesh, ABudgetOfZeroOrAboveTheMeshKeepsItWhole) {
  const Mesh full = two_touching_balls_and_one_apart(40);
  for (int64_t budget : {int64_t(0), int64_t(full.triangles.size()), int64_t(full.triangles.size()) * 2}) {
    SimplifyMeshOptions options;
    options.target_triangles = budget;
    const SimplifiedMesh s = simplify_mesh(full, kVoxel, options);
    EXPECT_EQ(s.mesh.triangles, full.triangles) << budget;
    EXPECT_EQ(s.mesh.positions, full.positions) << budget;
    EXPECT_EQ(s.parts_simplified, 0) << budget;
  }
}

TEST(SimplifyMesh, SameResultOnAnyThreadCount) {
  const Mesh full = two_touching_balls_and_one_apart(48);
  SimplifyMeshOptions options;
  options.target_triangles = int64_t(full.triangles.size() / 4);
  const SimplifiedMesh two = simplify_mesh(full, kVoxel, options);
  SimplifiedMesh one;
  tbb::task_arena(1).execute([&] { one = simplify_mesh(full, kVoxel, options); });
  EXPECT_EQ(one.mesh.triangles, two.mesh.triangles);
  EXPECT_EQ(one.source_vertex, two.source_vertex);
}

TEST(SimplifyMesh, WeldedEdgeFaultsSeeCoincidentVertices) {
  // A tetrahedron is closed. Two tetrahedra with one edge at the same two positions are
  // two closed surfaces by index; welded, that edge is in four triangles.
  const std::vector<Eigen::Vector3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<std::array<int32_t, 3>> tet = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  EXPECT_EQ(welded_edge_faults(p, tet), 0);
  std::vector<Eigen::Vector3f> q = p;
  q.insert(q.end(), {{0, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 0, -1}});
  std::vector<std::array<int32_t, 3>> two = tet;
  for (const auto& t : std::vector<std::array<int32_t, 3>>{{4, 6, 5}, {4, 5, 7}, {4, 7, 6}, {5, 6, 7}}) two.push_back(t);
  Mesh m;
  m.positions = q;
  m.triangles = two;
  EXPECT_TRUE(check_mesh_edges(m).watertight());
  EXPECT_GT(welded_edge_faults(q, two), 0);
}

}  // namespace
