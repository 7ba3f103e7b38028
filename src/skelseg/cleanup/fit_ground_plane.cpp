#include "skelseg/cleanup/fit_ground_plane.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

struct Fit {
  Eigen::Vector3d normal;
  double offset;
};

// Least-squares plane and the rms distance of the points from their best line:
// the second singular value of the centred points says how far from a line they are.
Fit least_squares(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& use,
                  double* line_rms) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : use) centroid += points[i];
  centroid /= static_cast<double>(use.size());
  Eigen::MatrixX3d centred(use.size(), 3);
  for (size_t k = 0; k < use.size(); ++k) centred.row(k) = (points[use[k]] - centroid).transpose();
  Eigen::JacobiSVD<Eigen::MatrixX3d> svd(centred, Eigen::ComputeFullV);
  if (line_rms) *line_rms = svd.singularValues()(1) / std::sqrt(static_cast<double>(use.size()));
  const Eigen::Vector3d n = svd.matrixV().col(2).normalized();
  return {n, -n.dot(centroid)};
}

void orient(GroundPlane* plane, const std::vector<Eigen::Vector3d>& cameras) {
  int positive = 0, negative = 0;
  double sum = 0;
  for (const auto& c : cameras) {
    const double s = plane->signed_distance(c);
    positive += s > 0;
    negative += s < 0;
    sum += s;
  }
  if (negative > positive || (negative == positive && sum < 0)) {
    plane->normal = -plane->normal;
    plane->offset = -plane->offset;
  }
}

}  // namespace

GroundPlane fit_ground_plane(const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& camera_centres,
                             const GroundPlaneOptions& options, const std::string& error_file,
                             const std::string& error_field) {
  const int n = static_cast<int>(points.size());
  if (n < 3) {
    throw InputError(error_file, error_field,
                     "a ground plane needs at least 3 points, got " + std::to_string(n));
  }
  for (int i = 0; i < n; ++i) {
    if (!points[i].allFinite()) {
      throw InputError(error_file, error_field,
                       "ground point " + std::to_string(i) + " is not finite");
    }
  }
  auto degenerate_error = [&](const std::string& which) {
    std::ostringstream s;
    s << which << " are coincident or lie on one line (within " << options.degenerate_tolerance * 1000
      << " mm), so they do not define a plane; give points spread over the ground";
    return InputError(error_file, error_field, s.str());
  };
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  double line_rms = 0;
  least_squares(points, all, &line_rms);
  if (line_rms < options.degenerate_tolerance) throw degenerate_error("the ground points");

  // RANSAC: candidate planes through triples.
  const double threshold = options.inlier_threshold;
  int best_count = -1;
  double best_cost = 0;
  Fit best{Eigen::Vector3d::UnitZ(), 0};
  auto consider = [&](int a, int b, int c) {
    const Eigen::Vector3d e1 = points[b] - points[a], e2 = points[c] - points[a];
    const Eigen::Vector3d cross = e1.cross(e2);
    // Height of the triangle over its longest edge: skip needle-like triples.
    const double longest = std::max({e1.norm(), e2.norm(), (points[c] - points[b]).norm()});
    if (longest == 0 || cross.norm() / longest < options.degenerate_tolerance) return;
    const Eigen::Vector3d normal = cross.normalized();
    const double offset = -normal.dot(points[a]);
    int count = 0;
    double cost = 0;
    for (const auto& p : points) {
      const double r = std::abs(normal.dot(p) + offset);
      if (r <= threshold) ++count, cost += r * r;
    }
    if (count > best_count || (count == best_count && cost < best_cost)) {
      best_count = count, best_cost = cost, best = {normal, offset};
    }
  };
  const double triples = static_cast<double>(n) * (n - 1) * (n - 2) / 6.0;
  if (triples <= options.max_ransac_iterations) {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        for (int c = b + 1; c < n; ++c) consider(a, b, c);
  } else {
    std::mt19937_64 rng(options.seed);
    for (int it = 0; it < options.max_ransac_iterations; ++it) {
      const int a = static_cast<int>(rng() % n);
      int b = static_cast<int>(rng() % (n - 1));
      if (b >= a) ++b;
      int c = static_cast<int>(rng() % (n - 2));
      if (c >= std::min(a, b)) ++c;
      if (c >= std::max(a, b)) ++c;
      consider(a, b, c);
    }
  }
  if (best_count < 3) throw degenerate_error("the ground points");

  // Least squares on the inliers, re-selecting them against the refined plane.
  GroundPlane plane;
  Fit fit = best;
  std::vector<int> inliers;
  for (int round = 0; round <= options.refinement_rounds; ++round) {
    std::vector<int> selected;
    for (int i = 0; i < n; ++i) {
      if (std::abs(fit.normal.dot(points[i]) + fit.offset) <= threshold) selected.push_back(i);
    }
    if (selected.size() < 3 || selected == inliers) break;
    inliers = selected;
    fit = least_squares(points, inliers, &line_rms);
    if (line_rms < options.degenerate_tolerance) {
      throw degenerate_error("the points agreeing on a plane (" + std::to_string(inliers.size()) +
                             " of " + std::to_string(n) + ")");
    }
  }
  plane.normal = fit.normal;
  plane.offset = fit.offset;
  plane.inliers = inliers;
  double sum2 = 0;
  for (int i : inliers) sum2 += std::pow(plane.signed_distance(points[i]), 2);
  plane.rms = std::sqrt(sum2 / static_cast<double>(inliers.size()));
  size_t k = 0;
  for (int i = 0; i < n; ++i) {
    if (k < inliers.size() && inliers[k] == i) ++k;
    else plane.rejected.push_back(i);
  }
  orient(&plane, camera_centres);
  return plane;
}

GroundPlane orient_ground_plane(const Eigen::Vector4d& coefficients,
                                const std::vector<Eigen::Vector3d>& camera_centres,
                                const std::string& error_file, const std::string& error_field) {
  const Eigen::Vector3d normal = coefficients.head<3>();
  const double norm = normal.norm();
  if (!coefficients.allFinite() || !(norm > 0)) {
    throw InputError(error_file, error_field, "the plane's normal (a, b, c) must be finite and non-zero");
  }
  GroundPlane plane;
  plane.normal = normal / norm;
  plane.offset = coefficients.w() / norm;
  orient(&plane, camera_centres);
  return plane;
}

}  // namespace skelseg
