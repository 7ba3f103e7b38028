#include "skelseg/io/check_rig_for_export.h"

#include <cmath>
#include <unordered_set>

#include "skelseg/core/error.h"

namespace skelseg {

void check_rig_for_export(const Rig& rig, const std::string& file) {
  const Mesh& mesh = rig.mesh;
  const size_t n = mesh.vertex_count();
  auto fail = [&](const std::string& field, const std::string& message) {
    throw InputError(file, field, message);
  };
  if (n == 0 || mesh.triangles.empty()) fail("mesh", "empty mesh: nothing to export");
  auto parallel = [&](size_t size, const char* field) {
    if (size != n) {
      fail(field, std::to_string(size) + " entries for " + std::to_string(n) + " vertices");
    }
  };
  parallel(mesh.normals.size(), "mesh/normals");
  parallel(mesh.colors.size(), "mesh/colors");
  parallel(rig.skin.joints.size(), "skin/joints");
  parallel(rig.skin.weights.size(), "skin/weights");
  for (size_t v = 0; v < n; ++v) {
    if (!mesh.positions[v].allFinite()) {
      fail("mesh/positions/" + std::to_string(v), "not a finite position");
    }
    // Writers renormalise normals; one with no direction cannot be.
    if (!mesh.normals[v].allFinite() || !(mesh.normals[v].norm() > 1e-6f)) {
      fail("mesh/normals/" + std::to_string(v), "not a finite, non-zero normal");
    }
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int32_t v : mesh.triangles[t]) {
      if (v < 0 || static_cast<size_t>(v) >= n) {
        fail("mesh/triangles/" + std::to_string(t),
             "vertex " + std::to_string(v) + " out of range (" + std::to_string(n) + " vertices)");
      }
    }
  }

  const size_t joints = rig.joints.size();
  if (!rig.texture.empty()) {
    if (rig.texture.corner_uv.size() != mesh.triangles.size())
      fail("texture/corner_uv", std::to_string(rig.texture.corner_uv.size()) + " entries for " +
                                    std::to_string(mesh.triangles.size()) + " triangles");
    for (size_t t = 0; t < rig.texture.corner_uv.size(); ++t)
      for (const Eigen::Vector2f& uv : rig.texture.corner_uv[t])
        if (!(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1))
          fail("texture/corner_uv/" + std::to_string(t), "a texture coordinate outside [0, 1]");
    if (rig.texture.width <= 0 || rig.texture.height <= 0) fail("texture", "an empty atlas");
  }
  if (joints == 0) fail("joints", "no joints: a skin needs at least one");
  if (joints > 65535) fail("joints", std::to_string(joints) + " joints (at most 65535)");
  std::unordered_set<std::string> names;
  int roots = 0;
  for (size_t j = 0; j < joints; ++j) {
    const RigJoint& joint = rig.joints[j];
    const std::string field = "joints/" + std::to_string(j);
    if (joint.name.empty()) fail(field + "/name", "empty joint name");
    if (!names.insert(joint.name).second) fail(field + "/name", "duplicate name " + joint.name);
    if (joint.parent == -1) {
      ++roots;
    } else if (joint.parent < 0 || static_cast<size_t>(joint.parent) >= j) {
      fail(field + "/parent", "parent " + std::to_string(joint.parent) +
                                  " must be -1 or a joint before this one");
    }
    if (!joint.position.allFinite()) fail(field + "/position", "not a finite position");
  }
  if (roots != 1) fail("joints", std::to_string(roots) + " root joints (the skin needs one)");

  for (size_t v = 0; v < n; ++v) {
    double sum = 0;
    for (int k = 0; k < kMaxSkinInfluences; ++k) {
      const float w = rig.skin.weights[v][k];
      if (!std::isfinite(w) || w < 0) {
        fail("skin/weights/" + std::to_string(v), "weight " + std::to_string(w) +
                                                      " is not a finite number >= 0");
      }
      if (rig.skin.joints[v][k] >= joints) {
        fail("skin/joints/" + std::to_string(v),
             "joint " + std::to_string(rig.skin.joints[v][k]) + " out of range (" +
                 std::to_string(joints) + " joints)");
      }
      sum += w;
    }
    if (std::abs(sum - 1.0) > 1e-3) {
      fail("skin/weights/" + std::to_string(v), "weights sum to " + std::to_string(sum) + ", not 1");
    }
  }
}

}  // namespace skelseg
