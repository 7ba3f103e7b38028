// Moves each cut between far bones (a limb pressed on the body, two legs touching) to the
// narrowest place of the contact: a marker-controlled watershed of the solid's depth in a
// narrow band around the cut.
//
// Why: assignment by least geodesic distance to the bones' seeds (the node spheres)
// places the cut where the two seeds are equally far. A bulky part's skin lies several
// voxels outside its seeds (a round belly bulges out of the hull of the pelvis and spine
// spheres), a limb's skin on its seeds, so the limb's distance wins a rim of the body's
// skin next to the contact: the humanoid's belly skin around the paws went to the
// forearms and hands (5.7 of its 19 error points, test_mesh_truth seed 3). Two parts
// that touch meet at a neck of the solid (their surfaces cross in a concave crease), and
// the solid's depth (distance to the outside) is least along that neck: flooding the
// band from both sides in order of decreasing depth, the two floods meet there (the
// classic separation of touching blobs by the watershed of the distance transform).
//
// Method: far pairs = 6-adjacent solid voxels whose bones are cut_threshold or more
// apart in the bone graph. The band = solid voxels (bone >= 0) within band_voxels
// 6-steps of a far pair. Depth = distance (m) from the voxel centre to the nearest
// outside voxel face, by vector propagation over 6-neighbours (each voxel carries its
// nearest surface point; near-Euclidean), computed in the band dilated by band_voxels
// and capped there. The solid voxels next to the band keep their bones and flood it,
// deepest first (ties by solid id, so the result is deterministic); a band voxel takes
// the bone of the voxel that floods it only when that bone is cut_threshold or more from
// its own (it changed sides of the contact); otherwise it keeps its own bone, so
// boundaries between nearby bones inside the band do not move. The mesher groups the
// corners of a tetrahedron (six per cube) whose bones chain through nearby bones (a near
// b, b near c, a far from c), and a triangle could then join a and c; a change that makes
// such a tetrahedron is undone.
//
// Measured (test_mesh_truth, noisy inputs, seeds 1-10; band 4): humanoid label accuracy
// +0.7 to +2.7 points (mean 80.1% -> 81.8%; seed 3: 80.75% -> 81.41%), the 30-degree
// tilted world likewise (80.2% -> 81.7%), quadruped -0.2 to +0.5 (82.65% -> 82.69%:
// its legs touch their mirror images, whose seeds already split the contact midway).
// Without the tetrahedron check the humanoid gained another 0.5-0.9 point, but quadruped
// seeds 4 and 7 had 8 and 14 triangle edges across cuts.
//
// In : the solid index, each solid voxel's bone (assign_bones; -1 never changes and
//      never floods), the bone graph distances (bone_graph_distances; -1 = infinitely
//      far), the cut threshold (>= 1), options.
// Out: bone changed in place; counts. The caller recomputes the cuts (cut_edges).
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct NeckOptions {
  int band_voxels = 4;  // band half-width in voxel steps around the far pairs; 0 = off
};

struct NeckCounts {
  int64_t far_pairs = 0;  // far 6-adjacent pairs before
  int64_t band = 0;       // voxels in the band
  int64_t changed = 0;    // voxels that changed sides (after the reverts)
  int64_t reverted = 0;   // changes undone: they would have chained far bones in a cube
};

NeckCounts move_cuts_to_necks(const SolidIndex& index, std::vector<int32_t>& bone,
                              const std::vector<std::vector<int>>& graph_distance, int cut_threshold,
                              const NeckOptions& options = {});

}  // namespace skelseg
