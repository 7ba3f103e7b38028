// Linear blend skinning under a pose against analytic rotations, and the named preview
// poses on the synthetic humanoid and quadruped skeletons.
#include <gtest/gtest.h>

#include <cmath>

#include "skelseg/skin/named_poses.h"
#include "skelseg/skin/pose_rig.h"
#include "skelseg/synth/toy_model.h"

namespace {

using namespace skelseg;

constexpr double kPi = 3.14159265358979323846;

// A chain n0 (0,0,0) -> n1 (0,1,0) -> n2 (0,2,0), four vertices:
// v0 fully on n1, v1 fully on n0, v2 fully on n2, v3 half n0 / half n1.
Rig chain_rig() {
  Rig rig;
  rig.joints = {{"n0", -1, {0, 0, 0}}, {"n1", 0, {0, 1, 0}}, {"n2", 1, {0, 2, 0}}};
  rig.mesh.positions = {{1, 1.5f, 0}, {0.5f, 0.5f, 0}, {0.3f, 2.5f, 0}, {0.2f, 1.0f, 0.4f}};
  rig.mesh.normals = {{1, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  rig.skin.joints = {{1, 0, 0, 0}, {0, 0, 0, 0}, {2, 0, 0, 0}, {0, 1, 0, 0}};
  rig.skin.weights = {{1, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}};
  return rig;
}

Eigen::Quaterniond about_z(double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kPi / 180, Eigen::Vector3d::UnitZ()));
}

void expect_near(const Eigen::Vector3f& got, const Eigen::Vector3d& want, double tol = 1e-6) {
  EXPECT_NEAR(got.x(), want.x(), tol);
  EXPECT_NEAR(got.y(), want.y(), tol);
  EXPECT_NEAR(got.z(), want.z(), tol);
}

TEST(PoseRig, IdentityPoseIsTheRestPose) {
  const Rig rig = chain_rig();
  for (const RigPose& pose : {rest_pose(3), RigPose{"empty", {}}}) {
    const PosedMesh posed = pose_rig(rig, pose);
    for (size_t v = 0; v < 4; ++v) {
      expect_near(posed.positions[v], rig.mesh.positions[v].cast<double>());
      expect_near(posed.normals[v], rig.mesh.normals[v].cast<double>());
    }
  }
}

TEST(PoseRig, QuarterTurnOfOneJoint) {
  const Rig rig = chain_rig();
  RigPose pose = rest_pose(3);
  pose.rotation[1] = about_z(90);
  const PosedMesh posed = pose_rig(rig, pose);
  const Eigen::Matrix3d r = about_z(90).toRotationMatrix();
  const Eigen::Vector3d n1(0, 1, 0);
  // v0 (on n1) and v2 (on n2, n1's child) turn about n1 exactly.
  expect_near(posed.positions[0], n1 + r * (Eigen::Vector3d(1, 1.5, 0) - n1));
  expect_near(posed.positions[0], Eigen::Vector3d(-0.5, 2.0, 0));
  expect_near(posed.positions[2], Eigen::Vector3d(-1.5, 1.3, 0));
  expect_near(posed.normals[0], Eigen::Vector3d(0, 1, 0));
  // v1 has no weight for n1 (or its children): it stays.
  expect_near(posed.positions[1], Eigen::Vector3d(0.5, 0.5, 0));
  expect_near(posed.normals[1], Eigen::Vector3d(0, 0, 1));
  // v3 blends linearly: half rest, half turned.
  const Eigen::Vector3d p3(0.2, 1.0, 0.4);
  expect_near(posed.positions[3], 0.5 * p3 + 0.5 * (n1 + r * (p3 - n1)));
  EXPECT_NEAR(posed.normals[3].norm(), 1.0, 1e-6);
}

TEST(PoseRig, RotationsComposeDownTheTree) {
  const Rig rig = chain_rig();
  RigPose pose = rest_pose(3);
  pose.rotation[0] = about_z(90);   // the whole chain swings about the origin...
  pose.rotation[1] = about_z(-90);  // ...and n1 turns back: the upper part points up again
  const PosedMesh posed = pose_rig(rig, pose);
  expect_near(posed.positions[1], Eigen::Vector3d(-0.5, 0.5, 0));  // on n0: turned by 90
  expect_near(posed.positions[2], Eigen::Vector3d(-0.7, 1.5, 0));  // n2 now at (-1, 1, 0)
  expect_near(posed.normals[2], Eigen::Vector3d(1, 0, 0));
  const auto m = joint_skinning_transforms(rig.joints, pose);
  expect_near((m[2] * rig.joints[2].position).cast<float>(), Eigen::Vector3d(-1, 1, 0));
}

TEST(PoseRig, MismatchedSizesAreCallerBugs) {
  Rig rig = chain_rig();
  EXPECT_THROW(pose_rig(rig, rest_pose(2)), std::invalid_argument);
  rig.skin.weights.pop_back();
  EXPECT_THROW(pose_rig(rig, rest_pose(3)), std::invalid_argument);
}

std::vector<RigJoint> toy_joints(const std::string& kind) {
  const ToyModel toy = make_toy_model(kind, 7);
  std::vector<RigJoint> joints;
  for (int i = 0; i < toy.tree.size(); ++i) joints.push_back({toy.tree.names[i], toy.tree.parent[i], toy.nodes[i]});
  return joints;
}

int find(const std::vector<RigJoint>& joints, const std::string& name) {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return int(j);
  return -1;
}

Eigen::Vector3d posed_joint(const std::vector<RigJoint>& joints, const RigPose& pose, const std::string& name) {
  const int j = find(joints, name);
  return joint_skinning_transforms(joints, pose)[j] * joints[j].position;
}

TEST(NamedPoses, Humanoid) {
  const auto joints = toy_joints("humanoid");
  const auto poses = named_poses(joints);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].name, "arms_raised");
  EXPECT_EQ(poses[1].name, "leg_lifted");
  EXPECT_EQ(poses[2].name, "head_turned");
  for (const auto& side : {"l_", "r_"}) {
    const std::string s = side;
    const Eigen::Vector3d shoulder = posed_joint(joints, poses[0], s + "shoulder");
    const Eigen::Vector3d elbow = posed_joint(joints, poses[0], s + "elbow");
    const Eigen::Vector3d hand = posed_joint(joints, poses[0], s + "hand");
    const double arm = (joints[find(joints, s + "elbow")].position - joints[find(joints, s + "shoulder")].position).norm();
    EXPECT_NEAR((elbow - shoulder).norm(), arm, 1e-9);  // rigid
    EXPECT_GT(elbow.y() - shoulder.y(), 0.85 * arm) << s;  // raised
    EXPECT_GT(hand.y(), shoulder.y()) << s;
    EXPECT_NEAR(shoulder.y(), joints[find(joints, s + "shoulder")].position.y(), 1e-12);
  }
  // The left knee swings forward (+Z: the toy faces +Z) and up; the right leg stays.
  const Eigen::Vector3d knee_rest = joints[find(joints, "l_knee")].position;
  const Eigen::Vector3d knee = posed_joint(joints, poses[1], "l_knee");
  EXPECT_GT(knee.z(), knee_rest.z() + 0.01);
  EXPECT_GT(knee.y(), knee_rest.y());
  EXPECT_LT((posed_joint(joints, poses[1], "r_knee") - joints[find(joints, "r_knee")].position).norm(), 1e-12);
  // The head turns about up towards the toy's left (+X); the arms keep their direction.
  const Eigen::Vector3d neck = joints[find(joints, "neck")].position;
  const Eigen::Vector3d head_rest = joints[find(joints, "head")].position;
  const Eigen::Vector3d head = posed_joint(joints, poses[2], "head");
  EXPECT_NEAR(head.y(), head_rest.y(), 1e-12);
  const Eigen::Vector3d arm_rest = joints[find(joints, "l_hand")].position - joints[find(joints, "l_shoulder")].position;
  const Eigen::Vector3d arm_posed = posed_joint(joints, poses[2], "l_hand") - posed_joint(joints, poses[2], "l_shoulder");
  EXPECT_LT((arm_posed - arm_rest).norm(), 1e-12);
  // Turned 50 degrees: the head's horizontal offset from the neck rotates by 50 degrees.
  const Eigen::Vector2d a(head_rest.x() - neck.x(), head_rest.z() - neck.z());
  const Eigen::Vector2d b(head.x() - neck.x(), head.z() - neck.z());
  ASSERT_GT(a.norm(), 1e-4);
  EXPECT_NEAR(std::acos(a.normalized().dot(b.normalized())), 50 * kPi / 180, 1e-6);
}

