#include "skelseg/skeleton/bone_shape.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skelseg {

namespace {

// Distance from q to the arc of the circle (centre, radius) between the unit directions
// `from` and `to` (polar angles within [0, pi], from < to); q lies in the upper
// half-plane, so its polar angle is within the arc when its cosine is between theirs
// (the cosine falls monotonically over [0, pi]): no trigonometry.
double distance_to_arc(const Eigen::Vector2d& q, const Eigen::Vector2d& centre, double radius,
                       const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector2d rel = q - centre;
  const double rho = rel.norm();
  if (rho == 0) return radius;
  if (rel.x() <= from.x() * rho && rel.x() >= to.x() * rho) return std::abs(rho - radius);
  const Eigen::Vector2d a = centre + radius * from;
  const Eigen::Vector2d b = centre + radius * to;
  return std::min((q - a).norm(), (q - b).norm());
}

double distance_to_segment(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

}  // namespace

BoneShape::BoneShape(const Eigen::Vector3d& centre1, double radius1, const Eigen::Vector3d& centre2,
                     double radius2)
    : c1(centre1), c2(centre2), r1(radius1), r2(radius2) {
  if (!(r1 >= 0) || !(r2 >= 0) || !std::isfinite(r1) || !std::isfinite(r2) ||
      !c1.allFinite() || !c2.allFinite()) {
    throw std::invalid_argument("BoneShape: radii must be finite and >= 0, centres finite");
  }
  length = (c2 - c1).norm();
  if (std::abs(r2 - r1) >= length) {
    degenerate = true;
    if (length > 0) axis = (c2 - c1) / length;
    return;
  }
  axis = (c2 - c1) / length;
  sin_alpha = (r2 - r1) / length;  // eq. (1); negative when r1 > r2, which still works
  cos_alpha = std::sqrt(std::max(0.0, 1.0 - sin_alpha * sin_alpha));
  cut_centre1 = c1 - axis * (r1 * sin_alpha);  // eq. (2)
  cut_centre2 = c2 - axis * (r2 * sin_alpha);
  cut_radius1 = r1 * cos_alpha;  // eq. (3)
  cut_radius2 = r2 * cos_alpha;
}

bool BoneShape::contains(const Eigen::Vector3d& p) const {
  if (degenerate) {
    return r1 >= r2 ? (p - c1).norm() <= r1 : (p - c2).norm() <= r2;
  }
  // 1) point in either sphere
  if ((p - c1).norm() <= r1 || (p - c2).norm() <= r2) return true;
  // 2) orthogonal projection onto the cut-centre segment, signed (see header)
  const Eigen::Vector3d v = cut_centre2 - cut_centre1;
  const Eigen::Vector3d w = p - cut_centre1;
  const double t1 = v.dot(w), t2 = v.dot(v);
  if (t1 < 0.0 || t2 < t1) return false;
  // 3) distance to the axis against the frustum's radius there
  const double t = t1 / t2;
  const double dist = (p - (cut_centre1 + t * v)).norm();
  const double size = (1.0 - t) * cut_radius1 + t * cut_radius2;
  return dist <= size;
}

double BoneShape::signed_distance(const Eigen::Vector3d& p) const {
  if (degenerate) {
    return r1 >= r2 ? (p - c1).norm() - r1 : (p - c2).norm() - r2;
  }
  // Profile coordinates: x along the axis from c1, y >= 0 the distance from the axis.
  // By symmetry of revolution the nearest surface point lies in p's half-plane.
  const Eigen::Vector3d rel = p - c1;
  const double x = rel.dot(axis);
  const double y = (rel - x * axis).norm();
  const Eigen::Vector2d q(x, y);
  const Eigen::Vector2d o1(0, 0), o2(length, 0);
  const Eigen::Vector2d normal(-sin_alpha, cos_alpha);  // outward normal of the tangent line
  const Eigen::Vector2d t1 = o1 + r1 * normal, t2 = o2 + r2 * normal;
  // The sphere caps beyond the tangent line: around c1 from the normal's direction (polar
  // angle pi/2 + alpha) to pi, around c2 from 0 to the normal's.
  const Eigen::Vector2d back(-1, 0), ahead(1, 0);
  const double d = std::min({distance_to_arc(q, o1, r1, normal, back), distance_to_arc(q, o2, r2, ahead, normal),
                             distance_to_segment(q, t1, t2)});
  return contains(p) ? -d : d;
}

}  // namespace skelseg
