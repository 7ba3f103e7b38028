#include "skelseg/mesh/simplify_mesh.h"

#include <meshoptimizer.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "skelseg/segment/bones_cut_apart.h"

namespace skelseg {
namespace {

// Edges in other than two triangles, or whose two triangles run the same way, over the
// triangles with their corners renamed by `id`. One sorted key per directed edge: the
// undirected edge and, in the lowest bit, its direction (ids below 2^31). `at` (optional)
// collects the faulty edges' ends (renamed ids: callers pass identity ids when they want
// vertices back).
int64_t edge_faults(const std::vector<std::array<int32_t, 3>>& triangles, const std::vector<int32_t>& id,
                    std::vector<int32_t>* at = nullptr) {
  std::vector<uint64_t> keys;
  keys.reserve(triangles.size() * 3);
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = uint32_t(id[size_t(t[size_t(k)])]), b = uint32_t(id[size_t(t[size_t((k + 1) % 3)])]);
      keys.push_back(a < b ? (a << 33 | b << 1) : (b << 33 | a << 1 | 1));
    }
  std::sort(keys.begin(), keys.end());
  // Each undirected edge: exactly one key of each direction, its ends distinct.
  int64_t faults = 0;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j] >> 1 == keys[i] >> 1) ++j;
    const uint64_t a = keys[i] >> 33, b = (keys[i] >> 1) & 0xffffffffu;
    if (a == b || j - i != 2 || (keys[i] & 1) == (keys[i + 1] & 1)) {
      ++faults;
      if (at) at->insert(at->end(), {int32_t(a), int32_t(b)});
    }
    i = j;
  }
  return faults;
}

// Drops each pair of triangles over the same three vertices (meshoptimizer 0.18 leaves a
// few on closed input: a two-sided flap hanging off an edge, which that edge then shares
// with four triangles). The pair encloses nothing, so the surface stays closed without it.
std::vector<std::array<int32_t, 3>> without_flaps(std::vector<std::array<int32_t, 3>> triangles) {
  std::map<std::array<int32_t, 3>, std::vector<size_t>> by_set;
  for (size_t i = 0; i < triangles.size(); ++i) {
    std::array<int32_t, 3> key = triangles[i];
    std::sort(key.begin(), key.end());
    by_set[key].push_back(i);
  }
  std::vector<uint8_t> drop(triangles.size(), 0);
  bool any = false;
  for (const auto& [key, at] : by_set)
    if (at.size() == 2) {
      drop[at[0]] = drop[at[1]] = 1;
      any = true;
    }
  if (!any) return triangles;
  std::vector<std::array<int32_t, 3>> kept;
  kept.reserve(triangles.size());
  for (size_t i = 0; i < triangles.size(); ++i)
    if (!drop[i]) kept.push_back(triangles[i]);
  return kept;
}

// Triangles whose corners' bones the cut rule keeps apart (bones_cut_apart.h); their
// corners go to `at`.
int64_t spanning_triangles(const Mesh& mesh, const std::vector<std::array<int32_t, 3>>& triangles,
                           const std::vector<std::vector<int>>& graph, int threshold, std::vector<int32_t>* at) {
  int64_t n = 0;
  for (const auto& t : triangles) {
    bool apart = false;
    for (int k = 0; k < 3 && !apart; ++k) {
      const int32_t a = mesh.bone[size_t(t[size_t(k)])], b = mesh.bone[size_t(t[size_t((k + 1) % 3)])];
      apart = a >= 0 && b >= 0 && bones_cut_apart(graph, a, b, threshold);
    }
    if (!apart) continue;
    ++n;
    at->insert(at->end(), t.begin(), t.end());
  }
  return n;
}

// Per vertex, the lowest index of a vertex at the same position (bitwise).
std::vector<int32_t> weld_by_position(const std::vector<Eigen::Vector3f>& positions) {
  std::map<std::array<float, 3>, int32_t> first;
  std::vector<int32_t> id(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    const auto& p = positions[v];
    id[v] = first.emplace(std::array<float, 3>{p.x(), p.y(), p.z()}, int32_t(v)).first->second;
  }
  return id;
}

