// Scores a skinned surface against a rigged character's truth: the artist's own weights
// (synth/rigged_toy.h, read back by read_truth). The same code scores skelseg's rig and
// the peer's (Blender's bone heat on the fused surface, bench/blender_bone_heat.py).
//
// In : the truth (Truth::is_rigged()); the surface in the WORLD frame (m: map a rig's
//      model-frame vertices through the inverse of its own world_to_model), its triangles,
//      and per vertex its weights by the truth tree's node index (any number of
//      influences; a vertex with none scores as wrong everywhere).
// Out, per vertex scored (within max_truth_distance of the truth surface; the others are
//      counted in `far` and not scored; `off_surface` counts the scored vertices farther than
//      off_surface_distance, where the scan did not see the surface: a quadruped's belly
//      seen from above only):
//   - dominant accuracy: the vertex's heaviest node is the heaviest node of the truth
//     weights at the closest truth surface point facing the vertex's way (barycentric;
//     RigScoreOptions::facing_slack);
//   - gross errors: the heaviest node is `gross_hops` or more tree hops away from every
//     node the artist gives `gross_min_weight` or more there (a limb handed across a
//     contact, not a boundary placed differently between neighbours);
//   - weight L1: sum over nodes of |w - w_artist| (0..2), averaged;
//   - cross-part triangles: triangles whose corners' truth nodes include a pair that is
//     neither equal nor a natural contact (touching in the artist's bind pose, or parent
//     and child): a triangle that bridges a contact the pose made;
//   - coverage: the share of the truth's surface samples (truth_surface.bin, the outer
//     surface uniform by area) within coverage_distance of the scored triangles: a surface that lost
//     pieces (a peer given only the largest loose piece) scores well on what it kept;
//   - parts: connected parts once coincident vertices (the same float position) are
//     welded, and how many of them are closed (every edge in exactly two triangles, wound
//     consistently).
// Errors: InternalError for a truth that is not a rigged character's, or inputs of
//      mismatched lengths.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "skelseg/synth/truth.h"

namespace skelseg {

struct RigScoreOptions {
  double max_truth_distance = 0.03;   // m: vertices farther from the truth surface are not scored
  double off_surface_distance = 0.005;  // m: scored vertices this far are counted as off the surface
  double gross_min_weight = 0.1;     // an artist weight that counts as "the artist gives it"
  int gross_hops = 2;                // tree hops (node to node) that make an error gross
  double coverage_distance = 0.005;  // m
  // m: a vertex's truth is read at the closest outer truth point facing the vertex's own
  // way (its area-weighted normal within 90 degrees of the truth face's), unless that
  // point is farther than the closest of any facing by more than this; < 0 ignores the
  // facing. Default 5 mm (off_surface_distance). Why: where the pose pressed a forearm
  // onto a belly, the forearm's underside and the belly's skin lie a voxel apart, and a
  // cut mesh has a sheet on each side; the closest point alone is a coin toss between
  // them, the facing tells which surface the sheet is.
  double facing_slack = 0.005;
};

struct RigScores {
  int64_t vertices = 0, scored = 0, far = 0, off_surface = 0;
  double dominant_accuracy = 0;  // of scored vertices, 0..1
  double gross_errors = 0;       // share of scored vertices, 0..1
  double weight_l1 = 0;          // mean over scored vertices, 0..2
  int64_t triangles = 0, cross_part_triangles = 0;
  int parts = 0, closed_parts = 0;
  double coverage = 0;  // 0..1
  // Gross errors by (the vertex's heaviest node, the truth's heaviest node), for diagnosis.
  std::map<std::pair<int, int>, int64_t> gross_by_nodes;
  // Per vertex: 0 not scored (far), 1 dominant right, 2 wrong but not gross, 3 gross.
  std::vector<uint8_t> verdict;
  std::vector<int> truth_dominant;  // per vertex: the truth's heaviest node there

};

using NodeWeights = std::vector<std::pair<int, float>>;  // (truth node index, weight)

RigScores score_rig_against_truth(const Truth& truth, const std::vector<Eigen::Vector3d>& positions_world,
                                  const std::vector<std::array<int32_t, 3>>& triangles,
                                  const std::vector<NodeWeights>& weights, const RigScoreOptions& options = {});

}  // namespace skelseg
