// The separated surface of the cleaned solid (paper 5.2, last step): an iso-surface of
// the signed volume that honours the cuts, so limbs fused in the scan come out as their
// own sheets, every part a closed surface.
//
// In : the cleaned volume (sdf negative inside, solid mask, grid), the solid index, each
//      solid voxel's bone (index into SkeletonTree::bones(), -1 = unreached: such voxels
//      are left out of the mesh, as outside, so every vertex has a bone), the bone
//      graph distances (bone_graph_distances.h) and the cut threshold, world_to_model.
// Out: Mesh in the model frame (m): positions, bone, solid_voxel, part, triangles (CCW
//      from outside). Normals and colours are left empty (vertex_normals.h and
//      sample_fused_colors.h fill them).
//
// Method: marching tetrahedra over the grid of voxel centres, every cube split into the
// six Kuhn tetrahedra around its main diagonal (the split of each cube face then agrees
// with its neighbour's, so the surface has no cracks and no ambiguous cases), extended to
// several materials as in multi-material marching tetrahedra: every solid corner's
// material is its bone, the exterior is one more. Each tetrahedron is divided into its
// corners' cells (barycentric subdivision: points on edges, faces and at the centre), and
// the interface between two materials is kept where one is the exterior (the real surface,
// crossing interpolated from the sdf) or where the two bones are at least `threshold`
// apart in the bone graph (a cut: each side gets its own sheet, `cut_gap_voxels` apart).
// Interfaces between bones closer than the threshold are dropped: those bones form one
// region. A vertex on an edge, face or tetrahedron is shared by every cell around it, one
// copy per group of its materials that no cut separates, so a cut that ends inside the
// solid closes into a slit whose two sheets meet along its tip. Each edge of the result
// is shared by exactly two triangles of opposite winding. At a slit's tip several face
// and tetrahedron vertices of one side can land on one point (each the mean of the same
// edge vertices): those move 2% of the way towards their own face's or tetrahedron's
// centre, so no two vertices share a position and no triangle has zero area from it
// (Blender's Automatic Weights fails on such triangles; welding by position merges them).
// The vertex's bone is that of the nearest solid corner of its own group. A cut wholly
// inside the solid closes into a crack enclosing no material; such parts are dropped, and
// so are specks smaller than min_part_voxels.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "skelseg/cleanup/clean_volume.h"
#include "skelseg/core/mesh.h"
#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct MeshWithCutsOptions {
  // Bones this many graph edges apart or more are separated (the segment stage's
  // cut_threshold; the paper's 3). >= 1.
  int cut_threshold = 3;
  // Distance between the two sheets of a cut, in voxel sizes along an axis edge (the
  // same fraction of every cut edge), in [0, 0.9). 0 makes the sheets coincide (still separate vertices); a small gap keeps
  // renderers and downstream tools from seeing coplanar faces.
  double cut_gap_voxels = 0.2;
  // Parts enclosing less than this many voxels of volume are dropped as specks (floating
  // crumbs of fusion noise the clean-up keeps); >= 0, 0 keeps every part with material.
  double min_part_voxels = 8.0;
  // Smallest fraction of an edge between a crossing and a corner, in (0, 0.25): keeps
  // triangles from collapsing to zero area where the sdf puts a crossing on a voxel centre.
  double min_edge_fraction = 0.01;

  void check() const;  // InputError (file "mesh options", field = the option)
};

struct MeshCutCounts {
  // Triangles made, before dropping cracks and specks:
  int64_t surface_triangles = 0;  // on the solid's real surface (a material against the exterior)
  int64_t cut_triangles = 0;      // on the sheets of cuts (two bones apart)
  int64_t cracks_removed = 0;     // parts that enclosed no material (internal cuts), dropped
  int64_t specks_removed = 0;     // parts smaller than min_part_voxels, dropped
  int64_t triangles_removed = 0;  // the triangles of both (not in the two counts above)
};

Mesh mesh_with_cuts(const CleanVolume& clean, const SolidIndex& index,
                    const std::vector<int32_t>& bone_of_solid,
                    const std::vector<std::vector<int>>& bone_graph_distance,
                    const Eigen::Isometry3d& world_to_model,
                    const MeshWithCutsOptions& options = {}, MeshCutCounts* counts = nullptr);

}  // namespace skelseg
