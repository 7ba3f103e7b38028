// Each surface vertex's bone re-judged by the bone shapes it lies on (after
// mesh_with_cuts, which gives a vertex the bone of a solid voxel next to it).
//
// Why: a voxel's bone says which bone's volume its centre belongs to, half a voxel or
// more inside the surface; a surface point belongs to the part whose skin it is. Where a
// thin part leaves a bulky one (a neck out of a chest, a thigh out of a pelvis, a tail
// out of a rump) the two differ: the voxel just under the skin of the neck's root lies in
// the chest's volume, yet the skin there is the neck's. The bone shapes (the user's node
// spheres, paper Appendix A) say which part's skin passes nearest: the vertex goes to the
// bone, among its own and the bones sharing a node with it, whose judged shape
// (assign_bones.h: the hull with its parent-end radius capped at the child end's, so a
// big branching node's sphere does not count for every thin bone leaving it) holds it
// deepest, i.e. has the least signed distance there (outside every shape: the nearest).
// Only bones sharing a node are candidates, so a vertex never jumps across a limb.
// The shapes are the user's rough node sizes, and the voxel's bone already used them
// (seeds, ties), so they override it only where decisive: a vertex inside its own bone's
// judged shape keeps it, and another bone must hold it deeper by more than `margin`.
// Measured (test_mesh_truth, accuracy humanoid / quadruped, noisy seed 3; exact seed 7):
// no re-judging 80.6 / 78.7; 82.0 / 86.1. margin 0: 78.2 / 86.1; 80.1 / 89.4 (the
// humanoid's tapering chest and forearms lose their skin next to the node sphere to the
// bone that ends there: the capped shape is too thin for a bone that tapers). margin 2
// voxels (the stage's default): 80.6 / 82.4; 82.5 / 87.5. margin 3: 80.6 / 80.7.
//
// In : mesh (model frame, m; bone per vertex from mesh_with_cuts, -1 kept as is), the
//      bones' shapes in the WORLD frame (index = bone, as SkeletonTree::bones()),
//      world_to_model, the bone graph distances (bone_graph_distances.h), the cut
//      threshold and the margin (m, >= 0).
// Out: mesh.bone changed in place (positions, solid_voxel, triangles untouched). The cut
//      guarantee is kept: where a new bone would make a triangle edge join bones
//      cut_threshold or more apart, both ends go back to their old bones (repeated until
//      no such edge is left, so the result never has an edge the input did not have).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

struct RelabelCounts {
  int64_t relabelled = 0;  // vertices whose bone changed (after the reverts)
  int64_t reverted = 0;    // vertices sent back to their old bone to keep the cuts
};

RelabelCounts relabel_by_bone_shapes(Mesh& mesh, const std::vector<BoneShape>& shapes_world,
                                     const Eigen::Isometry3d& world_to_model,
                                     const std::vector<std::vector<int>>& bone_graph_distance,
                                     int cut_threshold, double margin);

}  // namespace skelseg
