// A few named preview poses built from the joints' names and rest positions, so the
// report can show how the rig animates (the paper's pilot users asked for this, 6.3).
//
// In : the rig's joints (names as the skeleton nodes, model frame: +Y up, m).
// Out: those of the following poses whose joints are all present, in this order:
//   "arms_raised"  l_shoulder and r_shoulder: each upper arm (shoulder -> elbow) turned
//                  onto the direction up + 0.35 * outward (outward = horizontal shoulder
//                  offset from its parent), whatever the rest pose.
//   "leg_lifted"   humanoid l_hip (hip -> knee) or else quadruped fl_shoulder (shoulder ->
//                  elbow): the limb swung forward and up by 70 degrees about the lateral
//                  axis. Forward: the toy's front from its left/right node pairs
//                  (skeleton/toy_facing_yaw.h), as the annotator named them.
//   "head_turned"  neck, when it has a child named head: 50 degrees about up (to the
//                  toy's left). On the humanoid the neck joint also owns the shoulder
//                  bones (a joint moves the bones leaving it), so l_/r_shoulder get the
//                  inverse turn to keep the arms' orientation; the chest top and the
//                  shoulder joints still swing with the neck.
// Rotations are local (pose_rig.h); joints not named above stay at identity.
#pragma once

#include <vector>

#include "skelseg/core/rig.h"
#include "skelseg/skin/pose_rig.h"

namespace skelseg {

std::vector<RigPose> named_poses(const std::vector<RigJoint>& joints);

}  // namespace skelseg
