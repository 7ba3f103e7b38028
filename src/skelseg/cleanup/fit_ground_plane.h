// Robust ground plane from 3+ world points (paper 5.1: the user's ground points).
//
// In : points (world, m); camera centres (world, m) to orient the normal; options;
//      the file and field to name in errors (e.g. "annotations.json", "/ground/points").
// Out: GroundPlane: unit normal n and offset d with n.x + d = 0 (world), oriented so
//      that most camera centres lie on the positive side (ties: the larger sum of signed
//      distances); rms residual (m) of the inliers; indices of inliers and rejected points.
// Method: RANSAC over point triples (every triple when there are at most
//   options.max_ransac_iterations of them, else that many triples drawn by a seeded
//   mt19937_64: deterministic), scored by inlier count then by the sum of squared
//   inlier residuals; then least squares (SVD of the centred inliers), re-selecting
//   inliers against the refined plane a few times.
// Errors (InputError naming file:field): fewer than 3 points, non-finite points, or
//   points (or the consensus inliers) that are coincident or lie on one line within
//   options.degenerate_tolerance (m, rms distance from their best-fit line).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace skelseg {

struct GroundPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, towards the cameras
  double offset = 0;                                  // d in n.x + d = 0 (m)
  double rms = 0;                                     // m, over inliers
  std::vector<int> inliers;                           // indices into the input points
  std::vector<int> rejected;

  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
  Eigen::Vector4d coefficients() const { return {normal.x(), normal.y(), normal.z(), offset}; }
};

struct GroundPlaneOptions {
  double inlier_threshold = 0.003;      // m; a point farther from the plane is rejected
  int max_ransac_iterations = 1000;     // triples tried (all of them when fewer exist)
  std::uint64_t seed = 20190601;        // RNG seed when sampling (determinism)
  double degenerate_tolerance = 0.001;  // m; rms distance from a line below which points are "on a line"
  int refinement_rounds = 3;            // least-squares / inlier re-selection rounds
};

GroundPlane fit_ground_plane(const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& camera_centres,
                             const GroundPlaneOptions& options, const std::string& error_file,
                             const std::string& error_field);

// Turns a given plane (a, b, c, d; any non-zero normal) into a GroundPlane oriented
// towards the cameras, rms 0, no inliers. A zero or non-finite normal is an InputError.
GroundPlane orient_ground_plane(const Eigen::Vector4d& plane,
                                const std::vector<Eigen::Vector3d>& camera_centres,
                                const std::string& error_file, const std::string& error_field);

}  // namespace skelseg
