#include "skelseg/synth/primitive.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skelseg {

namespace {

// The round cone in its own 2D frame: axis u from a, length L, and the tangent
// cone's slope: the lateral surface's normal is s*u + c*radial, s = (ra-rb)/L.
struct ConeFrame {
  Eigen::Vector3d u;
  double L, s, c;
};

ConeFrame cone_frame(const Primitive& p) {
  ConeFrame f;
  const Eigen::Vector3d ab = p.b - p.a;
  f.L = ab.norm();
  f.u = ab / f.L;
  f.s = (p.ra - p.rb) / f.L;
  f.c = std::sqrt(std::max(0.0, 1.0 - f.s * f.s));
  return f;
}

// The bigger sphere of a degenerate round cone.
void dominant_sphere(const Primitive& p, Eigen::Vector3d* c, double* r) {
  if (p.ra >= p.rb) {
    *c = p.a;
    *r = p.ra;
  } else {
    *c = p.b;
    *r = p.rb;
  }
}

bool intersect_sphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                      const Eigen::Vector3d& d, double* t) {
  const Eigen::Vector3d oc = o - c;
  const double bq = oc.dot(d);
  const double cq = oc.squaredNorm() - r * r;
  const double disc = bq * bq - cq;
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  double t0 = -bq - sq;
  if (t0 < 0) t0 = -bq + sq;
  if (t0 < 0) return false;
  *t = t0;
  return true;
}

// Where on the generator segment a 2D point (h along the axis, r radial) projects:
// < 0 sphere a's cap, > L*c sphere b's cap, else the lateral surface.
double generator_param(const ConeFrame& f, double h, double r) { return h * f.c - r * f.s; }

}  // namespace

bool Primitive::is_sphere() const { return (b - a).norm() <= std::abs(ra - rb) + 1e-12; }

double Primitive::bound_radius() const { return 0.5 * (b - a).norm() + std::max(ra, rb); }

Primitive make_sphere(std::string name, int bone, const Eigen::Vector3d& c, double r) {
  Primitive p;
  p.name = std::move(name);
  p.bone = bone;
  p.a = p.b = c;
  p.ra = p.rb = r;
  return p;
}

Primitive make_round_cone(std::string name, int bone, const Eigen::Vector3d& a, double ra,
                          const Eigen::Vector3d& b, double rb) {
  Primitive p;
  p.name = std::move(name);
  p.bone = bone;
  p.a = a;
  p.b = b;
  p.ra = ra;
  p.rb = rb;
  return p;
}

double primitive_sdf(const Primitive& p, const Eigen::Vector3d& x) {
  if (p.is_sphere()) {
    Eigen::Vector3d c;
    double r;
    dominant_sphere(p, &c, &r);
    return (x - c).norm() - r;
  }
  const ConeFrame f = cone_frame(p);
  const Eigen::Vector3d w = x - p.a;
  const double h = w.dot(f.u);
  const double r = std::sqrt(std::max(0.0, w.squaredNorm() - h * h));
  const double tau = generator_param(f, h, r);
  if (tau < 0) return w.norm() - p.ra;
  if (tau > f.L * f.c) return (x - p.b).norm() - p.rb;
  return h * f.s + r * f.c - p.ra;
}

Eigen::Vector3d primitive_normal(const Primitive& p, const Eigen::Vector3d& x) {
  auto safe = [](const Eigen::Vector3d& v) {
    const double n = v.norm();
    return n > 0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d(Eigen::Vector3d::UnitY());
  };
  if (p.is_sphere()) {
    Eigen::Vector3d c;
    double r;
    dominant_sphere(p, &c, &r);
    return safe(x - c);
  }
  const ConeFrame f = cone_frame(p);
  const Eigen::Vector3d w = x - p.a;
  const double h = w.dot(f.u);
  const Eigen::Vector3d radial = w - h * f.u;
  const double r = radial.norm();
  const double tau = generator_param(f, h, r);
  if (tau < 0) return safe(w);
  if (tau > f.L * f.c) return safe(x - p.b);
  // On the axis the radial direction is undefined; any perpendicular will do.
  Eigen::Vector3d radial_unit =
      r > 1e-12 ? Eigen::Vector3d(radial / r) : f.u.unitOrthogonal();
  return (f.s * f.u + f.c * radial_unit).normalized();
}

