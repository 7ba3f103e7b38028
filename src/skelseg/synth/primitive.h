// One smooth analytic primitive of a synthetic toy: a round cone, the convex hull
// of two spheres (centre a radius ra, centre b radius rb). A sphere is a round cone
// with a == b, a capsule one with ra == rb. Lengths in metres, model frame.
//
// primitive_sdf      : signed distance (m), exact outside and on the surface; inside
//                      it is exact near the surface and never larger in magnitude
//                      than the true depth.
// primitive_normal   : outward unit normal at (or near) a surface point.
// intersect_primitive: first t >= 0 where the ray o + t d (|d| = 1) meets the surface.
// primitive_gap      : signed distance between two primitives' surfaces (m):
//                      > 0 apart, 0 touching, < 0 overlapping by that depth.
// primitive_area     : surface area (m^2) of the primitive on its own.
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace skelseg {

struct Primitive {
  std::string name;                            // "belly", "l_paw", ... unique in a toy
  int bone = -1;                               // index into SkeletonTree::bones()
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // first sphere centre (m)
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // second sphere centre (m)
  double ra = 0.0, rb = 0.0;                   // radii (m)

  bool is_sphere() const;  // one sphere contains the other (or a == b)
  // A sphere holding the whole primitive, for culling.
  Eigen::Vector3d bound_centre() const { return 0.5 * (a + b); }
  double bound_radius() const;
};

Primitive make_sphere(std::string name, int bone, const Eigen::Vector3d& c, double r);
Primitive make_round_cone(std::string name, int bone, const Eigen::Vector3d& a, double ra,
                          const Eigen::Vector3d& b, double rb);

double primitive_sdf(const Primitive& p, const Eigen::Vector3d& x);
Eigen::Vector3d primitive_normal(const Primitive& p, const Eigen::Vector3d& x);
bool intersect_primitive(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         double* t);
double primitive_gap(const Primitive& p, const Primitive& q);
double primitive_area(const Primitive& p);

}  // namespace skelseg
