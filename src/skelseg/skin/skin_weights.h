// Skin weights of the separated mesh (paper 5.3): Dionne and de Lasa's falloff on the
// bones' geodesic distance fields, each vertex bound only to its own bone and the bones
// adjacent to it (the fields were computed before the cuts, so farther bones may carry
// distances that leaked through fused contacts: paper Fig. 8).
//
// In : the mesh (model frame, m; per vertex its bone and its solid voxel), the solid index
//      the fields live on, per bone (index into tree.bones()) a pointer to its distance
//      per solid id (m, +infinity where unreached), the tree, world_to_model (maps the
//      solid index's world frame, grid.grid_to_world's target, to the mesh's frame),
//      options.
// Out: SkinWeights parallel to mesh.positions: per vertex up to max_influences joints
//      (joint = node index), sorted by decreasing weight (ties: lower joint first),
//      weights summing to 1, unused slots joint 0 / weight 0.
// Per vertex v with bone b and voxel s, for each bone c in {b} + adjacent(b) (bones
//   sharing a node with b):  d_c = (field_c[s] + |v - centre(s)|) / diagonal, diagonal =
//   the mesh's bounding-box diagonal; w_c = (1 / ((1-a) d_c + a d_c^2))^2, 0 when field_c
//   is infinite. If some bone's field + offset is within 1 micrometre of 0 (a vertex at
//   a seed voxel's centre, up to float rounding) those bones share the vertex equally. Weights are normalised, added into the parent node's joint
//   of each bone (bones leaving one node add up), the strongest max_influences joints
//   kept, renormalised.
// Errors: an empty mesh is an InputError (file "mesh": nothing survived the clean-up and
//   cuts to skin); a vertex whose bone is -1 or none of whose candidate bones reach its
//   voxel is an InputError (file "skeleton": no bone lies in that part of the solid);
//   option values out of range are InputErrors (file "config", "/skin/..."); mismatched
//   sizes, a vertex without solid voxel, or a bone/voxel id out of range are
//   InternalErrors (the mesher's or the caller's contract broken, not the user's data).
// Deterministic: vertices are independent; tbb::parallel_for over vertex blocks.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/core/rig.h"
#include "skelseg/core/skeleton.h"
#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct SkinOptions {
  // Dionne-de Lasa's blend between linear and quadratic falloff, in [0, 1]. Default 0.2
  // (Maya's geodesic voxel binding default).
  double falloff = 0.2;
  // Joints kept per vertex, 1..kMaxSkinInfluences. Default 4 (glTF's one JOINTS_0 set).
  int max_influences = kMaxSkinInfluences;
  // Vertices per TBB task. Default 1024.
  int grain = 1024;
};

SkinWeights skin_weights(const Mesh& mesh, const SolidIndex& index,
                         const std::vector<const std::vector<float>*>& bone_distance,
                         const SkeletonTree& tree, const Eigen::Isometry3d& world_to_model,
                         const SkinOptions& options = {});

// The same joints from per-bone weights over the solid (harmonic_bone_weights.h, solved
// with the cut faces insulated): a vertex with bone b takes, from every bone c that the
// cut rule keeps joined to b (segment/bones_cut_apart.h: fewer than cut_threshold edges
// apart), its weight at the vertex's solid voxel, normalised (all on b where none is
// positive), folded into joints as above. So no vertex blends bones that the
// segmentation would cut apart. Measured on the eight real-rig cases (means of dominant
// joint, gross errors, weight L1; 2026-12-24): b and its adjacent bones only 0.749 / 0.063
// / 0.512 (before the radius prior); within 2 edges (the cut rule at 3) 0.754 / 0.059 /
// 0.501; every bone 0.768 / 0.041 / 0.473. Every bone scores better but is not kept: a
// belly's skin beside a forearm lying on it then follows the forearm, and report.html's
// "arms raised" pulls CesiumMan's belly up to its head, and the robot's hanging arm drags
// strands from its foot (docs/design-notes.md, "Harmonic skin weights").
SkinWeights skin_weights_from_bone_weights(const Mesh& mesh, const SolidIndex& index,
                                           const std::vector<std::vector<float>>& bone_weight,
                                           const SkeletonTree& tree, int cut_threshold,
                                           const SkinOptions& options = {});

// The bones adjacent to each bone (sharing its parent or child node), bone itself
// excluded, in increasing bone order.
std::vector<std::vector<int>> adjacent_bones(const SkeletonTree& tree);

}  // namespace skelseg
