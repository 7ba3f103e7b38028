#include "skelseg/skin/weigh_by_bone_radius.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skelseg {

void weigh_by_bone_radius(std::vector<std::vector<float>>& weight, const SolidIndex& index,
                          const std::vector<BoneShape>& judged, double sigma) {
  if (!(sigma > 0) || !std::isfinite(sigma)) throw std::invalid_argument("weigh_by_bone_radius: sigma must be > 0");
  if (weight.size() != judged.size()) throw std::invalid_argument("weigh_by_bone_radius: one shape per bone");
  for (const auto& w : weight)
    if (w.size() != size_t(index.size())) throw std::invalid_argument("weigh_by_bone_radius: weights not sized to the solid");
  constexpr double kSofteningM = 0.001;
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, index.size(), 4096), [&](const tbb::blocked_range<int32_t>& r) {
    std::vector<double> scaled(judged.size());
    for (int32_t v = r.begin(); v != r.end(); ++v) {
      const Eigen::Vector3d p = index.center_world(v);
      double total = 0;
      for (size_t b = 0; b < judged.size(); ++b) {
        const double w = weight[b][size_t(v)];
        scaled[b] = 0;
        if (!(w > 0)) continue;
        const BoneShape& j = judged[b];
        const Eigen::Vector3d e = j.c2 - j.c1;
        const double t = e.squaredNorm() > 0 ? std::clamp((p - j.c1).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
        const double radius = j.r1 + t * (j.r2 - j.r1) + kSofteningM;
        const double x = std::max(0.0, (p - (j.c1 + t * e)).norm() / radius - 1.0) / sigma;
        scaled[b] = w * std::exp(-x * x);
        total += scaled[b];
      }
      if (!(total > 0)) continue;
      for (size_t b = 0; b < judged.size(); ++b)
        if (weight[b][size_t(v)] > 0) weight[b][size_t(v)] = float(scaled[b] / total);
    }
  });
}

}  // namespace skelseg
