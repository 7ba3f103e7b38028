#include "skelseg/io/split_rig_by_uv.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace skelseg {

namespace {

std::array<uint16_t, 2> quantised_uv(const Eigen::Vector2f& uv) {
  auto q = [](float x) { return static_cast<uint16_t>(std::lround(std::clamp(x, 0.0f, 1.0f) * 65535.0f)); };
  return {q(uv.x()), q(uv.y())};
}

}  // namespace

SplitRig split_rig_by_uv(const Rig& rig) {
  SplitRig out;
  out.rig.name = rig.name;
  out.rig.joints = rig.joints;
  const Mesh& m = rig.mesh;
  Mesh& s = out.rig.mesh;
  std::unordered_map<uint64_t, int32_t> index;
  index.reserve(m.positions.size() * 5 / 4);
  s.triangles.resize(m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int32_t v = m.triangles[t][size_t(k)];
      const auto q = quantised_uv(rig.texture.corner_uv[t][size_t(k)]);
      const uint64_t key = (uint64_t(uint32_t(v)) << 32) | (uint64_t(q[0]) << 16) | q[1];
      auto [it, fresh] = index.emplace(key, int32_t(s.positions.size()));
      s.triangles[t][size_t(k)] = it->second;
      if (!fresh) continue;
      s.positions.push_back(m.positions[size_t(v)]);
      s.normals.push_back(m.normals[size_t(v)]);
      s.colors.push_back(m.colors[size_t(v)]);
      s.bone.push_back(m.bone[size_t(v)]);
      s.solid_voxel.push_back(m.solid_voxel[size_t(v)]);
      s.part.push_back(m.part[size_t(v)]);
      out.rig.skin.joints.push_back(rig.skin.joints[size_t(v)]);
      out.rig.skin.weights.push_back(rig.skin.weights[size_t(v)]);
      out.uv.push_back(q);
    }
  return out;
}

}  // namespace skelseg
