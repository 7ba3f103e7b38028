#include "skelseg/segment/relative_bone_costs.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "skelseg/segment/assign_bones.h"

namespace skelseg {

double relative_bone_cost(const BoneShape& judged, const Eigen::Vector3d& p, double d, double k) {
  if (!std::isfinite(d)) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d e = judged.c2 - judged.c1;
  const double t = e.squaredNorm() > 0 ? std::clamp((p - judged.c1).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
  const double r = judged.r1 + t * (judged.r2 - judged.r1);
  if (d > 0) return (r + d) / (r + k);
  return (p - (judged.c1 + t * e)).norm() / (r + k);
}

std::vector<std::vector<float>> relative_bone_costs(const std::vector<std::vector<float>>& distances,
                                                    const SolidIndex& index, const std::vector<BoneShape>& shapes,
                                                    double k) {
  if (shapes.size() != distances.size()) throw std::invalid_argument("relative_bone_costs: one shape per field");
  std::vector<std::vector<float>> costs(distances.size());
  for (size_t b = 0; b < distances.size(); ++b) {
    if (distances[b].size() != size_t(index.size())) throw std::invalid_argument("relative_bone_costs: field of the wrong length");
    const BoneShape judged = judged_bone_shape(shapes[b]);
    costs[b].resize(distances[b].size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, distances[b].size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t s = r.begin(); s != r.end(); ++s)
        costs[b][s] = float(relative_bone_cost(judged, index.center_world(int32_t(s)), distances[b][s], k));
    });
  }
  return costs;
}

}  // namespace skelseg
