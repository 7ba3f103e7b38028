#include "skelseg/segment/move_cuts_to_necks.h"

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <tuple>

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
    if (a < 0 || b < 0) return false;
    const int g = graph_distance[size_t(a)][size_t(b)];
    return g < 0 || g >= cut_threshold;
  };

  NeckCounts counts;
  // Steps from the far pairs (breadth first over solid voxels), up to twice the band:
  // the band, and around it the region the depth is computed in.
  const int band = options.band_voxels, reach = 2 * band;
  std::vector<int16_t> steps(size_t(n), -1);
  std::vector<int32_t> frontier;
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
    if (is_far) steps[size_t(s)] = 0, frontier.push_back(s);
  }
  if (frontier.empty() || band == 0) return counts;
  std::vector<int32_t> region = frontier;  // every voxel with steps >= 0
  for (int k = 1; k <= reach; ++k) {
    std::vector<int32_t> next;
    for (const int32_t s : frontier)
      for (const int32_t u : index.neighbours[size_t(s)])
        if (u >= 0 && steps[size_t(u)] < 0) steps[size_t(u)] = int16_t(k), next.push_back(u), region.push_back(u);
    frontier.swap(next);
  }

  // Depth in voxels by vector propagation from the outside faces of the region's voxels:
  // each voxel keeps the surface point its depth is measured to.
  const float cap = float(reach + 1);
  std::vector<float> depth(size_t(n), cap);
  std::vector<Eigen::Vector3f> source(static_cast<size_t>(n));
  using Item = std::pair<float, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> near_first;
  for (const int32_t s : region) {
    const Eigen::Vector3f c = index.voxel(s).cast<float>();
    for (int d = 0; d < 6; ++d) {
      if (index.neighbours[size_t(s)][size_t(d)] >= 0) continue;
      Eigen::Vector3f face = c;
      face[d / 2] += (d & 1) ? 0.5f : -0.5f;
      depth[size_t(s)] = 0.5f, source[size_t(s)] = face;
      near_first.push({0.5f, s});
      break;
    }
  }
  while (!near_first.empty()) {
    const auto [d, s] = near_first.top();
    near_first.pop();
    if (d > depth[size_t(s)]) continue;
    for (const int32_t u : index.neighbours[size_t(s)]) {
      if (u < 0 || steps[size_t(u)] < 0) continue;
      const float du = (index.voxel(u).cast<float>() - source[size_t(s)]).norm();
      if (du < depth[size_t(u)] && du < cap) {
        depth[size_t(u)] = du, source[size_t(u)] = source[size_t(s)];
        near_first.push({du, u});
      }
    }
  }

  // Flood the band from the voxels around it, deepest first (Meyer's watershed: a voxel
  // is claimed by the first flood to reach it; equal depths in the order reached).
  auto in_band = [&](int32_t s) { return steps[size_t(s)] >= 0 && steps[size_t(s)] <= band && bone[size_t(s)] >= 0; };
  std::vector<int32_t> flood(size_t(n), -1);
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
    flood[size_t(s)] = bone[size_t(s)];
    deep_first.push({depth[size_t(s)], -order++, s});
  }
  while (!deep_first.empty()) {
    const int32_t s = std::get<2>(deep_first.top());
    deep_first.pop();
    for (const int32_t u : index.neighbours[size_t(s)]) {
      if (u < 0 || !in_band(u) || flood[size_t(u)] >= 0) continue;
      flood[size_t(u)] = flood[size_t(s)];
      deep_first.push({depth[size_t(u)], -order++, u});
    }
  }
  std::vector<int32_t> changed, old_bone;
  for (const int32_t s : region) {
    if (!in_band(s) || flood[size_t(s)] < 0 || !far(flood[size_t(s)], bone[size_t(s)])) continue;
    changed.push_back(s), old_bone.push_back(bone[size_t(s)]);
    bone[size_t(s)] = flood[size_t(s)];
  }

  // The mesher (mesh_with_cuts: the six Kuhn tetrahedra of each cube, corners as bit sets
  // x = 1, y = 2, z = 4) keeps a tetrahedron's corners together when their bones chain
  // through nearby ones (a, b near, b, c near, a, c far: one group), so a triangle could
  // then join a and c. A change that makes such a tetrahedron anywhere around it goes back
  // (repeated until none does); tetrahedra like that which were there before stay.
  static constexpr int kKuhn[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                      {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  constexpr int32_t kOutside = -2;  // not solid (an unreachable voxel is -1); never far
  auto cube_chains_far_bones = [&](const Eigen::Vector3i& corner) {
    int32_t at[8];
    for (int c = 0; c < 8; ++c) {
      const int32_t u = index.find(corner.x() + (c & 1), corner.y() + ((c >> 1) & 1), corner.z() + (c >> 2));
      at[c] = u >= 0 ? bone[size_t(u)] : kOutside;
    }
    for (const auto& tet : kKuhn) {
      for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 4; ++k) {
          if (!far(at[tet[i]], at[tet[k]])) continue;
          for (int j = 0; j < 4; ++j)
            if (at[tet[j]] >= 0 && !far(at[tet[i]], at[tet[j]]) && !far(at[tet[j]], at[tet[k]])) return true;
        }
    }
    return false;
  };
  std::vector<uint8_t> kept(changed.size(), 1);
  for (bool reverted = true; reverted;) {
    reverted = false;
    for (size_t c = 0; c < changed.size(); ++c) {
      if (!kept[c]) continue;
      const Eigen::Vector3i v = index.voxel(changed[c]);
      bool bad = false;
      for (int corner = 0; corner < 8 && !bad; ++corner)
        bad = cube_chains_far_bones(v - Eigen::Vector3i(corner & 1, (corner >> 1) & 1, corner >> 2));
      if (!bad) continue;
      bone[size_t(changed[c])] = old_bone[c];
      kept[c] = 0, reverted = true;
      ++counts.reverted;
    }
  }
  for (const uint8_t k : kept) counts.changed += k;
  return counts;
}

}  // namespace skelseg
