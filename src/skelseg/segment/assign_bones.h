// Each solid voxel's bone (paper 5.2: "associate each voxel with the nearest bone").
//
// In : per bone, its distance field over the solid ids (bone_distances; all fields the
//      same length, else std::invalid_argument).
// Out: BoneAssignment: bone[s] = the bone of least distance at solid id s, ties to the
//      lowest bone index; -1 where every field is +infinity (a part no seed reaches);
//      `unreachable` counts those; voxels_per_bone counts the rest.
// Tie-break (optional, index and shapes both given, shapes[b] = bone b's shape in world
//   coordinates, built parent first: BoneShape(parent node, r, child node, r)): bones
//   sharing a node share that node's sphere, so the voxels inside it are seeds (distance
//   0) of several bones at once and "lowest index" would hand a big node sphere (a plush
//   toy's belly or head) to one arbitrary bone. With shapes, equal distances go to the
//   bone whose judged shape holds the voxel centre deepest (least signed distance), then
//   to the lowest index. The judged shape is the bone's hull with its parent-end radius
//   capped at its child-end radius: a node sphere is sized for the body at that node,
//   not for each thin bone leaving it (tail, hip, shoulder, nose), which the full hull
//   would hand the whole sphere. Measured on the synthetic toys (test_segment_truth):
//   quadruped label accuracy 0.695 -> 0.964, humanoid 0.872 -> 0.868.
// Known limits (humanoid, seed 7, shell = surface voxels: 0.8975; the issue wants 0.97):
//   most shell errors are ties inside shared node spheres, where the truth boundary is
//   the crossing of two overlapping primitives' surfaces that no node sphere encodes:
//   the chest's back just above the spine node goes to pelvis->spine (the capped chest
//   is a 0.026 m cylinder, the spine sphere 0.032 m), its top below the head sphere to
//   neck->head, the thigh tops inside the (oversized, 0.035 m) pelvis sphere to
//   pelvis->spine. Tried and rejected (shell accuracy humanoid / quadruped, given radii):
//   nearest segment among the containing capped shapes 0.884 / 0.958; relative depth
//   (distance to segment / full-hull radius) 0.869 / 0.865, the same with capped radii
//   0.911 / 0.966 (all voxels: quadruped 0.964 -> 0.915); full hull 0.867 / 0.721;
//   linear radius profile of the capped shape 0.906 / 0.970; node radii capped at the
//   inscribed sphere (estimate_node_radius) 0.844 / 0.944. The rule is knife-edge: a
//   1 mm smaller child radius at a knee hands the whole knee sphere to the thigh.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/solid_index.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

struct BoneAssignment {
  std::vector<int32_t> bone;             // per solid id; -1 unreachable
  int64_t unreachable = 0;               // voxels with bone -1
  std::vector<int64_t> voxels_per_bone;  // per bone
};

// The shape a tie is judged by (see above): sh with its parent-end radius (r1) capped
// at its child-end radius (r2). Also judges which bone a surface vertex lies on
// (mesh/relabel_by_bone_shapes.h).
BoneShape judged_bone_shape(const BoneShape& sh);

// Relative cost (index and shapes given, relative_softening_m >= 0): a voxel goes to the
//   bone it is fewest of that bone's radii from, not the bone it is fewest metres from:
//   cost_b = (r_b + d_b) / (r_b + k) outside the bone's seeds and |p - axis_b| / (r_b + k)
//   inside them (continuous at the seeds' surface), r_b the judged shape's radius at the
//   voxel's projection on the bone's segment, d_b its field, k = relative_softening_m.
//   Why: with plain distances a thin limb pressed on a fat body loses its own voxels to the
//   body wherever the body's node spheres reach over it (their seeds tie at 0 and the
//   deeper, fatter shape wins), and a fat part's skin, far outside its inscribed node
//   sphere, goes to any thin limb lying on it (a hand on a wide head). In units of each
//   bone's own thickness both go the other way; k keeps a thin bone whose radius was
//   guessed small from losing its own skin (measured: tests/test_real_rig_truth.cpp).
//   Ties then go as above.
struct AssignOptions {
  double relative_softening_m = -1;  // < 0: plain distances (the paper's rule)
};
// The segment stage's default (config /segment/relative_softening_m): half a 2 mm voxel.
// Measured 2026-12-24 against plain distances: the eight real-rig cases' means (dominant
// joint, gross errors, weight L1) 0.697 / 0.081 / 0.593 -> 0.707 / 0.059 / 0.565 (k = 0:
// 0.709 / 0.058 / 0.564; 2 mm: 0.705 / 0.060 / 0.571; 4 mm: 0.705 / 0.065 / 0.582); the
// procedural toys' mesh label accuracy humanoid 81.41 -> 83.37%, quadruped 83.93 -> 84.40%,
// tilted humanoid 81.06 -> 82.87%; rig dominant joint humanoid 80.19 -> 80.46%, quadruped
// 70.50 -> 72.97%; deep limb vertices with 0.9 on their limb 68.49 -> 68.19% (humanoid),
// 69.61 -> 70.87% (quadruped). At k = 0 the humanoid's deep share fell to 67.74%.
constexpr double kDefaultRelativeSofteningM = 0.001;

BoneAssignment assign_bones(const std::vector<std::vector<float>>& distances,
                            const SolidIndex* index = nullptr,
                            const std::vector<BoneShape>* shapes = nullptr,
                            const AssignOptions& options = {});

}  // namespace skelseg
