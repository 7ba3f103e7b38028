// A procedural plush toy with ground truth: analytic primitives, each labelled
// with its skeleton bone, standing on a ground slab.
//
// In : the toy kind ("humanoid": a bear with a big head, arms pressed against the
//      belly and legs touching; "quadruped": a dog whose left and right legs touch)
//      and a seed that jitters proportions (every contact is re-solved afterwards).
// Out: the model in the model frame: +Y up (ground normal), origin on the ground
//      under the toy, metres. About 0.19-0.2 m tall/long, fits a 0.25 m cube at
//      any tilt up to 45 degrees. Contacts (arm/belly, left/right legs) overlap by
//      kContactOverlap so a 2 mm voxel grid fuses them.
// The skeleton follows FORMATS.md section 2 exactly (node names and order);
// a primitive's bone is an index into tree.bones() (child-node order).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "skelseg/core/skeleton.h"
#include "skelseg/synth/primitive.h"

namespace skelseg {

struct RiggedToy;  // synth/rigged_toy.h

constexpr double kContactOverlap = 0.0015;  // m, depth of the arm/belly and leg/leg overlaps

struct ToyModel {
  std::string kind;                    // "humanoid" or "quadruped"
  SkeletonTree tree;                   // the template, FORMATS.md section 2
  std::vector<Eigen::Vector3d> nodes;  // joint centres, model frame (m), parallel to tree.names
  std::vector<double> node_radii;      // node sphere radii (m), from the primitives there
  std::vector<Primitive> primitives;   // the toy is their union (none for a rigged character)
  // An artist's posed character instead of primitives (`skelseg synth --model`); then kind
  // is "model" and tree, nodes and node_radii are the rigged toy's.
  std::shared_ptr<const RiggedToy> rigged;
  // The ground slab: an axis-aligned box in the model frame whose top face is y = 0.
  Eigen::Vector3d slab_min = Eigen::Vector3d(-0.2, -0.02, -0.2);
  Eigen::Vector3d slab_max = Eigen::Vector3d(0.2, 0.0, 0.2);
};

// The humanoid or quadruped template tree; anything else is an InputError.
SkeletonTree toy_skeleton(const std::string& kind);

// girth (humanoid only; default 1 = the standard toy, bit for bit) multiplies every
// radius (limbs, belly, head, node spheres) at the same joint positions; contacts are
// re-solved from the new radii, so the paws still press on the belly and the legs still
// touch. A chubby bear for the benchmark's large case (1.55: about 265k solid voxels at
// 128^3 over a 0.25 m cube, the paper's Bear_white2 size; 1: 86.5k). Outside (0.5, 2], or != 1 for the quadruped: InternalError.
ToyModel make_toy_model(const std::string& kind, uint64_t seed, double girth = 1.0);

// Signed distance (m) to the toy (union of primitives, slab excluded), model frame.
// Exact outside the toy; inside, never deeper than the truth. `nearest` receives
// the index of the primitive with the smallest distance. For a rigged character: the
// distance to its nearest triangle, negative behind that triangle's face (artist meshes
// need not be closed, so this is a sign by the nearest face); `nearest` receives -1.
double toy_sdf(const ToyModel& model, const Eigen::Vector3d& x_model, int* nearest = nullptr);

// Exact signed distance (m) to the ground slab box, model frame.
double slab_sdf(const ToyModel& model, const Eigen::Vector3d& x_model);

// The primitive named `name`; an InternalError when absent.
const Primitive& find_primitive(const ToyModel& model, const std::string& name);

}  // namespace skelseg
