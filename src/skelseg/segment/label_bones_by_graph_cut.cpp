#include "skelseg/segment/label_bones_by_graph_cut.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
// Boost.Graph's edge iterators trip GCC 12's -Wmaybe-uninitialized where the max-flow
// instantiates them (inside Boost's headers, in code this file does not control).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/bones_cut_apart.h"

namespace skelseg {

namespace {

using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
using Graph = boost::adjacency_list<
    boost::vecS, boost::vecS, boost::directedS,
    boost::property<boost::vertex_index_t, long,
                    boost::property<boost::vertex_color_t, boost::default_color_type,
                                    boost::property<boost::vertex_distance_t, long,
                                                    boost::property<boost::vertex_predecessor_t, Traits::edge_descriptor>>>>,
    boost::property<boost::edge_capacity_t, float,
                    boost::property<boost::edge_residual_capacity_t, float,
                                    boost::property<boost::edge_reverse_t, Traits::edge_descriptor>>>>;

// Edges a -> b (capacity ab) and b -> a (capacity ba), each the other's reverse.
void add_pair(Graph& g, long a, long b, float ab, float ba) {
  auto capacity = boost::get(boost::edge_capacity, g);
  auto reverse = boost::get(boost::edge_reverse, g);
  const auto e = boost::add_edge(size_t(a), size_t(b), g).first;
  const auto r = boost::add_edge(size_t(b), size_t(a), g).first;
  capacity[e] = ab, capacity[r] = ba;
  reverse[e] = r, reverse[r] = e;
}

struct Problem {
  const SolidIndex& index;
  const std::vector<std::vector<int>>& graph;
  int cut_threshold;
  const std::vector<std::vector<float>>& costs;
  const std::vector<float>& least;    // per voxel: its least cost over the bones
  const std::vector<int32_t>& fixed;  // per voxel: the bone a core holds it to, -1 none
  const std::vector<float>& face;  // per voxel (depth + 1/2)^p: a face costs the lesser of its two voxels'
  const GraphCutLabelOptions& options;
};

// Per-voxel scratch of the moves, allocated once: steps from the expanding bone's region
// and the graph node of each candidate, reset after each move where they were set.
struct Scratch {
  std::vector<int32_t> steps;
  std::vector<long> node;
};

double face_cost(const Problem& p, size_t u, size_t v) { return double(std::min(p.face[u], p.face[v])); }

// The boundary weight between bones a and b: 0 for one bone, 1 for bones the cut rule
// cuts apart, near_weight for bones it keeps joined (a metric for near_weight in [1/2, 1],
// as expansion moves need).
double boundary(const Problem& p, int a, int b) {
  if (a == b) return 0;
  if (a < 0 || b < 0) return 1;
  return bones_cut_apart(p.graph, a, b, p.cut_threshold) ? 1.0 : p.options.near_weight;
}

// The data cost of bone b at voxel v (+inf where it may not go).
double data_cost(const Problem& p, size_t v, int b) {
  const float c = p.costs[size_t(b)][v];
  if (!std::isfinite(c) || c - p.least[v] > p.options.band) return std::numeric_limits<double>::infinity();
  return p.options.data_weight * (double(c) - double(p.least[v]));
}

// One expansion move (Boykov, Veksler and Zabih 2001) of bone alpha: each voxel within
// band_voxels steps of alpha's region either keeps its bone or takes alpha, whichever the
// minimum cut of the Potts energy says. Returns how many voxels took alpha.
int64_t expand(const Problem& p, int alpha, std::vector<int32_t>& label, Scratch& scratch, int64_t& free_voxels) {
  const SolidIndex& index = p.index;
  const size_t n = label.size();
  std::vector<int32_t>& steps = scratch.steps;
  std::vector<long>& node = scratch.node;
  std::vector<int32_t> front, next, touched;
  for (size_t v = 0; v < n; ++v)
    if (label[v] == alpha) steps[v] = 0, front.push_back(int32_t(v)), touched.push_back(int32_t(v));
  struct Reset {  // steps and node back to -1 wherever this move set them
    std::vector<int32_t>& steps;
    std::vector<long>& node;
    const std::vector<int32_t>& touched;
    ~Reset() {
      for (int32_t v : touched) steps[size_t(v)] = -1, node[size_t(v)] = -1;
    }
  } reset{steps, node, touched};
  if (front.empty()) return 0;
  const int reach = p.options.band_voxels < 0 ? std::numeric_limits<int>::max() : p.options.band_voxels;
  std::vector<int32_t> candidates;
  for (int k = 1; k <= reach && !front.empty(); ++k) {
    next.clear();
    for (int32_t v : front)
      for (int32_t t : index.neighbours[size_t(v)])
        if (t >= 0 && steps[size_t(t)] < 0 && label[size_t(t)] >= 0) {
          steps[size_t(t)] = k, next.push_back(t), touched.push_back(t);
          if (p.fixed[size_t(t)] < 0 && std::isfinite(data_cost(p, size_t(t), alpha))) candidates.push_back(t);
        }
    front.swap(next);
  }
  if (candidates.empty()) return 0;
  long count = 0;
  for (int32_t v : candidates) node[size_t(v)] = count++;
  free_voxels += count;
  // x = 0 (source side): keep the bone; x = 1 (sink side): take alpha. A capacity s -> v
  // is paid when v takes alpha, v -> t when it keeps its bone.
  std::vector<double> to_alpha(size_t(count), 0), to_keep(size_t(count), 0);
  Graph g(size_t(count + 2));
  const long source = count, sink = count + 1;
  for (int32_t vi : candidates) {
    const size_t v = size_t(vi);
    const long i = node[v];
    to_alpha[size_t(i)] += data_cost(p, v, alpha);
    to_keep[size_t(i)] += data_cost(p, v, label[v]);
    for (int32_t ti : index.neighbours[v]) {
      if (ti < 0) continue;
      const size_t t = size_t(ti);
      const double w = face_cost(p, v, t);
      if (node[t] < 0) {  // a neighbour that keeps its bone (alpha's own, or out of reach)
        to_alpha[size_t(i)] += w * boundary(p, alpha, label[t]);
        to_keep[size_t(i)] += w * boundary(p, label[v], label[t]);
        continue;
      }
      if (t < v) continue;  // each pair once
      // E(keep, keep), E(keep, alpha), E(alpha, keep), E(alpha, alpha)
      const double a = w * boundary(p, label[v], label[t]), b = w * boundary(p, label[v], alpha),
                   c = w * boundary(p, alpha, label[t]), d = 0.0;
      const long j = node[t];
      // E = a + (c - a) x_v + (d - c) x_t + (b + c - a - d) (1 - x_v) x_t
      if (c - a > 0) to_alpha[size_t(i)] += c - a; else to_keep[size_t(i)] += a - c;
      if (d - c > 0) to_alpha[size_t(j)] += d - c; else to_keep[size_t(j)] += c - d;
      const double both = std::max(0.0, b + c - a - d);  // >= 0 for a metric boundary weight
      if (both > 0) add_pair(g, i, j, float(both), 0.0f);
    }
  }
  for (long i = 0; i < count; ++i) {
    const double common = std::min(to_alpha[size_t(i)], to_keep[size_t(i)]);
    const double ta = to_alpha[size_t(i)] - common, tk = to_keep[size_t(i)] - common;
    if (ta > 0) add_pair(g, source, i, std::isfinite(ta) ? float(ta) : std::numeric_limits<float>::max(), 0.0f);
    if (tk > 0) add_pair(g, i, sink, std::isfinite(tk) ? float(tk) : std::numeric_limits<float>::max(), 0.0f);
  }
  boost::boykov_kolmogorov_max_flow(g, size_t(source), size_t(sink));
  auto color = boost::get(boost::vertex_color, g);
  int64_t changed = 0;
  for (int32_t vi : candidates) {
    const size_t v = size_t(vi);
    // Black: in the source's tree after the flow, the keep side; anything else is on the
    // sink's side of the minimum cut (Boost's documentation of the colour map).
    if (color[size_t(node[v])] != boost::black_color && label[v] != alpha) label[v] = alpha, ++changed;
  }
  return changed;
}

}  // namespace

GraphCutLabels label_bones_by_graph_cut(const SolidIndex& index, const std::vector<std::vector<float>>& costs,
                                        const SkeletonTree& tree, int cut_threshold,
                                        const std::vector<std::vector<int32_t>>& cores, const std::vector<float>& depth,
                                        const GraphCutLabelOptions& options) {
  const size_t nb = costs.size(), n = size_t(index.size());
  if (cores.size() != nb || tree.bones().size() != nb)
    throw std::invalid_argument("label_bones_by_graph_cut: one cost field and core per bone of the tree");
  for (const auto& c : costs)
    if (c.size() != n) throw std::invalid_argument("label_bones_by_graph_cut: cost field of the wrong length");
  if (depth.size() != n) throw std::invalid_argument("label_bones_by_graph_cut: depth of the wrong length");
  GraphCutLabels out;
  out.bone.assign(n, -1);
  std::vector<float> least(n, std::numeric_limits<float>::infinity());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v)
      for (size_t b = 0; b < nb; ++b)
        if (costs[b][v] < least[v]) least[v] = costs[b][v], out.bone[v] = int32_t(b);
  });
  // A core voxel is held to its bone unless another bone is cheaper there or another core
  // claims it too.
  std::vector<int32_t> fixed(n, -1);
  for (size_t b = 0; b < nb; ++b) {
    for (int32_t v : cores[b]) {
      if (v < 0 || v >= index.size()) throw std::invalid_argument("label_bones_by_graph_cut: core voxel outside the solid");
      if (costs[b][size_t(v)] > least[size_t(v)]) continue;
      fixed[size_t(v)] = fixed[size_t(v)] == -1 ? int32_t(b) : -2;
    }
  }
  for (size_t v = 0; v < n; ++v)
    if (fixed[v] < -1) fixed[v] = -1;
    else if (fixed[v] >= 0) out.bone[v] = fixed[v];
  const std::vector<std::vector<int>> graph = bone_graph_distances(tree);
  std::vector<float> face(n);
  for (size_t v = 0; v < n; ++v) face[v] = float(std::pow(double(depth[v]) + 0.5, options.depth_exponent));
  const Problem problem{index, graph, cut_threshold, costs, least, fixed, face, options};
  Scratch scratch{std::vector<int32_t>(n, -1), std::vector<long>(n, -1)};
  for (int cycle = 0; cycle < options.cycles; ++cycle) {
    int64_t changed = 0;
    for (size_t b = 0; b < nb; ++b) changed += expand(problem, int(b), out.bone, scratch, out.free_voxels);
    ++out.cycles;
    if (changed == 0) break;
  }
  // A bone left with no voxel (one off the toy, seeded at the nearest voxel, costlier
  // there than its neighbours) gets its core back, so that every bone holds some voxel.
  std::vector<int64_t> owned(nb, 0);
  for (int32_t b : out.bone)
    if (b >= 0) ++owned[size_t(b)];
  for (size_t b = 0; b < nb; ++b)
    if (owned[b] == 0)
      for (int32_t v : cores[b])
        if (fixed[size_t(v)] < 0) out.bone[size_t(v)] = int32_t(b);
  return out;
}

}  // namespace skelseg
