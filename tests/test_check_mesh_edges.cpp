// check_mesh_edges on meshes whose defects are known: a closed tetrahedron is watertight;
// removing a face opens three edges; flipping one face misorients three; a fin (a third
// triangle on an edge) overshares it; a repeated vertex is a degenerate triangle.
#include <gtest/gtest.h>

#include "skelseg/mesh/check_mesh_edges.h"

namespace {

using namespace skelseg;

Mesh tetrahedron() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(CheckMeshEdges, ClosedTetrahedron) {
  const MeshEdgeCheck c = check_mesh_edges(tetrahedron());
  EXPECT_EQ(c.edges, 6);
  EXPECT_TRUE(c.watertight());
}

TEST(CheckMeshEdges, DefectsAreCounted) {
  Mesh open = tetrahedron();
  open.triangles.pop_back();
  EXPECT_EQ(check_mesh_edges(open).open_edges, 3);
  EXPECT_FALSE(check_mesh_edges(open).watertight());

  Mesh flipped = tetrahedron();
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  EXPECT_EQ(check_mesh_edges(flipped).misoriented_edges, 3);
  EXPECT_EQ(check_mesh_edges(flipped).open_edges, 0);

  Mesh fin = tetrahedron();
  fin.positions.push_back({1, 1, 1});
  fin.triangles.push_back({1, 2, 4});
  EXPECT_EQ(check_mesh_edges(fin).overshared_edges, 1);

  Mesh degenerate = tetrahedron();
  degenerate.triangles.push_back({1, 1, 2});
  EXPECT_EQ(check_mesh_edges(degenerate).degenerate_triangles, 1);
  EXPECT_FALSE(check_mesh_edges(degenerate).watertight());

  // An index outside the vertices is counted with the degenerate triangles, never read.
  Mesh dangling = tetrahedron();
  dangling.triangles.push_back({0, 1, 7});
  dangling.triangles.push_back({-1, 1, 2});
  EXPECT_EQ(check_mesh_edges(dangling).degenerate_triangles, 2);
  EXPECT_EQ(check_mesh_edges(dangling).open_edges, 0);
  EXPECT_FALSE(check_mesh_edges(dangling).watertight());
}

}  // namespace