// One region's triangles (input vertex ids) simplified towards `target` triangles with its
// border locked; triangles touching a `locked` vertex are kept as they are (taken out of
// what meshoptimizer sees, which locks the border they leave).
std::vector<std::array<int32_t, 3>> simplify_region(const Mesh& mesh, const std::vector<std::array<int32_t, 3>>& triangles,
                                                    const std::vector<uint8_t>& locked, int64_t target,
                                                    double max_error_m) {
  std::vector<std::array<int32_t, 3>> out;
  std::vector<int32_t> ids;  // the free triangles' vertices, sorted: the local buffer
  for (const auto& t : triangles) {
    if (locked[size_t(t[0])] || locked[size_t(t[1])] || locked[size_t(t[2])]) {
      out.push_back(t);
    } else {
      ids.insert(ids.end(), t.begin(), t.end());
    }
  }
  const int64_t free_target = target - int64_t(out.size());
  const size_t free_triangles = ids.size() / 3;
  // Nothing to gain, or no room beside the kept triangles: the region as it was.
  if (free_triangles == 0 || free_target <= 0 || free_target >= int64_t(free_triangles)) return triangles;
  std::vector<int32_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::vector<float> positions(sorted.size() * 3);
  for (size_t i = 0; i < sorted.size(); ++i)
    for (int c = 0; c < 3; ++c) positions[i * 3 + size_t(c)] = mesh.positions[size_t(sorted[i])][c];
  std::vector<unsigned> indices(ids.size());
  for (size_t i = 0; i < ids.size(); ++i)
    indices[i] = unsigned(std::lower_bound(sorted.begin(), sorted.end(), ids[i]) - sorted.begin());
  const float scale = meshopt_simplifyScale(positions.data(), sorted.size(), 12);
  const float target_error = scale > 0 ? float(max_error_m / scale) : 0.0f;
  std::vector<unsigned> result(indices.size());
  const size_t n = meshopt_simplify(result.data(), indices.data(), indices.size(), positions.data(), sorted.size(), 12,
                                    size_t(free_target) * 3, target_error, meshopt_SimplifyLockBorder, nullptr);
  for (size_t i = 0; i + 2 < n; i += 3)
    out.push_back({sorted[result[i]], sorted[result[i + 1]], sorted[result[i + 2]]});
  return without_flaps(std::move(out));
}

}  // namespace

int64_t welded_edge_faults(const std::vector<Eigen::Vector3f>& positions,
                           const std::vector<std::array<int32_t, 3>>& triangles) {
  return edge_faults(triangles, weld_by_position(positions));
}

