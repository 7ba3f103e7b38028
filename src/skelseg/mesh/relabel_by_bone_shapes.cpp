#include "skelseg/mesh/relabel_by_bone_shapes.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "skelseg/core/error.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bones_cut_apart.h"

namespace skelseg {

RelabelCounts relabel_by_bone_shapes(Mesh& mesh, const std::vector<BoneShape>& shapes_world,
                                     const Eigen::Isometry3d& world_to_model,
                                     const std::vector<std::vector<int>>& graph, int cut_threshold,
                                     double margin) {
  const size_t bones = shapes_world.size();
  if (graph.size() != bones) throw InternalError("relabel_by_bone_shapes: one shape per bone expected");
  if (mesh.bone.size() != mesh.positions.size())
    throw InternalError("relabel_by_bone_shapes: mesh.bone is not parallel to positions");
  if (!(margin >= 0) || !std::isfinite(margin)) throw InternalError("relabel_by_bone_shapes: margin must be >= 0");
  for (int32_t b : mesh.bone)
    if (b >= int32_t(bones)) throw InternalError("relabel_by_bone_shapes: bone index out of range");
  // The judged shapes in the model frame (a rigid map keeps every distance).
  std::vector<BoneShape> judged;
  for (const BoneShape& sh : shapes_world) {
    const BoneShape j = judged_bone_shape(sh);
    judged.emplace_back(world_to_model * j.c1, j.r1, world_to_model * j.c2, j.r2);
  }
  std::vector<std::vector<int32_t>> candidates(bones);  // the bones sharing a node with each
  for (size_t a = 0; a < bones; ++a)
    for (size_t b = 0; b < bones; ++b)
      if (graph[a][b] == 1) candidates[a].push_back(int32_t(b));

  const std::vector<int32_t> before = mesh.bone;
  tbb::parallel_for(size_t(0), mesh.positions.size(), [&](size_t v) {
    const int32_t b = before[v];
    if (b < 0) return;
    const Eigen::Vector3d p = mesh.positions[v].cast<double>();
    const double own = judged[size_t(b)].signed_distance(p);
    if (own <= 0) return;  // inside its own bone's shape: the voxel and the shapes agree
    double best = own - margin;
    for (int32_t c : candidates[size_t(b)]) {
      const double d = judged[size_t(c)].signed_distance(p);
      if (d < best) best = d, mesh.bone[v] = c;
    }
  });

  RelabelCounts counts;
  auto far = [&](int32_t a, int32_t b) { return a >= 0 && b >= 0 && bones_cut_apart(graph, a, b, cut_threshold); };
  for (bool again = true; again;) {
    again = false;
    for (const auto& t : mesh.triangles)
      for (int e = 0; e < 3; ++e) {
        const int32_t u = t[e], w = t[(e + 1) % 3];
        if (!far(mesh.bone[size_t(u)], mesh.bone[size_t(w)])) continue;
        for (int32_t x : {u, w})
          if (mesh.bone[size_t(x)] != before[size_t(x)]) {
            mesh.bone[size_t(x)] = before[size_t(x)];
            ++counts.reverted;
            again = true;
          }
      }
  }
  for (size_t v = 0; v < before.size(); ++v) counts.relabelled += mesh.bone[v] != before[v];
  return counts;
}

}  // namespace skelseg
