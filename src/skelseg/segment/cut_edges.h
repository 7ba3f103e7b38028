// The cuts that separate fused parts (paper 5.2, Fig. 6): two 6-adjacent solid voxels
// are disconnected when their bones are far apart in the skeleton graph.
//
// In : the solid index, each solid voxel's bone (assign_bones; -1 = unreachable), the
//      bone graph geodesic (bone_graph_distances), options.
// Out: CutEdges: per solid id a 6-bit mask, bit d set when the face towards neighbour
//      direction d (SolidIndex order -x,+x,-y,+y,-z,+z) is cut; consistent on both
//      sides (bit d at s <=> bit d^1 at its neighbour). Counts: adjacent solid pairs
//      examined (each once) and pairs cut.
// Rule (bones_cut_apart.h): cut when graph distance >= threshold. The paper: "If the graph geodesic is
//   smaller than the threshold (we used 3), then we keep them connected. If the geodesic
//   is larger, then we separate", silent on equality. We read the first sentence as the
//   rule (connected only when smaller), so 3 is cut. That is what separates the fused
//   contacts the paper shows: in the humanoid template the two thighs are 3 apart
//   (l_hip->l_knee, pelvis->l_hip, pelvis->r_hip, r_hip->r_knee) and an upper arm is 3
//   from the belly bone (l_shoulder->l_elbow, neck->l_shoulder, spine->neck,
//   pelvis->spine); keeping 3 connected would leave touching legs and arm-on-belly fused.
//   Pairs with an unreachable voxel (bone -1) are never cut: there is no bone to judge.
//   A graph distance of -1 (disconnected skeleton) counts as infinitely far: cut.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct CutEdgesOptions {
  int threshold = 3;  // bones this many graph edges apart or more are separated (paper: 3)
};

struct CutEdges {
  std::vector<uint8_t> cut_mask;  // per solid id, bit d = face towards neighbour d is cut
  int64_t adjacent_pairs = 0;     // 6-adjacent solid pairs, each counted once
  int64_t cut_pairs = 0;          // of which cut
};

CutEdges cut_edges(const SolidIndex& index, const std::vector<int32_t>& bone_of_voxel,
                   const std::vector<std::vector<int>>& graph_distance,
                   const CutEdgesOptions& options = {});

}  // namespace skelseg
