#include "skelseg/skin/pose_rig.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <stdexcept>

namespace skelseg {

RigPose rest_pose(size_t joints) {
  RigPose pose;
  pose.name = "rest";
  pose.rotation.assign(joints, Eigen::Quaterniond::Identity());
  return pose;
}

std::vector<Eigen::Isometry3d> joint_skinning_transforms(const std::vector<RigJoint>& joints,
                                                         const RigPose& pose) {
  const size_t n = joints.size();
  if (!pose.rotation.empty() && pose.rotation.size() != n)
    throw std::invalid_argument("pose_rig: pose '" + pose.name + "' has " +
                                std::to_string(pose.rotation.size()) + " rotations for " +
                                std::to_string(n) + " joints");
  std::vector<Eigen::Isometry3d> global(n), skinning(n);
  for (size_t j = 0; j < n; ++j) {
    const int parent = joints[j].parent;
    if (parent >= int(j)) throw std::invalid_argument("pose_rig: joint '" + joints[j].name +
                                                      "' comes before its parent");
    const Eigen::Quaterniond r =
        pose.rotation.empty() ? Eigen::Quaterniond::Identity() : pose.rotation[j].normalized();
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translation() =
        parent < 0 ? joints[j].position : Eigen::Vector3d(joints[j].position - joints[parent].position);
    local.linear() = r.toRotationMatrix();
    global[j] = parent < 0 ? local : global[parent] * local;
    skinning[j] = global[j] * Eigen::Translation3d(-joints[j].position);
  }
  return skinning;
}

PosedMesh pose_rig(const Rig& rig, const RigPose& pose) {
  const Mesh& mesh = rig.mesh;
  const size_t n = mesh.vertex_count();
  if (rig.skin.joints.size() != n || rig.skin.weights.size() != n)
    throw std::invalid_argument("pose_rig: skin weights not parallel to the mesh's vertices");
  const bool has_normals = mesh.normals.size() == n;
  const std::vector<Eigen::Isometry3d> m = joint_skinning_transforms(rig.joints, pose);

  PosedMesh out;
  out.positions.resize(n);
  if (has_normals) out.normals.resize(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 2048), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      Eigen::Matrix<double, 3, 4> blend = Eigen::Matrix<double, 3, 4>::Zero();
      for (int i = 0; i < kMaxSkinInfluences; ++i) {
        const float w = rig.skin.weights[v][i];
        if (w == 0.f) continue;
        const size_t j = rig.skin.joints[v][i];
        if (j >= m.size()) throw std::invalid_argument("pose_rig: skin joint out of range");
        blend += double(w) * m[j].matrix().topRows<3>();
      }
      const Eigen::Vector3d p = mesh.positions[v].cast<double>();
      out.positions[v] = (blend.leftCols<3>() * p + blend.col(3)).cast<float>();
      if (has_normals) {
        const Eigen::Vector3d nn = blend.leftCols<3>() * mesh.normals[v].cast<double>();
        const double len = nn.norm();
        out.normals[v] = len > 0 ? Eigen::Vector3f((nn / len).cast<float>()) : mesh.normals[v];
      }
    }
  });
  return out;
}

}  // namespace skelseg