TEST(NamedPoses, QuadrupedSkipsArmsAndLiftsAFrontPaw) {
  const auto joints = toy_joints("quadruped");
  const auto poses = named_poses(joints);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0].name, "leg_lifted");
  EXPECT_EQ(poses[1].name, "head_turned");
  const Eigen::Vector3d paw_rest = joints[find(joints, "fl_paw")].position;
  const Eigen::Vector3d paw = posed_joint(joints, poses[0], "fl_paw");
  EXPECT_GT(paw.y(), paw_rest.y() + 0.01);
  EXPECT_GT(paw.z(), paw_rest.z());  // the dog faces +Z
  // The nose turns towards +X.
  const Eigen::Vector3d nose = posed_joint(joints, poses[1], "nose");
  EXPECT_GT(nose.x(), joints[find(joints, "nose")].position.x() + 0.01);
}

TEST(NamedPoses, ALegLiftsTowardsTheToysFrontWhateverItsShouldersSay) {
  // The dog turned to face +X, its shoulders and hips moved onto its spine (where the
  // fox's artist put them, and so the person's clicks): the front comes from the elbows
  // and knees (skeleton/toy_facing_yaw.h), and the paw swings towards +X, not along the
  // model frame's +Z.
  std::vector<RigJoint> joints = toy_joints("quadruped");
  for (const char* n : {"fl_shoulder", "fr_shoulder", "bl_hip", "br_hip"}) joints[size_t(find(joints, n))].position.x() = 0;
  const Eigen::AngleAxisd turn(kPi / 2, Eigen::Vector3d::UnitY());  // +Z onto +X
  for (RigJoint& j : joints) j.position = turn * j.position;
  const auto poses = named_poses(joints);
  ASSERT_FALSE(poses.empty());
  ASSERT_EQ(poses[0].name, "leg_lifted");
  const Eigen::Vector3d paw_rest = joints[find(joints, "fl_paw")].position;
  const Eigen::Vector3d paw = posed_joint(joints, poses[0], "fl_paw");
  EXPECT_GT(paw.x(), paw_rest.x() + 0.01);                 // forward
  EXPECT_LT(std::abs(paw.z() - paw_rest.z()), 0.25 * (paw.x() - paw_rest.x()));  // not sideways
  EXPECT_GT(paw.y(), paw_rest.y() + 0.01);
}

TEST(NamedPoses, UnknownNamesGiveNoPoses) {
  std::vector<RigJoint> joints = {{"root", -1, {0, 0, 0}}, {"tip", 0, {0, 1, 0}}};
  EXPECT_TRUE(named_poses(joints).empty());
}

}  // namespace
