#include "skelseg/skin/named_poses.h"

#include <cmath>
#include <string>

#include "skelseg/skeleton/toy_facing_yaw.h"

namespace skelseg {

namespace {

constexpr double kPi = 3.14159265358979323846;

int find_joint(const std::vector<RigJoint>& joints, const std::string& name) {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return int(j);
  return -1;
}

int child_of(const std::vector<RigJoint>& joints, int parent) {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].parent == parent) return int(j);
  return -1;
}

Eigen::Vector3d horizontal(const Eigen::Vector3d& v) { return Eigen::Vector3d(v.x(), 0, v.z()); }

// The toy's forward (skeleton/toy_facing_yaw.h): +Z when no left/right pair lies apart.
Eigen::Vector3d toy_forward(const std::vector<RigJoint>& joints) {
  const double yaw = toy_facing_yaw(joints);
  return Eigen::Vector3d(std::sin(yaw), 0, std::cos(yaw));
}

// Raise the bone joint -> its child onto up + 0.35 outward.
bool raise_arm(const std::vector<RigJoint>& joints, int shoulder, RigPose& pose) {
  const int elbow = child_of(joints, shoulder);
  if (elbow < 0) return false;
  const Eigen::Vector3d d = joints[elbow].position - joints[shoulder].position;
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();
  const int parent = joints[shoulder].parent;
  if (parent >= 0) outward = horizontal(joints[shoulder].position - joints[parent].position);
  if (outward.norm() > 1e-9) outward.normalize();
  const Eigen::Vector3d target = (Eigen::Vector3d::UnitY() + 0.35 * outward).normalized();
  if (d.norm() < 1e-9) return false;
  pose.rotation[shoulder] = Eigen::Quaterniond::FromTwoVectors(d.normalized(), target);
  return true;
}

}  // namespace

std::vector<RigPose> named_poses(const std::vector<RigJoint>& joints) {
  std::vector<RigPose> poses;
  const RigPose rest = rest_pose(joints.size());

  // Arms raised.
  {
    const int l = find_joint(joints, "l_shoulder"), r = find_joint(joints, "r_shoulder");
    RigPose pose = rest;
    pose.name = "arms_raised";
    if (l >= 0 && r >= 0 && raise_arm(joints, l, pose) && raise_arm(joints, r, pose))
      poses.push_back(pose);
  }
  // A leg lifted: the humanoid's left hip, else the quadruped's front left shoulder.
  for (const auto& [limb, other] : {std::pair<const char*, const char*>{"l_hip", "r_hip"},
                                    {"fl_shoulder", "fr_shoulder"}}) {
    const int j = find_joint(joints, limb), o = find_joint(joints, other);
    if (j < 0 || o < 0 || child_of(joints, j) < 0) continue;
    const Eigen::Vector3d forward = toy_forward(joints);
    const Eigen::Vector3d lateral = Eigen::Vector3d::UnitY().cross(forward);  // = left
    // A positive turn about `lateral` takes up towards forward; we take down towards forward.
    RigPose pose = rest;
    pose.name = "leg_lifted";
    pose.rotation[j] = Eigen::Quaterniond(Eigen::AngleAxisd(-70.0 * kPi / 180.0, lateral));
    poses.push_back(pose);
    break;
  }
  // Head turned.
  {
    const int neck = find_joint(joints, "neck"), head = find_joint(joints, "head");
    if (neck >= 0 && head >= 0 && joints[head].parent == neck) {
      RigPose pose = rest;
      pose.name = "head_turned";
      const Eigen::Quaterniond turn(Eigen::AngleAxisd(50.0 * kPi / 180.0, Eigen::Vector3d::UnitY()));
      pose.rotation[neck] = turn;
      for (size_t j = 0; j < joints.size(); ++j)
        if (joints[j].parent == neck && int(j) != head) pose.rotation[j] = turn.inverse();
      poses.push_back(pose);
    }
  }
  return poses;
}

}  // namespace skelseg
