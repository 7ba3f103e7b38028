#include "skelseg/regress/distances_to_surface.h"

#include <tbb/parallel_for.h>

#include <limits>
#include <stdexcept>

#include "skelseg/regress/uniform_grid.h"

namespace skelseg {

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // a degenerate triangle: its nearest edge point
    Eigen::Vector3d best = a;
    for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      const double len2 = (v - u).squaredNorm();
      const double t = len2 > 0 ? std::min(1.0, std::max(0.0, (p - u).dot(v - u) / len2)) : 0.0;
      const Eigen::Vector3d q = u + t * (v - u);
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

std::vector<double> distances_to_surface(const std::vector<Eigen::Vector3f>& queries,
                                         const std::vector<Eigen::Vector3f>& positions,
                                         const std::vector<std::array<int32_t, 3>>& triangles) {
  std::vector<double> out(queries.size(), std::numeric_limits<double>::infinity());
  if (triangles.empty()) return out;
  std::vector<Eigen::AlignedBox3d> boxes(triangles.size());
  double size_sum = 0;
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int32_t i : triangles[t]) {
      if (i < 0 || size_t(i) >= positions.size())
        throw std::invalid_argument("distances_to_surface: triangle index out of range");
      boxes[t].extend(positions[size_t(i)].cast<double>());
    }
    size_sum += boxes[t].sizes().maxCoeff();
  }
  const double cell = std::max(1e-9, 2 * size_sum / double(triangles.size()));
  const UniformGrid grid = build_uniform_grid(boxes, cell);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, queries.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t q = r.begin(); q != r.end(); ++q) {
      const Eigen::Vector3d p = queries[q].cast<double>();
      out[q] = nearest_in_grid(grid, p, [&](int32_t t) {
                 const auto& tri = triangles[size_t(t)];
                 return (closest_point_on_triangle(p, positions[size_t(tri[0])].cast<double>(),
                                                   positions[size_t(tri[1])].cast<double>(),
                                                   positions[size_t(tri[2])].cast<double>()) - p).norm();
               }).second;
    }
  });
  return out;
}

}  // namespace skelseg
