#include "skelseg/skin/skin_weights.h"

#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/bones_cut_apart.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "skelseg/core/error.h"

namespace skelseg {

std::vector<std::vector<int>> adjacent_bones(const SkeletonTree& tree) {
  const auto bones = tree.bones();
  std::vector<std::vector<int>> adjacent(bones.size());
  for (size_t b = 0; b < bones.size(); ++b)
    for (size_t c = 0; c < bones.size(); ++c) {
      if (b == c) continue;
      const auto [bp, bc] = bones[b];
      const auto [cp, cc] = bones[c];
      if (bp == cp || bp == cc || bc == cp || bc == cc) adjacent[b].push_back(int(c));
    }
  return adjacent;
}

namespace {

void check_inputs(const Mesh& mesh, const SolidIndex& index,
                  const std::vector<const std::vector<float>*>& bone_distance,
                  const SkeletonTree& tree, const SkinOptions& options) {
  if (!(options.falloff >= 0.0 && options.falloff <= 1.0))
    throw InputError("config", "/skin/falloff", "must lie in [0, 1]");
  if (options.max_influences < 1 || options.max_influences > kMaxSkinInfluences)
    throw InputError("config", "/skin/max_influences",
                     "must lie in 1.." + std::to_string(kMaxSkinInfluences));
  if (options.grain < 1) throw InputError("config", "/skin/grain", "must be at least 1");
  if (mesh.vertex_count() == 0)
    throw InputError("mesh", "", "the mesh is empty: nothing is left to skin");
  const size_t n = mesh.vertex_count();
  if (mesh.bone.size() != n || mesh.solid_voxel.size() != n)
    throw InternalError("skin_weights: mesh.bone / mesh.solid_voxel are not parallel to positions");
  const size_t bones = tree.bones().size();
  if (bone_distance.size() != bones)
    throw InternalError("skin_weights: " + std::to_string(bone_distance.size()) +
                        " distance fields for " + std::to_string(bones) + " bones");
  for (size_t b = 0; b < bones; ++b)
    if (!bone_distance[b] || bone_distance[b]->size() != size_t(index.size()))
      throw InternalError("skin_weights: the distance field of bone " + tree.bone_name(tree.bones()[b]) +
                          " is missing or not sized to the solid index");
  if (tree.size() > 65536) throw InternalError("skin_weights: more than 65536 joints");
}

std::string describe_vertex(const Mesh& mesh, size_t v) {
  const Eigen::Vector3f& p = mesh.positions[v];
  char buf[96];
  std::snprintf(buf, sizeof buf, "vertex %zu at (%.4f, %.4f, %.4f) m", v, p.x(), p.y(), p.z());
  return buf;
}

// Serially, before any work, so the error names the first bad vertex whatever the
// scheduling: each vertex has a solid voxel and a bone (`reach` ends the message of a
// vertex whose bone is -1: what did not reach its part of the solid).
void check_vertices(const Mesh& mesh, const SolidIndex& index, size_t bones, const std::string& reach) {
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const int32_t b = mesh.bone[v];
    const int32_t s = mesh.solid_voxel[v];
    if (s < 0 || s >= index.size())
      throw InternalError("skin_weights: " + describe_vertex(mesh, v) + " has no solid voxel (id " +
                          std::to_string(s) + ")");
    if (b < 0)
      throw InputError("skeleton", "", describe_vertex(mesh, v) + " lies in a part of the solid that no bone's " + reach);
    if (size_t(b) >= bones)
      throw InternalError("skin_weights: " + describe_vertex(mesh, v) + " has bone " + std::to_string(b) + " of " +
                          std::to_string(bones));
  }
}

// Bone weights (candidates[i] weighs weight[i], summing to total) into the parent node's
// joint of each bone (bones leaving one node add up), the strongest max_influences kept.
void fold_into_joints(const std::vector<int>& candidates, const std::vector<double>& weight, double total,
                      const std::vector<std::pair<int, int>>& bones, const SkinOptions& options, size_t v,
                      SkinWeights& out) {
  std::vector<std::pair<double, int>> per_joint;  // (weight, joint)
  // Into the parent node's joint; bones leaving one node add up.
  per_joint.clear();
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (weight[i] <= 0) continue;
    const int joint = bones[candidates[i]].first;
    auto it = std::find_if(per_joint.begin(), per_joint.end(),
                           [&](const auto& e) { return e.second == joint; });
    if (it == per_joint.end())
      per_joint.emplace_back(weight[i] / total, joint);
    else
      it->first += weight[i] / total;
  }
  std::sort(per_joint.begin(), per_joint.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  });
  const size_t kept = std::min(per_joint.size(), size_t(options.max_influences));
  double kept_total = 0;
  for (size_t i = 0; i < kept; ++i) kept_total += per_joint[i].first;
  // Renormalise in double, then make the float32 sum exact by giving the rounding
  // remainder to the largest weight (glTF validators check the float sum).
  float sum_rest = 0.f;
  for (size_t i = 0; i < kept; ++i) {
    out.joints[v][i] = uint16_t(per_joint[i].second);
    out.weights[v][i] = float(per_joint[i].first / kept_total);
    if (i > 0) sum_rest += out.weights[v][i];
  }
  out.weights[v][0] = 1.0f - sum_rest;
}

}  // namespace

