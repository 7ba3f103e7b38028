// A bounding-volume hierarchy over a triangle mesh: the first hit of a ray and the
// closest surface point of a point. The synthetic-scan generator ray-casts depth images
// of artist meshes with it and reads labels and colours at surface points.
//
// In : vertex positions (m, any frame) and triangles (three vertex indices each; the
//      winding does not matter, both faces count). A vertex index outside
//      [0, positions.size()) or a non-finite position used by a triangle is an
//      InternalError (skelseg/core/error.h): the caller built a broken mesh.
//      Zero-area triangles are allowed (coincident or collinear corners, or slivers whose
//      corner angle at A has a sine below 1e-8): rays never hit them, closest_point
//      treats them as their three edges, and face_normal gives zero.
// Out: intersect: the nearest hit with t in [t_min, t_max] along o + t d (t in units of
//      |d|, so metres when d is unit) and its barycentric (u, v):
//      point = (1-u-v) A + u B + v C. Without a hit, *hit is left as it was. hit may be
//      null: then the answer is only whether anything is hit, found sooner (shadow rays).
//      closest_point: the exact closest point over all triangles, its barycentric
//      coordinates (weights of A, B, C, summing to 1) and its distance (m); only points
//      with distance <= max_distance are looked for, and triangle is -1 (point and
//      barycentric zero, distance +infinity) when there is none or the mesh is empty.
//      Of triangles exactly as close (a shared corner), one with area wins over a
//      zero-area one, whose face_normal would be zero. closest_facing_point: the same
//      among the triangles whose front (CCW) faces a given direction; two sheets a voxel
//      apart (a forearm's underside lying on a belly's skin) face opposite ways.
// How: boxes split by a binned surface-area heuristic on the longest axis of the
//      centroids (median split below a depth, so the depth stays bounded), leaves of at
//      most four triangles, one flat depth-first node array; queries walk it with a
//      small fixed stack, nearer child first, pruning boxes against the best so far.
//      Rays: Möller–Trumbore in double. Points: Ericson's region test (Real-Time Collision
//      Detection 5.1.5). Deterministic; const queries keep no state, so any number of
//      threads may query one hierarchy at once.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace skelseg {

struct TriangleHit {
  int triangle = -1;  // index into triangles()
  double t = 0;       // along the ray, in units of |d|
  double u = 0, v = 0;  // point = (1-u-v) A + u B + v C
};

struct ClosestPoint {
  int triangle = -1;  // index into triangles(); -1: nothing within max_distance
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // m
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // weights of A, B, C
  double distance = 0;  // m, |query - point|
};

class TriangleBvh {
 public:
  TriangleBvh() = default;
  TriangleBvh(std::vector<Eigen::Vector3d> positions, std::vector<std::array<int32_t, 3>> triangles);

  bool empty() const;

  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
                 TriangleHit* hit) const;

  ClosestPoint closest_point(const Eigen::Vector3d& p,
                             double max_distance = std::numeric_limits<double>::infinity()) const;
  // The same over the triangles facing `facing`'s way only: face_normal . facing > 0 (CCW
  // winding is the front; zero-area triangles never qualify).
  ClosestPoint closest_facing_point(const Eigen::Vector3d& p, const Eigen::Vector3d& facing,
                                    double max_distance = std::numeric_limits<double>::infinity()) const;

  const std::vector<Eigen::Vector3d>& positions() const { return positions_; }
  const std::vector<std::array<int32_t, 3>>& triangles() const { return triangles_; }

  // Unit (B-A)x(C-A); zero for a zero-area triangle.
  Eigen::Vector3d face_normal(int triangle) const;

 private:
  ClosestPoint closest_point_among(const Eigen::Vector3d& p, double max_distance, const Eigen::Vector3d* facing) const;
  struct Node {
    double lo[3], hi[3];  // box of everything below, m
    int32_t offset;       // leaf: first slot in corners_; inner: the right child (left is next)
    int32_t count;        // leaf: triangles (1..4); inner: 0
  };
  // One triangle in leaf order: its corners copied, so a leaf's triangles lie together.
  struct LeafTriangle {
    Eigen::Vector3d a, b, c;
    Eigen::Vector3d normal;  // unit; zero when flat
    int32_t triangle;
    bool flat;  // zero area: no ray hits it, its edges are its closest points
  };
  friend class TriangleBvhBuilder;

  std::vector<Eigen::Vector3d> positions_;
  std::vector<std::array<int32_t, 3>> triangles_;
  std::vector<Node> nodes_;            // nodes_[0] is the root
  std::vector<LeafTriangle> corners_;  // leaf order
};

}  // namespace skelseg
