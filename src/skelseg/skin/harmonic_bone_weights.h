// Each bone's harmonic weight over the solid (bone heat solved in the voxels, after Baran
// and Popovic 2007): per bone b, the function w_b that is harmonic in the solid's free
// voxels (the discrete Laplace equation on the 6-neighbour graph, insulated at the solid's
// surface and across cut faces), 1 on b's seeds and 0 on every other bone's seeds. A
// voxel seeded by k bones at once (inside a node sphere the bones leaving that node share)
// holds 1/k for each of them. The weights of all bones then sum to 1 at every voxel a
// seed reaches (the sum is harmonic with boundary value 1 everywhere).
//
// Why (measured on artist rigs, ../shared/DESIGN.md "Algorithm notes"): geodesic fields
// hand a whole limb to whatever bone is nearest through a contact; a harmonic weight falls
// off with how much of the solid connects a voxel to each bone, so a forearm lying on a
// belly stays with its own seeds, which fill its core, and blends only near its joints.
//
// In : the solid index; per bone its seeds (solid ids, any order, duplicates ignored);
//      optionally a per-solid-voxel conductance (> 0; an edge conducts the harmonic mean
//      of its two voxels': empty = 1 everywhere) and a per-voxel cut mask (bit d = the
//      face towards neighbour d is insulated; empty = none); options.
// Out: HarmonicWeights: weight[b][s] in [0, 1] per bone b and solid id s; reached[s] = 1
//      where some seed reaches s through uncut faces (elsewhere every weight is 0);
//      iterations and residual of each bone's solve.
// Solve: conjugate gradients with a Jacobi preconditioner on the free voxels, all bones in
//      lockstep (the matrix is the same for every bone, only the right-hand side from the
//      seeds differs: one pass over the matrix serves every bone), float vectors, double
//      sums, until each bone's residual 2-norm falls below `tolerance` times that of its
//      right-hand side or `max_iterations` pass; started from the solution of the coarse
//      system of 2x2x2 blocks (HarmonicOptions::coarse_start), or from 0. Voxels in
//      parallel (TBB).
// Deterministic: the sums are taken per fixed block of voxels and added in block order,
//      so the result does not depend on the thread count or the scheduling.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct HarmonicOptions {
  // Relative residual at which a bone's solve stops. Default 1e-4. Looser costs quality:
  // the eight real-rig cases' means (dominant joint, gross errors, L1) 0.754 / 0.059 / 0.501
  // at 1e-4, 0.748 / 0.058 / 0.514 at 1e-3, 0.731 / 0.061 / 0.573 at 1e-2 (2026-12-25).
  double tolerance = 1e-4;
  // Iterations per bone at most. Default 4000 (the 291k-voxel toy needs 64, 2026-12-25).
  int max_iterations = 4000;
  // Start the solve from the coarse system's solution (2x2x2 blocks of free voxels, split
  // where a cut or the surface separates them; Galerkin, solved to coarse_tolerance) rather
  // than from 0, when there are coarse_min_voxels free voxels or more. Default on. The
  // stop is the same (relative to the right-hand side), so the result meets the same
  // tolerance; only the iterations differ.
  bool coarse_start = true;
  double coarse_tolerance = 1e-3;
  int coarse_min_voxels = 20000;
};

struct HarmonicWeights {
  std::vector<std::vector<float>> weight;  // per bone, per solid id
  std::vector<uint8_t> reached;            // per solid id
  std::vector<int> iterations;             // per bone
  std::vector<double> residual;            // per bone: final relative residual
  std::vector<int> coarse_iterations;      // per bone, of the coarse start (empty without one)
};

HarmonicWeights harmonic_bone_weights(const SolidIndex& index, const std::vector<std::vector<int32_t>>& seeds,
                                      const std::vector<float>& conductance = {},
                                      const std::vector<uint8_t>& cut_mask = {},
                                      const HarmonicOptions& options = {});

}  // namespace skelseg
