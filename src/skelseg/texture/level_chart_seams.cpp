#include "skelseg/texture/level_chart_seams.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>

#include "skelseg/core/error.h"

namespace skelseg {

std::vector<Eigen::Vector3f> level_chart_seams(const std::vector<Eigen::Vector3f>& sample,
                                               const std::vector<std::pair<int32_t, int32_t>>& seams,
                                               const std::vector<std::pair<int32_t, int32_t>>& edges,
                                               const SeamLevelOptions& options, const std::vector<uint8_t>* fixed,
                                               const std::vector<Eigen::Vector3f>* fixed_offset) {
  const int64_t n = int64_t(sample.size());
  if (fixed && (fixed->size() != sample.size() || !fixed_offset || fixed_offset->size() != sample.size()))
    throw std::invalid_argument("level_chart_seams: fixed nodes not parallel to the samples");
  std::vector<Eigen::Vector3f> offset(sample.size(), Eigen::Vector3f::Zero());
  if (fixed) offset = *fixed_offset;
  auto is_fixed = [&](int32_t i) { return fixed && (*fixed)[size_t(i)]; };
  // Free nodes are renumbered 0..m-1.
  std::vector<int64_t> unknown(sample.size(), -1);
  int64_t m = 0;
  for (int64_t i = 0; i < n; ++i)
    if (!is_fixed(int32_t(i))) unknown[size_t(i)] = m++;
  if (m == 0 || seams.empty()) return offset;
  auto check = [&](const std::pair<int32_t, int32_t>& p) {
    if (p.first < 0 || p.second < 0 || p.first >= n || p.second >= n)
      throw std::invalid_argument("level_chart_seams: a node index is out of range");
  };
  for (const auto& s : seams) check(s);
  for (const auto& e : edges) check(e);
  // Iteratively reweighted least squares: a seam whose two sides disagree by far more than
  // the others (an occlusion edge, a stripe a pixel off) drops out, while a chart's
  // consistent exposure step holds. (Cauchy weights, which never reach 0, and a plain
  // first solve let the many outliers of a clean scan shift whole charts: the fox's photo
  // error went from 1.36 unlevelled to 2.51, and 2.19.)
  std::vector<double> seam_weight(seams.size(), 1.0);
  const int rounds = options.robust_scale > 0 ? std::max(1, options.robust_iterations) : 1;
  // The matrix's pattern is the same every round (weights shrink, never to 0): the fill-in
  // reducing ordering is computed once.
  // Tukey's biweight of each seam's residual under the current offsets: a seam whose
  // residual exceeds c counts for nothing; c from the residuals' median absolute deviation
  // (4.685 x 1.4826 MAD, the usual constants), at least robust_scale.
  auto reweigh = [&] {
    std::vector<double> residual(seams.size());
    for (size_t k = 0; k < seams.size(); ++k) {
      const auto [i, j] = seams[k];
      residual[k] = (sample[size_t(i)] + offset[size_t(i)] - sample[size_t(j)] - offset[size_t(j)]).norm();
    }
    std::vector<double> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
    const double c = std::max(options.robust_scale, 4.685 * 1.4826 * sorted[sorted.size() / 2]);
    for (size_t k = 0; k < seams.size(); ++k) {
      const double x = residual[k] / c;
      seam_weight[k] = x < 1 ? (1 - x * x) * (1 - x * x) : 0.0;
    }
  };
  // The first weights from the samples as they are (offsets 0, or the fixed ones).
  if (options.robust_scale > 0) reweigh();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  for (int round = 0; round < rounds; ++round) {
    // Each term is w |g_i - g_j - d|^2; normal equations A g = b over the free nodes.
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(size_t(m) + 4 * (seams.size() + edges.size()));
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, 3);
    for (int64_t i = 0; i < m; ++i) entries.emplace_back(i, i, options.anchor);
    auto add_term = [&](int32_t i, int32_t j, double w, const Eigen::Vector3d& d) {
      const int64_t ui = unknown[size_t(i)], uj = unknown[size_t(j)];
      if (ui >= 0 && uj >= 0) {
        entries.emplace_back(ui, ui, w);
        entries.emplace_back(uj, uj, w);
        entries.emplace_back(ui, uj, -w);
        entries.emplace_back(uj, ui, -w);
        b.row(ui) += w * d.transpose();
        b.row(uj) -= w * d.transpose();
      } else if (ui >= 0) {  // g_j fixed: w |g_i - (g_j + d)|^2
        entries.emplace_back(ui, ui, w);
        b.row(ui) += w * (offset[size_t(j)].cast<double>() + d).transpose();
      } else if (uj >= 0) {  // g_i fixed: w |g_j - (g_i - d)|^2
        entries.emplace_back(uj, uj, w);
        b.row(uj) += w * (offset[size_t(i)].cast<double>() - d).transpose();
      }
    };
    // A seam wants f_i + g_i = f_j + g_j: g_i - g_j = f_j - f_i.
    for (size_t k = 0; k < seams.size(); ++k)
      add_term(seams[k].first, seams[k].second, seam_weight[k],
               (sample[size_t(seams[k].second)] - sample[size_t(seams[k].first)]).cast<double>());
    for (const auto& e : edges) add_term(e.first, e.second, options.smoothness, Eigen::Vector3d::Zero());
    Eigen::SparseMatrix<double> A(m, m);
    A.setFromTriplets(entries.begin(), entries.end());
    // The pattern is kept when a weight reaches 0 (the entry stays, valued 0).
    if (round == 0) solver.analyzePattern(A);
    solver.factorize(A);
    // A is positive definite (anchor > 0): a failure is the allocator's.
    if (solver.info() != Eigen::Success) throw InternalError("level_chart_seams: the factorisation failed");
    const Eigen::MatrixXd g = solver.solve(b);
    for (int64_t i = 0; i < n; ++i)
      if (unknown[size_t(i)] >= 0) offset[size_t(i)] = g.row(unknown[size_t(i)]).transpose().cast<float>();
    if (options.robust_scale > 0) reweigh();
  }
  return offset;
}

}  // namespace skelseg
