#include "skelseg/segment/move_cuts_to_necks.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <tuple>

#include "skelseg/segment/bones_cut_apart.h"

namespace skelseg {

NeckCounts move_cuts_to_necks(const SolidIndex& index, std::vector<int32_t>& bone,
                              const std::vector<std::vector<int>>& graph_distance, int cut_threshold,
                              const NeckOptions& options) {
  const int32_t n = index.size();
  if (static_cast<int32_t>(bone.size()) != n)
    throw std::invalid_argument("move_cuts_to_necks: bone does not match the solid index");
  if (cut_threshold < 1 || options.band_voxels < 0)
    throw std::invalid_argument("move_cuts_to_necks: cut_threshold >= 1 and band_voxels >= 0");
  const int nb = static_cast<int>(graph_distance.size());
  for (const int32_t b : bone)
    if (b >= nb) throw std::invalid_argument("move_cuts_to_necks: bone index outside the graph");
  auto far = [&](int32_t a, int32_t b) {
    return a >= 0 && b >= 0 && bones_cut_apart(graph_distance, a, b, cut_threshold);
  };

  NeckCounts counts;
  // Steps from the far pairs (breadth first over solid voxels), up to twice the band:
  // the band, and around it the region the depth is computed in. Per-voxel scratch is
  // kept per region voxel (slot), so the pass's memory follows the contacts, not the solid.
  const int band = options.band_voxels, reach = 2 * band;
  std::vector<int32_t> slot(size_t(n), -1);  // position in region, -1 outside it
  std::vector<int32_t> region, frontier;
  std::vector<int16_t> steps;                // per slot
  for (int32_t s = 0; s < n; ++s) {
    if (bone[size_t(s)] < 0) continue;
    bool is_far = false;
    for (int d = 0; d < 6; ++d) {
      const int32_t u = index.neighbours[size_t(s)][size_t(d)];
      if (u >= 0 && far(bone[size_t(s)], bone[size_t(u)])) {
        is_far = true;
        counts.far_pairs += d & 1;
      }
    }
    if (is_far) slot[size_t(s)] = int32_t(region.size()), region.push_back(s), steps.push_back(0), frontier.push_back(s);
  }
  if (frontier.empty() || band == 0) return counts;
  for (int k = 1; k <= reach; ++k) {
    std::vector<int32_t> next;
    for (const int32_t s : frontier)
      for (const int32_t u : index.neighbours[size_t(s)])
        if (u >= 0 && slot[size_t(u)] < 0)
          slot[size_t(u)] = int32_t(region.size()), region.push_back(u), steps.push_back(int16_t(k)), next.push_back(u);
    frontier.swap(next);
  }

  // Depth in voxels by vector propagation from the outside faces of the region's voxels:
  // each voxel keeps the surface point its depth is measured to.
  const float cap = float(reach + 1);
  const size_t m = region.size();
  std::vector<float> depth(m, cap);  // per slot, as every array below
  std::vector<Eigen::Vector3f> source(m), at(m);
  for (size_t r = 0; r < m; ++r) at[r] = index.voxel(region[r]).cast<float>();
  // Nearest first by a bucket queue (1/16 voxel wide): the propagation is approximate
  // anyway, and a heap cost a third of the pass.
  constexpr float kBucketsPerVoxel = 16;
  std::vector<std::vector<int32_t>> buckets(size_t(cap * kBucketsPerVoxel) + 1);
  auto bucket_of = [&](float d) { return size_t(d * kBucketsPerVoxel); };
  std::vector<int16_t> queued_in(m, -1);  // the bucket a voxel was last queued in
  for (size_t r = 0; r < m; ++r) {
    for (int d = 0; d < 6; ++d) {
      if (index.neighbours[size_t(region[r])][size_t(d)] >= 0) continue;
      Eigen::Vector3f face = at[r];
      face[d / 2] += (d & 1) ? 0.5f : -0.5f;
      depth[r] = 0.5f, source[r] = face;
      buckets[bucket_of(0.5f)].push_back(int32_t(r));
      queued_in[r] = int16_t(bucket_of(0.5f));
      break;
    }
  }
  for (size_t b = 0; b < buckets.size(); ++b)
    for (size_t i = 0; i < buckets[b].size(); ++i) {
      const int32_t r = buckets[b][i];
      if (queued_in[size_t(r)] != int16_t(b)) continue;  // queued again since
      for (const int32_t v : index.neighbours[size_t(region[size_t(r)])]) {
        const int32_t u = v >= 0 ? slot[size_t(v)] : -1;
        if (u < 0) continue;
        const float du = (at[size_t(u)] - source[size_t(r)]).norm();
        if (du < depth[size_t(u)] && du < cap) {
          // Vector propagation can come out nearer than the voxel it came from: such a
          // voxel goes into the current bucket, never behind it.
          const size_t bu = std::max(bucket_of(du), b);
          depth[size_t(u)] = du, source[size_t(u)] = source[size_t(r)];
          buckets[bu].push_back(u), queued_in[size_t(u)] = int16_t(bu);
        }
      }
    }

  // Flood the band from the voxels around it, deepest first (Meyer's watershed: a voxel
  // is claimed by the first flood to reach it; equal depths in the order reached).
  auto in_band = [&](int32_t s) {
    const int32_t r = slot[size_t(s)];
    return r >= 0 && steps[size_t(r)] <= band && bone[size_t(s)] >= 0;
  };
  std::vector<int32_t> flood(m, -1);  // per slot
  using Wave = std::tuple<float, int64_t, int32_t>;  // depth, -order, voxel
  std::priority_queue<Wave> deep_first;
  int64_t order = 0;
  for (const int32_t s : region) {
    if (in_band(s)) {
      ++counts.band;
      continue;
    }
    if (bone[size_t(s)] < 0) continue;
    bool touches = false;
    for (const int32_t u : index.neighbours[size_t(s)]) touches |= u >= 0 && in_band(u);
    if (!touches) continue;
    flood[size_t(slot[size_t(s)])] = bone[size_t(s)];
    deep_first.push({depth[size_t(slot[size_t(s)])], -order++, s});
  }
  while (!deep_first.empty()) {
    const int32_t s = std::get<2>(deep_first.top());
    deep_first.pop();
    for (const int32_t u : index.neighbours[size_t(s)]) {
      if (u < 0 || !in_band(u) || flood[size_t(slot[size_t(u)])] >= 0) continue;
      flood[size_t(slot[size_t(u)])] = flood[size_t(slot[size_t(s)])];
      deep_first.push({depth[size_t(slot[size_t(u)])], -order++, u});
    }
  }
  std::vector<int32_t> changed, old_bone;
  for (const int32_t s : region) {
    if (!in_band(s)) continue;
    const int32_t f = flood[size_t(slot[size_t(s)])];
    if (f < 0 || !far(f, bone[size_t(s)])) continue;
    changed.push_back(s), old_bone.push_back(bone[size_t(s)]);
    bone[size_t(s)] = f;
  }

  // The mesher (mesh_with_cuts: the six Kuhn tetrahedra of each cube, corners as bit sets
  // x = 1, y = 2, z = 4) keeps a tetrahedron's corners together when their bones chain
  // through nearby ones (a, b near, b, c near, a, c far: one group), so a triangle could
  // then join a and c. A change that makes such a tetrahedron anywhere around it goes back
  // (and the changes around it are judged again); tetrahedra like that which were there
  // before stay.
  static constexpr int kKuhn[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                      {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  // The 3x3x3 block around a voxel (solid ids, -1 outside), walked along the 6-neighbour
  // links (any axis order that stays in the solid), else looked up.
  auto block_of = [&](int32_t s, std::array<int32_t, 27>& block) {
    const Eigen::Vector3i v = index.voxel(s);
    for (int q = 0; q < 27; ++q) {
      const int delta[3] = {q % 3 - 1, (q / 3) % 3 - 1, q / 9 - 1};
      int32_t found = -1;
      static constexpr int kOrders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
      for (const auto& order : kOrders) {
        int32_t u = s;
        for (int a = 0; a < 3 && u >= 0; ++a)
          if (delta[order[a]] != 0) u = index.neighbours[size_t(u)][size_t(2 * order[a] + (delta[order[a]] > 0))];
        if (u >= 0) {
          found = u;
          break;
        }
      }
      // Every path left the solid: the voxel may still be solid (a diagonal across a notch).
      if (found < 0 && (delta[0] != 0) + (delta[1] != 0) + (delta[2] != 0) > 1)
        found = index.find(v.x() + delta[0], v.y() + delta[1], v.z() + delta[2]);
      block[size_t(q)] = found;
    }
  };
  constexpr int32_t kOutside = -2;  // not solid (an unreachable voxel is -1); never far
  // Whether a tetrahedron of any of the 8 cubes holding the block's centre chains far bones.
  auto chains_far_bones = [&](const std::array<int32_t, 27>& block) {
    int32_t at[27];
    for (int q = 0; q < 27; ++q) at[q] = block[size_t(q)] >= 0 ? bone[size_t(block[size_t(q)])] : kOutside;
    // Quick exit: no three bones of the block chain at all (nearly every voxel).
    int32_t distinct[27];
    int count = 0;
    for (int q = 0; q < 27; ++q) {
      if (at[q] < 0) continue;
      bool seen = false;
      for (int i = 0; i < count && !seen; ++i) seen = distinct[i] == at[q];
      if (!seen) distinct[count++] = at[q];
    }
    bool any = false;
    for (int i = 0; i < count && !any; ++i)
      for (int k = 0; k < count && !any; ++k) {
        if (!far(distinct[i], distinct[k])) continue;
        for (int j = 0; j < count && !any; ++j)
          any = !far(distinct[i], distinct[j]) && !far(distinct[j], distinct[k]);
      }
    if (!any) return false;
    for (int cube = 0; cube < 8; ++cube) {  // cube corner 0 at the centre minus these bits
      const int base[3] = {1 - (cube & 1), 1 - ((cube >> 1) & 1), 1 - (cube >> 2)};
      int32_t c8[8];
      for (int c = 0; c < 8; ++c)
        c8[c] = at[(base[0] + (c & 1)) + 3 * (base[1] + ((c >> 1) & 1)) + 9 * (base[2] + (c >> 2))];
      for (const auto& tet : kKuhn)
        for (int i = 0; i < 4; ++i)
          for (int k = 0; k < 4; ++k) {
            if (!far(c8[tet[i]], c8[tet[k]])) continue;
            for (int j = 0; j < 4; ++j)
              if (c8[tet[j]] >= 0 && !far(c8[tet[i]], c8[tet[j]]) && !far(c8[tet[j]], c8[tet[k]])) return true;
          }
    }
    return false;
  };
  std::vector<std::array<int32_t, 27>> blocks(changed.size());
  std::vector<int32_t> changed_at(m, -1);  // per slot
  for (size_t c = 0; c < changed.size(); ++c)
    block_of(changed[c], blocks[c]), changed_at[size_t(slot[size_t(changed[c])])] = int32_t(c);
  std::vector<uint8_t> kept(changed.size(), 1), queued(changed.size(), 1);
  std::vector<int32_t> work(changed.size());
  for (size_t c = 0; c < changed.size(); ++c) work[c] = int32_t(c);
  while (!work.empty()) {  // a revert re-examines the changed voxels around it
    const int32_t c = work.back();
    work.pop_back();
    queued[size_t(c)] = 0;
    if (!kept[size_t(c)] || !chains_far_bones(blocks[size_t(c)])) continue;
    bone[size_t(changed[size_t(c)])] = old_bone[size_t(c)];
    kept[size_t(c)] = 0;
    ++counts.reverted;
    for (const int32_t u : blocks[size_t(c)]) {
      const int32_t d = u >= 0 && slot[size_t(u)] >= 0 ? changed_at[size_t(slot[size_t(u)])] : -1;
      if (d >= 0 && kept[size_t(d)] && !queued[size_t(d)]) queued[size_t(d)] = 1, work.push_back(d);
    }
  }
  for (const uint8_t k : kept) counts.changed += k;
  return counts;
}

}  // namespace skelseg
