#include "skelseg/segment/assign_bones.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "skelseg/segment/relative_bone_costs.h"

namespace skelseg {

// The bone's hull with its parent-end sphere no bigger than its child-end sphere. A
// branching node's sphere is sized for the body there (a pelvis, a chest, a head), not
// for each bone leaving it; judged by the full hull, a thin branch (tail, hip, nose,
// shoulder) would win the whole sphere it starts in.
BoneShape judged_bone_shape(const BoneShape& sh) {
  return BoneShape(sh.c1, std::min(sh.r1, sh.r2), sh.c2, sh.r2);
}

BoneAssignment assign_bones(const std::vector<std::vector<float>>& distances,
                            const SolidIndex* index, const std::vector<BoneShape>* shapes,
                            const AssignOptions& options) {
  BoneAssignment out;
  const size_t nb = distances.size();
  out.voxels_per_bone.assign(nb, 0);
  if (nb == 0) return out;
  const size_t n = distances[0].size();
  for (const auto& d : distances)
    if (d.size() != n)
      throw std::invalid_argument("assign_bones: distance fields of different lengths");
  const bool tie_break = index != nullptr && shapes != nullptr;
  if (tie_break && (shapes->size() != nb || size_t(index->size()) != n))
    throw std::invalid_argument("assign_bones: shapes or index do not match the distance fields");
  out.bone.assign(n, -1);
  std::vector<BoneShape> judged;
  if (tie_break)
    for (const BoneShape& sh : *shapes) judged.push_back(judged_bone_shape(sh));
  const bool relative = tie_break && options.relative_softening_m >= 0;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t s = r.begin(); s != r.end(); ++s) {
      if (relative) {
        const Eigen::Vector3d p = index->center_world(static_cast<int32_t>(s));
        double best = std::numeric_limits<double>::infinity(), deepest = best;
        int32_t best_bone = -1;
        for (size_t b = 0; b < nb; ++b) {
          const float d = distances[b][s];
          if (!std::isfinite(d)) continue;
          const double c = relative_bone_cost(judged[b], p, d, options.relative_softening_m);
          if (c < best) {
            best = c, best_bone = static_cast<int32_t>(b);
            deepest = judged[b].signed_distance(p);
          } else if (c == best) {
            const double sd = judged[b].signed_distance(p);
            if (sd < deepest) deepest = sd, best_bone = static_cast<int32_t>(b);
          }
        }
        out.bone[s] = best_bone;
        continue;
      }
      float best = std::numeric_limits<float>::infinity();
      int32_t best_bone = -1;
      int ties = 0;
      for (size_t b = 0; b < nb; ++b) {
        const float d = distances[b][s];
        if (d < best) {  // strict: ties keep the lower bone
          best = d;
          best_bone = static_cast<int32_t>(b);
          ties = 1;
        } else if (d == best && best_bone >= 0) {
          ++ties;
        }
      }
      if (tie_break && ties > 1) {
        const Eigen::Vector3d p = index->center_world(static_cast<int32_t>(s));
        double deepest = std::numeric_limits<double>::infinity();
        for (size_t b = 0; b < nb; ++b)
          if (distances[b][s] == best) {
            const double sd = judged[b].signed_distance(p);
            if (sd < deepest) {
              deepest = sd;
              best_bone = static_cast<int32_t>(b);
            }
          }
      }
      out.bone[s] = best_bone;
    }
  });
  for (const int32_t b : out.bone) {
    if (b < 0)
      ++out.unreachable;
    else
      ++out.voxels_per_bone[b];
  }
  return out;
}

}  // namespace skelseg