bool intersect_primitive(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         double* t) {
  if (p.is_sphere()) {
    Eigen::Vector3d c;
    double r;
    dominant_sphere(p, &c, &r);
    return intersect_sphere(c, r, o, d, t);
  }
  // The round cone is the union of its two spheres and the frustum between the
  // tangent circles; the frustum's flat ends lie inside the spheres, so the first
  // boundary crossing is the nearest of: sphere a, sphere b, lateral surface.
  double best = std::numeric_limits<double>::infinity();
  double ts;
  if (intersect_sphere(p.a, p.ra, o, d, &ts)) best = std::min(best, ts);
  if (intersect_sphere(p.b, p.rb, o, d, &ts)) best = std::min(best, ts);

  const ConeFrame f = cone_frame(p);
  const Eigen::Vector3d w0 = o - p.a;
  const double h0 = w0.dot(f.u), hd = d.dot(f.u);
  const double k = p.ra - f.s * h0;
  const double c2 = f.c * f.c, s2 = f.s * f.s;
  // Points with r*c = ra - h*s, squared: c^2 (|w|^2 - h^2) = (ra - h s)^2.
  const double A = c2 * (1.0 - hd * hd) - s2 * hd * hd;
  const double B = 2.0 * (c2 * (w0.dot(d) - h0 * hd) + k * f.s * hd);
  const double C = c2 * (w0.squaredNorm() - h0 * h0) - k * k;
  double roots[2];
  int n = 0;
  if (std::abs(A) < 1e-14) {
    if (std::abs(B) > 1e-14) roots[n++] = -C / B;
  } else {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      // Numerically stable pair of roots.
      const double qv = -0.5 * (B + (B >= 0 ? sq : -sq));
      roots[n++] = qv / A;
      if (qv != 0) roots[n++] = C / qv;
    }
  }
  const double h_lo = p.ra * f.s, h_hi = f.L + p.rb * f.s;
  for (int i = 0; i < n; ++i) {
    const double tr = roots[i];
    if (tr < 0 || tr >= best) continue;
    const double h = h0 + tr * hd;
    if (h >= h_lo && h <= h_hi && k - f.s * hd * tr >= 0) best = tr;
  }
  if (!std::isfinite(best)) return false;
  *t = best;
  return true;
}

double primitive_gap(const Primitive& p, const Primitive& q) {
  // A round cone is the union of the spheres centred on its axis with linearly
  // interpolated radii, so the gap is the minimum over those spheres; it is
  // smooth and unimodal enough that a dense scan plus golden-section refinement
  // is exact to well below a micrometre.
  auto gap_at = [&](double t) {
    const Eigen::Vector3d c = p.a + t * (p.b - p.a);
    const double r = p.ra + t * (p.rb - p.ra);
    return primitive_sdf(q, c) - r;
  };
  if (p.is_sphere()) {
    Eigen::Vector3d c;
    double r;
    dominant_sphere(p, &c, &r);
    return primitive_sdf(q, c) - r;
  }
  const int n = 256;
  int best_i = 0;
  double best = gap_at(0.0);
  for (int i = 1; i <= n; ++i) {
    const double g = gap_at(static_cast<double>(i) / n);
    if (g < best) {
      best = g;
      best_i = i;
    }
  }
  double lo = std::max(0.0, (best_i - 1.0) / n), hi = std::min(1.0, (best_i + 1.0) / n);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 60; ++it) {
    const double m1 = hi - phi * (hi - lo), m2 = lo + phi * (hi - lo);
    if (gap_at(m1) < gap_at(m2)) hi = m2;
    else lo = m1;
  }
  return std::min(best, gap_at(0.5 * (lo + hi)));
}

double primitive_area(const Primitive& p) {
  const double pi = 3.14159265358979323846;
  if (p.is_sphere()) {
    const double r = std::max(p.ra, p.rb);
    return 4 * pi * r * r;
  }
  // Two spherical caps plus the lateral frustum between the tangent circles.
  const ConeFrame f = cone_frame(p);
  const double cap_a = 2 * pi * p.ra * p.ra * (1.0 + f.s);  // height ra(1+s)
  const double cap_b = 2 * pi * p.rb * p.rb * (1.0 - f.s);
  const double slant = f.L * f.c;
  const double lateral = pi * (p.ra + p.rb) * f.c * slant;
  return cap_a + cap_b + lateral;
}

}  // namespace skelseg
