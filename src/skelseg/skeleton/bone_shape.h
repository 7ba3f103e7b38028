// A bone's volume (paper, Appendix A): the convex hull of two spheres (c1, r1) and
// (c2, r2), radii possibly different. Positions in metres (any frame), radii in metres.
//
// BoneShape(c1, r1, c2, r2) precomputes sin(alpha) = (r2 - r1) / |c2 - c1| (eq. 1), the
//   cut-surface centres c~i = ci - v^ ri sin(alpha) (eq. 2) and radii r~i = ri cos(alpha)
//   (eq. 3): the circles where the cone tangent to both spheres touches them.
//   When one sphere contains the other (|r2 - r1| >= |c2 - c1|, including equal
//   centres) the hull is the bigger sphere and `degenerate` is true.
//   Radii must be >= 0 and finite (else std::invalid_argument: callers check input).
// contains(p): Algorithm 1 with the signed t1 = v~.w (the paper prints |v~.w|, but
//   its t1 < 0 test needs the sign). Points on the surface count as inside.
// signed_distance(p): exact Euclidean distance to the hull's surface, negative
//   inside. Computed in the half-plane through the axis and p, where the hull's
//   profile is two circular arcs joined by the outer tangent segment.
#pragma once

#include <Eigen/Core>

namespace skelseg {

struct BoneShape {
  BoneShape(const Eigen::Vector3d& c1, double r1, const Eigen::Vector3d& c2, double r2);

  bool contains(const Eigen::Vector3d& p) const;
  double signed_distance(const Eigen::Vector3d& p) const;

  Eigen::Vector3d c1, c2;    // sphere centres
  double r1, r2;             // sphere radii
  bool degenerate = false;   // one sphere contains the other: the hull is that sphere
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // v^ = (c2 - c1) / |c2 - c1|
  double length = 0;         // |c2 - c1|
  double sin_alpha = 0, cos_alpha = 1;
  Eigen::Vector3d cut_centre1, cut_centre2;  // c~1, c~2
  double cut_radius1 = 0, cut_radius2 = 0;   // r~1, r~2
};

}  // namespace skelseg
