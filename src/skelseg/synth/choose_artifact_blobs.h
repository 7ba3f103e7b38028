// Spurious inner surfaces for a synthetic scan (paper Fig. 2b: KinectFusion's
// internal artefacts), chosen deep inside the toy.
//
// In : the toy model (model frame), how many blobs (0 = none), the camera count,
//      a stream key (seed-deterministic).
// Out: blobs: spheres (model frame, m) lying inside the toy with at least
//      kArtifactBlobClearance of toy between the sphere and the toy's surface (so
//      their fused surface is beyond a 4-voxel truncation band of the real
//      surface), each with the frames that "see" it (see inject_artifact_depth.h).
// Method: blob b sits on the axis of one of the fattest primitives (radius at
//   least 60% of the fattest), at a seed-chosen point along it, with radius 30% of
//   the primitive's radius there, shrunk to keep the clearance. Its frames are
//   kArtifactFramesPerBlob frames spread evenly over the frame order from a
//   seed-chosen first frame.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "skelseg/synth/toy_model.h"

namespace skelseg {

constexpr double kArtifactBlobClearance = 0.012;  // m of toy between a blob and the surface
constexpr int kArtifactFramesPerBlob = 3;

struct ArtifactBlob {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // model frame (m)
  double radius = 0;                                 // m
  std::vector<int> frames;                           // frame indices whose depth sees it
};

std::vector<ArtifactBlob> choose_artifact_blobs(const ToyModel& model, int count, int cameras,
                                                uint64_t key);

}  // namespace skelseg
