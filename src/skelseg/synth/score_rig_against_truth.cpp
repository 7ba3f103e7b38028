#include "skelseg/synth/score_rig_against_truth.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

#include "skelseg/core/error.h"
#include "skelseg/regress/distances_to_surface.h"
#include "skelseg/synth/rigged_toy.h"

namespace skelseg {

namespace {

// Tree hops between every pair of nodes.
std::vector<std::vector<int>> node_hops(const SkeletonTree& tree) {
  const int n = tree.size();
  std::vector<std::vector<int>> hops(size_t(n), std::vector<int>(size_t(n), 0));
  for (int a = 0; a < n; ++a) {
    std::vector<int> depth_of(size_t(n), -1);
    // Ancestors of a with their distance.
    for (int at = a, d = 0; at >= 0; at = tree.parent[size_t(at)], ++d) depth_of[size_t(at)] = d;
    for (int b = 0; b < n; ++b) {
      int d = 0, at = b;
      while (depth_of[size_t(at)] < 0) at = tree.parent[size_t(at)], ++d;
      hops[size_t(a)][size_t(b)] = d + depth_of[size_t(at)];
    }
  }
  return hops;
}

struct VertexTally {
  int64_t scored = 0, far = 0, off_surface = 0, dominant_ok = 0, gross = 0;
  double l1 = 0;
  std::map<std::pair<int, int>, int64_t> gross_by_nodes;
};

}  // namespace

RigScores score_rig_against_truth(const Truth& truth, const std::vector<Eigen::Vector3d>& positions,
                                  const std::vector<std::array<int32_t, 3>>& triangles,
                                  const std::vector<NodeWeights>& weights, const RigScoreOptions& o) {
  if (!truth.is_rigged()) throw InternalError("score_rig_against_truth: the truth is not a rigged character's");
  if (weights.size() != positions.size()) throw InternalError("score_rig_against_truth: one weight list per vertex");
  const int n_nodes = truth.model.tree.size();
  const auto hops = node_hops(truth.model.tree);
  const size_t nv = positions.size();
  std::vector<int> truth_node(nv, -1);
  std::vector<uint8_t> verdict(nv, 0);
  // Area-weighted vertex normals: the way each vertex's own surface faces.
  std::vector<Eigen::Vector3d> facing(nv, Eigen::Vector3d::Zero());
  for (const auto& tri : triangles) {
    for (int c : tri)
      if (c < 0 || size_t(c) >= nv) throw InternalError("score_rig_against_truth: a triangle index out of range");
    const Eigen::Vector3d n = (positions[size_t(tri[1])] - positions[size_t(tri[0])])
                                  .cross(positions[size_t(tri[2])] - positions[size_t(tri[0])]);
    for (int c : tri) facing[size_t(c)] += n;
  }

  const VertexTally tally = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, nv, 256), VertexTally{},
      [&](const tbb::blocked_range<size_t>& r, VertexTally t) {
        std::vector<float> mine(static_cast<size_t>(n_nodes));
        for (size_t v = r.begin(); v < r.end(); ++v) {
          double distance = 0;
          std::vector<float> want = truth.weights_at(positions[v], &distance);
          if (o.facing_slack >= 0 && facing[v].squaredNorm() > 0) {
            double facing_distance = 0;
            std::vector<float> facing_want = truth.weights_at(positions[v], &facing_distance, &facing[v]);
            if (facing_distance <= distance + o.facing_slack) want = std::move(facing_want), distance = facing_distance;
          }
          const int want_node = int(std::max_element(want.begin(), want.end()) - want.begin());
          truth_node[v] = want_node;
          if (distance > o.max_truth_distance) {
            ++t.far;
            continue;
          }
          ++t.scored;
          t.off_surface += distance > o.off_surface_distance;
          std::fill(mine.begin(), mine.end(), 0.0f);
          for (const auto& [node, w] : weights[v])
            if (node >= 0 && node < n_nodes) mine[size_t(node)] += w;
          const auto top = std::max_element(mine.begin(), mine.end());
          const int my_node = *top > 0 ? int(top - mine.begin()) : -1;
          t.dominant_ok += my_node == want_node;
          bool gross = true;
          if (my_node >= 0)
            for (int k = 0; k < n_nodes && gross; ++k)
              if (want[size_t(k)] >= o.gross_min_weight && hops[size_t(my_node)][size_t(k)] < o.gross_hops) gross = false;
          t.gross += gross;
          verdict[v] = gross ? 3 : my_node == want_node ? 1 : 2;
          if (gross) ++t.gross_by_nodes[{my_node, want_node}];
          double l1 = 0;
          for (int k = 0; k < n_nodes; ++k) l1 += std::abs(double(mine[size_t(k)]) - double(want[size_t(k)]));
          t.l1 += l1;
        }
        return t;
      },
      [](VertexTally a, const VertexTally& b) {
        a.scored += b.scored, a.far += b.far, a.off_surface += b.off_surface, a.dominant_ok += b.dominant_ok, a.gross += b.gross, a.l1 += b.l1;
        for (const auto& [k, n] : b.gross_by_nodes) a.gross_by_nodes[k] += n;
        return a;
      });

  RigScores s;
  s.vertices = int64_t(nv);
  s.scored = tally.scored;
  s.far = tally.far;
  s.off_surface = tally.off_surface;
  const double scored = double(std::max<int64_t>(1, tally.scored));
  s.dominant_accuracy = double(tally.dominant_ok) / scored;
  s.gross_errors = double(tally.gross) / scored;
  s.weight_l1 = tally.l1 / scored;
  s.gross_by_nodes = tally.gross_by_nodes;
  s.verdict = std::move(verdict);
  s.truth_dominant = truth_node;

  // Cross-part triangles.
  std::set<std::pair<int, int>> natural(truth.model.rigged->natural_contacts.begin(),
                                        truth.model.rigged->natural_contacts.end());
  auto is_natural = [&](int a, int b) {
    if (a == b) return true;
    if (a > b) std::swap(a, b);
    return natural.count({a, b}) > 0;
  };
  s.triangles = int64_t(triangles.size());
  for (const auto& tri : triangles) {
    const int a = truth_node[size_t(tri[0])], b = truth_node[size_t(tri[1])], c = truth_node[size_t(tri[2])];
    s.cross_part_triangles += !(is_natural(a, b) && is_natural(b, c) && is_natural(a, c));
  }

  // Coverage: truth surface samples within coverage_distance of the scored surface (its
  // triangles, not only its vertices: a simplified mesh's large flat triangles cover too).
  {
    std::vector<Eigen::Vector3f> scored(nv);
    for (size_t v = 0; v < nv; ++v) scored[v] = positions[v].cast<float>();
    const std::vector<double> d = triangles.empty() ? std::vector<double>(truth.surface_points.size(), INFINITY)
                                                    : distances_to_surface(truth.surface_points, scored, triangles);
    int64_t covered = 0;
    for (double x : d) covered += x <= o.coverage_distance;
    s.coverage = truth.surface_points.empty() ? 0.0 : double(covered) / double(truth.surface_points.size());
  }

  // Parts once coincident vertices are welded, and which are closed.
  std::map<std::array<float, 3>, int> weld_of;
  std::vector<int> weld(nv);
  for (size_t v = 0; v < nv; ++v) {
    const std::array<float, 3> key{float(positions[v].x()), float(positions[v].y()), float(positions[v].z())};
    weld[v] = weld_of.emplace(key, int(weld_of.size())).first->second;
  }
  std::vector<int> root(weld_of.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int x) {
    while (root[size_t(x)] != x) x = root[size_t(x)] = root[size_t(root[size_t(x)])];
    return x;
  };
  for (const auto& tri : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = find(weld[size_t(tri[size_t(k)])]), b = find(weld[size_t(tri[size_t((k + 1) % 3)])]);
      if (a != b) root[size_t(std::max(a, b))] = std::min(a, b);
    }
  // Directed edges per part: closed when every undirected edge is used once each way.
  std::map<std::pair<int, int>, int> directed;
  std::set<int> parts, open_parts;
  for (const auto& tri : triangles) {
    parts.insert(find(weld[size_t(tri[0])]));
    for (int k = 0; k < 3; ++k) ++directed[{weld[size_t(tri[size_t(k)])], weld[size_t(tri[size_t((k + 1) % 3)])]}];
  }
  for (const auto& [edge, count] : directed) {
    auto back = directed.find({edge.second, edge.first});
    if (count != 1 || back == directed.end() || back->second != 1) open_parts.insert(find(edge.first));
  }
  s.parts = int(parts.size());
  s.closed_parts = int(parts.size() - open_parts.size());
  return s;
}

}  // namespace skelseg
