#include "skelseg/synth/inject_artifact_depth.h"

#include <algorithm>
#include <cmath>

namespace skelseg {

size_t inject_artifact_depth(RenderedView& view, const std::vector<ArtifactBlob>& blobs,
                             const Intrinsics& K, const Eigen::Isometry3d& camera_to_model,
                             int frame) {
  std::vector<const ArtifactBlob*> seen;
  for (const auto& b : blobs)
    if (std::find(b.frames.begin(), b.frames.end(), frame) != b.frames.end()) seen.push_back(&b);
  if (seen.empty()) return 0;

  const Eigen::Matrix3d R = camera_to_model.linear();
  const Eigen::Vector3d o = camera_to_model.translation();
  size_t changed = 0;
  for (int y = 0; y < view.height; ++y) {
    for (int x = 0; x < view.width; ++x) {
      const size_t idx = static_cast<size_t>(y) * view.width + x;
      if (view.hit[idx] < 0) continue;  // only rays through the toy
      const Eigen::Vector3d d_cam = Eigen::Vector3d((x - K.cx) / K.fx, (y - K.cy) / K.fy, 1.0).normalized();
      const Eigen::Vector3d d = R * d_cam;
      double best = 0;
      for (const ArtifactBlob* b : seen) {
        const Eigen::Vector3d oc = o - b->centre;
        const double half_b = oc.dot(d), c = oc.squaredNorm() - b->radius * b->radius;
        const double disc = half_b * half_b - c;
        if (disc < 0) continue;
        const double z = (-half_b - std::sqrt(disc)) * d_cam.z();
        if (z > view.depth[idx] && (best == 0 || z < best)) best = z;
      }
      if (best > 0) {
        view.depth[idx] = best;
        ++changed;
      }
    }
  }
  return changed;
}

}  // namespace skelseg