SimplifiedMesh simplify_mesh(const Mesh& mesh, double voxel_size, const SimplifyMeshOptions& options) {
  SimplifiedMesh out;
  out.triangles_before = int64_t(mesh.triangles.size());
  const int64_t total = out.triangles_before;
  int32_t parts = 0;
  for (int32_t p : mesh.part) parts = std::max(parts, p + 1);
  if (options.target_triangles <= 0 || options.target_triangles >= total) {
    out.mesh = mesh;
    out.source_vertex.resize(mesh.positions.size());
    for (size_t v = 0; v < out.source_vertex.size(); ++v) out.source_vertex[v] = int32_t(v);
    out.parts_kept_whole = parts;
    return out;
  }
  const size_t nv = mesh.positions.size();
  // Locked from the start: every vertex with a twin at its position (a slit's tip).
  const std::vector<int32_t> welded = weld_by_position(mesh.positions);
  std::vector<uint8_t> locked(nv, 0);
  {
    std::vector<int32_t> twins(nv, 0);
    for (size_t v = 0; v < nv; ++v) ++twins[size_t(welded[v])];
    for (size_t v = 0; v < nv; ++v) locked[v] = twins[size_t(welded[v])] > 1;
  }
  std::vector<int32_t> identity(nv);
  for (size_t v = 0; v < nv; ++v) identity[v] = int32_t(v);

  // The regions: triangles by (part, bone of the majority of their corners), each
  // simplified with its border locked, so every boundary between bones stays where it was.
  std::map<std::pair<int32_t, int32_t>, size_t> region_of;
  std::vector<std::vector<std::array<int32_t, 3>>> regions;
  for (const auto& t : mesh.triangles) {
    const int32_t b0 = mesh.bone[size_t(t[0])], b1 = mesh.bone[size_t(t[1])], b2 = mesh.bone[size_t(t[2])];
    const int32_t b = (b1 == b2) ? b1 : b0;  // the majority, else the first corner's
    const auto key = std::make_pair(mesh.part[size_t(t[0])], b);
    auto it = region_of.emplace(key, regions.size()).first;
    if (it->second == regions.size()) regions.emplace_back();
    regions[it->second].push_back(t);
  }
  // Each region's share of what the budget leaves beside the triangles kept as they are
  // (those at locked vertices).
  std::vector<int64_t> fixed_in(regions.size(), 0);
  int64_t fixed = 0;
  for (size_t r = 0; r < regions.size(); ++r) {
    for (const auto& t : regions[r])
      fixed_in[r] += locked[size_t(t[0])] || locked[size_t(t[1])] || locked[size_t(t[2])];
    fixed += fixed_in[r];
  }
  const int64_t in_regions = total - fixed;
  const int64_t room = std::max<int64_t>(0, options.target_triangles - fixed);
  std::vector<int64_t> share(regions.size());  // the region's triangles after, kept ones included
  for (size_t r = 0; r < regions.size(); ++r) {
    const double free = double(int64_t(regions[r].size()) - fixed_in[r]);
    share[r] = fixed_in[r] + std::max(options.min_part_triangles,
                                      int64_t(std::llround(double(room) * free / double(std::max<int64_t>(in_regions, 1)))));
  }

  std::vector<std::vector<std::array<int32_t, 3>>> result(regions.size());
  std::vector<uint8_t> redo(regions.size(), 1), retried(regions.size(), 0), whole(regions.size(), 0);
  const double max_error_m = options.max_error_voxels * voxel_size;
  for (int attempt = 0;; ++attempt) {
    tbb::parallel_for(size_t(0), regions.size(), [&](size_t r) {
      if (!redo[r]) return;
      result[r] = attempt < 4 ? simplify_region(mesh, regions[r], locked, share[r], max_error_m) : regions[r];
      whole[r] = attempt >= 4;
    });
    // The whole mesh checked at once: closed by index, and no triangle joining bones the
    // cut rule keeps apart. (Welded faults need no check of their own: they lie at
    // vertices with twins, whose triangles are all kept as they were, and no new triangle
    // reaches a locked vertex.)
    std::vector<std::array<int32_t, 3>> all;
    for (const auto& r : result) all.insert(all.end(), r.begin(), r.end());
    std::vector<int32_t> faulty;
    const int64_t edge_fault_count = edge_faults(all, identity, &faulty);
    const int64_t spanning = options.bone_graph ? spanning_triangles(mesh, all, *options.bone_graph, options.cut_threshold, &faulty) : 0;
    if ((edge_fault_count == 0 && spanning == 0) || attempt >= 4) break;
    // Lock the failing edges' corners and their neighbours; redo the regions they touch.
    std::vector<uint8_t> grow(nv, 0);
    for (int32_t v : faulty) grow[size_t(v)] = 1;
    for (const auto& t : mesh.triangles)
      if (grow[size_t(t[0])] || grow[size_t(t[1])] || grow[size_t(t[2])])
        for (int32_t v : t) locked[size_t(v)] = 1;
    for (size_t r = 0; r < regions.size(); ++r) {
      redo[r] = 0;
      for (const auto& t : result[r])
        if (grow[size_t(t[0])] || grow[size_t(t[1])] || grow[size_t(t[2])]) {
          redo[r] = 1;
          retried[r] = 1;
          break;
        }
    }
  }
  std::vector<std::array<int32_t, 3>> kept;
  for (const auto& r : result) kept.insert(kept.end(), r.begin(), r.end());
  // Per part: simplified when it lost triangles; retried when one of its regions was redone.
  std::vector<int64_t> before_of(size_t(std::max(parts, 1)), 0), after_of(size_t(std::max(parts, 1)), 0);
  std::vector<uint8_t> part_retried(size_t(std::max(parts, 1)), 0), part_whole(size_t(std::max(parts, 1)), 0);
  for (const auto& t : mesh.triangles) ++before_of[size_t(mesh.part[size_t(t[0])])];
  for (const auto& t : kept) ++after_of[size_t(mesh.part[size_t(t[0])])];
  for (const auto& [key, r] : region_of) {
    part_retried[size_t(key.first)] |= retried[r];
    part_whole[size_t(key.first)] |= whole[r];
  }
  for (int32_t p = 0; p < parts; ++p) {
    const bool simplified = after_of[size_t(p)] < before_of[size_t(p)];
    out.parts_simplified += simplified;
    out.parts_kept_whole += !simplified;
    out.parts_retried += part_retried[size_t(p)];
  }

  // Kept vertices in input order, then the triangles renumbered.
  std::vector<int32_t> new_index(mesh.positions.size(), -1);
  for (const auto& t : kept)
    for (int32_t v : t) new_index[size_t(v)] = 0;
  for (size_t v = 0; v < new_index.size(); ++v)
    if (new_index[v] == 0) {
      new_index[v] = int32_t(out.source_vertex.size());
      out.source_vertex.push_back(int32_t(v));
    }
  Mesh& m = out.mesh;
  const size_t kept_vertices = out.source_vertex.size();
  auto take = [&](const auto& from, auto& to) {
    if (from.size() != mesh.positions.size()) return;  // an attribute the mesh does not carry
    to.resize(kept_vertices);
    for (size_t i = 0; i < kept_vertices; ++i) to[i] = from[size_t(out.source_vertex[i])];
  };
  take(mesh.positions, m.positions);
  take(mesh.normals, m.normals);
  take(mesh.colors, m.colors);
  take(mesh.bone, m.bone);
  take(mesh.solid_voxel, m.solid_voxel);
  take(mesh.part, m.part);
  m.triangles.reserve(kept.size());
  for (const auto& t : kept) m.triangles.push_back({new_index[size_t(t[0])], new_index[size_t(t[1])], new_index[size_t(t[2])]});
  return out;
}

}  // namespace skelseg