SkinWeights skin_weights(const Mesh& mesh, const SolidIndex& index,
                         const std::vector<const std::vector<float>*>& bone_distance,
                         const SkeletonTree& tree, const Eigen::Isometry3d& world_to_model,
                         const SkinOptions& options) {
  check_inputs(mesh, index, bone_distance, tree, options);
  const auto bones = tree.bones();
  const auto adjacent = adjacent_bones(tree);
  const size_t n = mesh.vertex_count();

  Eigen::AlignedBox3d box;
  for (const auto& p : mesh.positions) box.extend(p.cast<double>());
  // A degenerate (single-point) mesh would divide by zero: floor at one voxel.
  const double diagonal = std::max(box.diagonal().norm(), index.grid.voxel_size);
  const double a = options.falloff;
  // Within a micrometre (far below a voxel, above the float rounding of vertex
  // coordinates) a bone counts as "at" the vertex: it would otherwise take ~all anyway.
  constexpr double kAtSeed = 1e-6;  // m

  check_vertices(mesh, index, bones.size(), "distance field reaches");

  SkinWeights out;
  out.joints.assign(n, {0, 0, 0, 0});
  out.weights.assign(n, {0.f, 0.f, 0.f, 0.f});
  const Eigen::Isometry3d grid_to_model = world_to_model * index.grid.grid_to_world;

  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(options.grain)),
                    [&](const tbb::blocked_range<size_t>& r) {
    std::vector<int> candidates;
    std::vector<double> weight;
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const int32_t b = mesh.bone[v];
      const int32_t s = mesh.solid_voxel[v];
      const Eigen::Vector3i ijk = index.voxel(s);
      const Eigen::Vector3d centre = grid_to_model * index.grid.voxel_center_local(ijk.x(), ijk.y(), ijk.z());
      const double offset = (mesh.positions[v].cast<double>() - centre).norm();

      candidates.assign(1, b);
      candidates.insert(candidates.end(), adjacent[b].begin(), adjacent[b].end());
      weight.assign(candidates.size(), 0.0);
      int at_seed = 0;
      for (size_t i = 0; i < candidates.size(); ++i) {
        const float field = (*bone_distance[candidates[i]])[s];
        if (!std::isfinite(field)) continue;  // unreached: weight 0
        const double metres = double(field) + offset;
        const double d = metres / diagonal;
        if (metres <= kAtSeed) {
          weight[i] = -1.0;  // marker: at this bone's seed
          ++at_seed;
        } else {
          const double f = 1.0 / ((1.0 - a) * d + a * d * d);
          weight[i] = f * f;
        }
      }
      if (at_seed > 0)
        for (double& w : weight) w = w < 0 ? 1.0 : 0.0;
      double total = 0;
      for (double w : weight) total += w;
      if (!(total > 0) || !std::isfinite(total))
        throw InputError("skeleton", "", describe_vertex(mesh, v) +
                         ": neither its bone " + tree.bone_name(bones[b]) +
                         " nor an adjacent bone reaches its voxel");

      fold_into_joints(candidates, weight, total, bones, options, v, out);
    }
  }, tbb::simple_partitioner());
  return out;
}

}  // namespace skelseg

namespace skelseg {

SkinWeights skin_weights_from_bone_weights(const Mesh& mesh, const SolidIndex& index,
                                           const std::vector<std::vector<float>>& bone_weight,
                                           const SkeletonTree& tree, int cut_threshold, const SkinOptions& options) {
  if (cut_threshold < 1) throw InternalError("skin_weights: cut threshold below 1");
  std::vector<const std::vector<float>*> fields;
  for (const auto& w : bone_weight) fields.push_back(&w);
  check_inputs(mesh, index, fields, tree, options);
  const auto bones = tree.bones();
  const size_t n = mesh.vertex_count();
  const auto graph = bone_graph_distances(tree);
  check_vertices(mesh, index, bones.size(), "seeds reach");
  SkinWeights out;
  out.joints.assign(n, {0, 0, 0, 0});
  out.weights.assign(n, {0.f, 0.f, 0.f, 0.f});
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(options.grain)),
                    [&](const tbb::blocked_range<size_t>& r) {
    std::vector<int> candidates;
    std::vector<double> weight;
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const int32_t b = mesh.bone[v];
      const int32_t s = mesh.solid_voxel[v];
      candidates.clear();
      weight.clear();
      double total = 0;
      for (size_t c = 0; c < bones.size(); ++c) {
        if (bones_cut_apart(graph, b, int(c), cut_threshold)) continue;
        const float w = bone_weight[c][size_t(s)];
        if (w > 0) candidates.push_back(int(c)), weight.push_back(w), total += w;
      }
      if (!(total > 0)) {  // no seed reaches its voxel through uncut faces: all to its own bone
        candidates.assign(1, b);
        weight.assign(1, 1.0);
        total = 1.0;
      }
      fold_into_joints(candidates, weight, total, bones, options, v, out);
    }
  }, tbb::simple_partitioner());
  return out;
}

}  // namespace skelseg
