#include "skelseg/render/voxel_boundary_mesh.h"

#include <stdexcept>
#include <unordered_map>

namespace skelseg {

Mesh voxel_boundary_mesh(const SolidIndex& index, const Eigen::Isometry3d& world_to_frame,
                         const std::vector<int32_t>* label) {
  if (label && label->size() != size_t(index.size()))
    throw std::invalid_argument("voxel_boundary_mesh: labels not sized to the solid index");
  Mesh mesh;
  const VolumeGrid& g = index.grid;
  const Eigen::Isometry3d local_to_frame = world_to_frame * g.grid_to_world;
  // Lattice points at half-voxel steps: doubled integer coordinates, packed in 64 bits.
  const int64_t span = 2 * int64_t(g.dims.maxCoeff()) + 3;
  std::unordered_map<int64_t, int32_t> vertex_of;
  auto vertex = [&](const Eigen::Vector3i& doubled, int32_t s) {
    const int64_t key = (int64_t(doubled.z()) * span + doubled.y()) * span + doubled.x();
    const auto [it, fresh] = vertex_of.emplace(key, int32_t(mesh.positions.size()));
    if (fresh) {
      const Eigen::Vector3d local = doubled.cast<double>() * (0.5 * g.voxel_size);
      mesh.positions.push_back((local_to_frame * local).cast<float>());
      mesh.solid_voxel.push_back(s);
      mesh.bone.push_back(label ? (*label)[s] : -1);
      mesh.part.push_back(0);
    }
    return it->second;
  };
  const int du[4] = {-1, 1, 1, -1}, dw[4] = {-1, -1, 1, 1};
  for (int32_t s = 0; s < index.size(); ++s) {
    const Eigen::Vector3i v = index.voxel(s);
    for (int d = 0; d < 6; ++d) {
      if (index.neighbours[s][d] >= 0) continue;
      const int axis = d / 2, sign = d % 2 ? 1 : -1;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // e_u x e_w = e_axis
      Eigen::Vector3i centre = 2 * v + Eigen::Vector3i::Ones();
      centre[axis] += sign;
      int32_t corner[4];
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector3i c = centre;
        c[u] += du[i];
        c[w] += dw[i];
        corner[i] = vertex(c, s);
      }
      const int32_t mid = vertex(centre, s);
      for (int i = 0; i < 4; ++i) {
        // Corners run counter-clockwise about +axis; flip for a face looking along -axis.
        if (sign > 0)
          mesh.triangles.push_back({mid, corner[i], corner[(i + 1) % 4]});
        else
          mesh.triangles.push_back({mid, corner[(i + 1) % 4], corner[i]});
      }
    }
  }
  return mesh;
}

}  // namespace skelseg
