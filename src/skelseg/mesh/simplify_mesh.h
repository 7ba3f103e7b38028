// The separated mesh cut down to a triangle budget (issue 24 item 1), with meshoptimizer's
// edge-collapse simplifier (meshopt_simplify, Debian's libmeshoptimizer 0.18), which keeps a
// subset of the input's vertices: every kept vertex carries its position, normal, colour,
// bone, solid voxel and part exactly, and whatever is computed per vertex later (skin
// weights) is the full mesh's at that vertex.
//
// In : a separated mesh (mesh_with_cuts.h: parts closed, every edge in two triangles of
//      opposite winding), the voxel size (m), options.
// Out: SimplifiedMesh: the mesh (vertices in input order, only those some kept triangle
//      uses), source_vertex (per output vertex its input index) and what happened.
// Method: the triangles are split into regions by (part, the bone of most of their
//   corners), and each region is simplified on its own, to its share of the budget (its
//   triangles over the mesh's), with its border locked (meshopt_SimplifyLockBorder): the
//   two sheets of a cut, which belong to different parts, never merge or cross, every
//   boundary between bones stays where it was, and the regions run in parallel.
//   meshoptimizer's error bound is max_error_voxels (a moved vertex's deviation from the
//   region's surface). Vertices with a twin at their position (a slit's tip, where its two
//   sheets meet) never move: their triangles are taken out of what meshoptimizer sees
//   (which locks the border that leaves) and put back as they were, so a tool that welds
//   coincident vertices sees no new fault. meshoptimizer 0.18 leaves a few two-sided
//   flaps on closed input (two triangles over the same three vertices, hanging off an edge
//   that then has four): they are dropped, which keeps the surface closed. It also pinches
//   a few edges (collapses that break the link condition, which it does not check). So
//   the result is checked edge by edge (every edge in exactly two triangles of opposite
//   winding) and, given the bone graph, for triangles joining bones the cut rule keeps
//   apart; the corners of each fault and their neighbours are then locked too and the
//   regions they touch simplified again (at most four tries; then those regions are kept
//   whole). The budget is approximate: a thin region whose locked border holds most of
//   its vertices stops above its share (5% over in all on the 265k-voxel humanoid).
// Budget 0 (or a budget at or above the mesh's triangles) returns the input unchanged.
// Deterministic: meshoptimizer is; parts run in parallel into their own slots.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/core/mesh.h"

namespace skelseg {

struct SimplifyMeshOptions {
  // Triangles of the whole mesh, at most (meshoptimizer may stop short where its error
  // bound or the topology forbids a collapse). 0 keeps the full mesh. Default 60000.
  int64_t target_triangles = 60000;
  // meshoptimizer's bound on a vertex's deviation, in voxel sizes. Default 1.
  double max_error_voxels = 1.0;
  // A region's share never goes below this many triangles. Default 32.
  int64_t min_part_triangles = 32;
  // When given: the bone graph distances (segment/bone_graph_distances.h) and the cut
  // threshold; a triangle joining bones the cut rule keeps apart is then a fault.
  const std::vector<std::vector<int>>* bone_graph = nullptr;
  int cut_threshold = 3;
};

struct SimplifiedMesh {
  Mesh mesh;
  std::vector<int32_t> source_vertex;  // per output vertex, its index in the input mesh
  int64_t triangles_before = 0;
  int64_t parts_simplified = 0;
  int64_t parts_retried = 0;     // needed a larger share to pass the edge check
  int64_t parts_kept_whole = 0;  // no share passed (or the share was the whole part)
};

SimplifiedMesh simplify_mesh(const Mesh& mesh, double voxel_size, const SimplifyMeshOptions& options = {});

// The edge check simplify_mesh applies to each part, on triangles over `positions`:
// undirected edges in other than two triangles, or whose two triangles run the same way,
// once vertices at one position are welded. 0 for a closed, consistently wound surface
// even where a tool merges coincident vertices.
int64_t welded_edge_faults(const std::vector<Eigen::Vector3f>& positions,
                           const std::vector<std::array<int32_t, 3>>& triangles);

}  // namespace skelseg
