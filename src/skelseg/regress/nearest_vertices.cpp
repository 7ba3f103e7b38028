#include "skelseg/regress/nearest_vertices.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "skelseg/regress/uniform_grid.h"

namespace skelseg {

std::vector<int32_t> nearest_vertices(const std::vector<Eigen::Vector3f>& queries,
                                      const std::vector<Eigen::Vector3f>& targets) {
  std::vector<int32_t> out(queries.size(), -1);
  if (targets.empty()) return out;
  std::vector<Eigen::AlignedBox3d> boxes;
  boxes.reserve(targets.size());
  Eigen::AlignedBox3d all;
  for (const auto& t : targets) {
    boxes.emplace_back(t.cast<double>(), t.cast<double>());
    all.extend(t.cast<double>());
  }
  // About two points per occupied cell on a surface: the cell from the area per point.
  const Eigen::Vector3d s = all.sizes();
  const double area = 2 * (s.x() * s.y() + s.y() * s.z() + s.z() * s.x());
  const double cell = std::max(1e-9, std::sqrt(2 * std::max(area, 1e-18) / double(targets.size())));
  const UniformGrid grid = build_uniform_grid(boxes, cell);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, queries.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t q = r.begin(); q != r.end(); ++q) {
      const Eigen::Vector3d p = queries[q].cast<double>();
      out[q] = nearest_in_grid(grid, p, [&](int32_t t) { return (targets[size_t(t)].cast<double>() - p).norm(); }).first;
    }
  });
  return out;
}

}  // namespace skelseg
