// Each solid voxel's bone as the minimum of a labelling energy, by graph cuts (issue 23).
//
// In : the solid index; per bone its cost field over the solid ids (relative costs,
//      segment/relative_bone_costs.h: a voxel's cost for a bone in units of the bone's own
//      radius, +inf where the bone's field does not reach); per bone its core (solid ids:
//      distance/bone_core_seeds.h); per solid id its depth (voxels: distance/solid_depth.h);
//      options.
// Out: GraphCutLabels: per solid id its bone index (-1 where no cost is finite), the
//      expansion cycles run and the voxels the moves were free to change (summed).
// Method: the labelling L minimising
//        data_weight * sum_v (c_L(v)(v) - c_min(v))
//        + sum over face-neighbour pairs of V(L(u), L(v)) (min depth + 1/2)^p,
//      V = 0 for one bone, 1 for bones the cut rule cuts apart (bones_cut_apart.h: a
//      contact the mesher will cut), near_weight for bones it keeps joined (a joint's
//      boundary); each core voxel held to its bone (unless another bone is cheaper there
//      or two cores claim it); no voxel given a bone costlier than its cheapest by more
//      than `band`. Started from the least-cost labels, minimised by expansion moves
//      (Boykov, Veksler and Zabih 2001: V is a metric for near_weight in [1/2, 1], so each
//      move is one exact max-flow, Boykov-Kolmogorov from Boost.Graph) over the voxels
//      within band_voxels steps of the expanding bone, every bone in turn, until a cycle
//      changes nothing or `cycles` have run. A bone then left with no voxel (one whose
//      nodes lie off the toy, seeded at the nearest voxel) gets its unheld core voxels.
// Why: the least-cost labels (assign_bones.h) put a boundary where two bones' costs are
//      equal, which at a contact is anywhere: a forearm lying on a belly takes a rim of the
//      belly, or the belly the forearm. Every way to separate a limb's core from the body's
//      crosses the contact, and the cheapest is the shortest and shallowest: along the
//      contact, from crease to crease. A strip of a third bone between two touching limbs
//      costs two boundaries, so none is left (one binary cut per bone subtree, tried first,
//      left such strips: the quadruped's touching paws kept a strip of shoulder between
//      them and were not cut apart).
// Measured (2026-12-25; real rigs: tests/test_real_rig_truth.cpp, the eight cases' means of
//      dominant joint / gross errors / weight L1; toys: test_mesh_truth's mesh label
//      accuracy, seed 3 unless said):
//      - least cost with the neck moves this replaced: real rigs 0.754 / 0.059 / 0.501;
//        humanoid 83.37%, quadruped 84.40% (seeds 1, 5, 7: 83.85, 83.97, 84.20%), tilted
//        humanoid 82.87%. Least cost alone: real rigs 0.739 / 0.076 / 0.528.
//      - the defaults: real rigs 0.779 / 0.053 / 0.462; humanoid 85.22%, quadruped 83.96%
//        (seeds 1, 5, 7: 83.18, 83.26, 84.44%: 0.4 points under the old on average),
//        tilted 84.37%; test_rig_truth dominant joint humanoid 84.22 -> 85.34%, quadruped
//        70.73 -> 71.41%, deep limb vertices 83.51 -> 84.06%, 90.85 -> 95.93%.
//      - near_weight 1 (plain Potts): real rigs 0.772 / 0.056 / 0.477, the quadruped's
//        joints drift to narrower places (test_segment_truth shell 0.903 against 0.908).
//        data_weight 0.3 0.776 / 0.054 / 0.468, 1 0.771 / 0.058 / 0.475.
//      - one binary cut per bone subtree (each subtree against the rest, labels read from
//        the root down; data weight 0.1, p 1): real rigs 0.788 / 0.047 / 0.448, better, but
//        it left strips of a third bone between touching limbs, which then stay joined
//        (the quadruped at seeds 1, 5, 7: 82.5, 82.4, 84.9%, its paws never touching at
//        seed 7; test_segment_truth's quadruped: no cut at all). Nested (each subtree cut
//        inside its parent's share) 0.772 / 0.054 / 0.477; expansion moves started from
//        its labels 0.776 / 0.054 / 0.469. Its settings, for the record: data weight 1
//        0.772, 0.3 0.776, 0.03 as 0.1; p 4 0.758, p 0 0.786; band 1 0.778, 4 0.784;
//        cores of the full radius 0.773, 0.8 0.778 (dominant joint).
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/core/skeleton.h"
#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct GraphCutLabelOptions {
  double data_weight = 0.1;     // one relative-cost unit of one voxel, against one face of cost 1. Default 0.1.
  double depth_exponent = 1.0;  // p: a boundary face costs (depth + 1/2)^p, depth in voxels. Default 1.
  double band = 2.0;            // no voxel takes a bone costlier than its cheapest by more. Default 2.
  int band_voxels = 6;          // a move reaches this many steps from the bone's region; < 0: any. Default 6.
  double near_weight = 0.5;     // a boundary between bones the cut rule keeps joined, against 1 for a cut, [1/2, 1]. Default 1/2.
  int cycles = 2;               // expansion cycles over all bones at most. Default 2.
};

struct GraphCutLabels {
  std::vector<int32_t> bone;  // per solid id; -1 where no cost is finite
  int cycles = 0;
  int64_t free_voxels = 0;
};

// Throws std::invalid_argument when the costs, cores or depth do not match the index (a
// caller bug).
GraphCutLabels label_bones_by_graph_cut(const SolidIndex& index, const std::vector<std::vector<float>>& costs,
                                        const SkeletonTree& tree, int cut_threshold,
                                        const std::vector<std::vector<int32_t>>& cores, const std::vector<float>& depth,
                                        const GraphCutLabelOptions& options = {});

}  // namespace skelseg
