// Global colour levelling across texture chart seams (Waechter, Moehrle and Goesele 2014,
// section 5.1): an additive RGB offset per (vertex, chart) so that a vertex shared by
// two charts takes nearly one colour from both, while each chart's offsets vary smoothly.
//
// In : per node (a vertex as one chart sees it) its colour sample f (RGB, 0-255); seams:
//      pairs of nodes that are one vertex in two charts; edges: pairs of nodes that are
//      neighbours within one chart; options.
// Out: per node the offset g (RGB, 0-255 units) minimising
//        sum_seams |f_i + g_i - f_j - g_j|^2 + smoothness * sum_edges |g_i - g_j|^2
//        + anchor * sum_nodes |g_i|^2,
//      (the anchor makes it unique: a chart with no seam keeps offset 0), solved exactly
//      (sparse Cholesky, Eigen's SimplicialLDLT; the three channels share the matrix),
//      robustly: robust_iterations solves, each weighting every seam term by Tukey's
//      biweight of its residual r (for the first solve: its gap as given; then after the
//      solve before), (1 - (r/c)^2)^2
//      below c and 0 above, c = max(robust_scale, 4.685 x 1.4826 x the residuals' median
//      absolute deviation) (robust_scale 0: one plain solve). A seam vertex seen across an
//      occlusion edge, or on a stripe's edge a pixel off in one photo, differs by 100 or
//      more; a chart's exposure step is shared by all its seams, so it sets the spread.
//      fixed (optional, parallel to sample): nodes whose offset is given (in `offset`,
//      same size) and stays; the terms that join a free node to a fixed one pull only
//      the free one (the texture's fused-colour charts follow the photos, not the reverse).
// Errors: std::invalid_argument for a node index out of range (a caller bug).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

namespace skelseg {

struct SeamLevelOptions {
  double smoothness = 10.0;  // Waechter et al.'s 1 / lambda with lambda = 0.1
  double anchor = 1e-4;
  double robust_scale = 10.0;  // RGB distance (0-255)
  int robust_iterations = 4;
};

std::vector<Eigen::Vector3f> level_chart_seams(const std::vector<Eigen::Vector3f>& sample,
                                               const std::vector<std::pair<int32_t, int32_t>>& seams,
                                               const std::vector<std::pair<int32_t, int32_t>>& edges,
                                               const SeamLevelOptions& options = {},
                                               const std::vector<uint8_t>* fixed = nullptr,
                                               const std::vector<Eigen::Vector3f>* fixed_offset = nullptr);

}  // namespace skelseg
