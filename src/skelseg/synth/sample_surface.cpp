#include "skelseg/synth/sample_surface.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "skelseg/synth/rigged_toy.h"
#include "skelseg/synth/synth_random.h"

namespace skelseg {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kTwoPi = 6.283185307179586;

// A point on the sphere (centre c, radius r) with axial coordinate h along u in
// [h_lo, h_hi] (Archimedes: uniform h is uniform area) and a uniform angle.
V3 on_sphere_zone(const V3& c, double r, const V3& u, const V3& e1, const V3& e2, double h_lo,
                  double h_hi, SynthRng& rng) {
  const double h = rng.uniform(h_lo, h_hi);
  const double rad = std::sqrt(std::max(0.0, r * r - h * h));
  const double phi = kTwoPi * rng.uniform();
  return c + h * u + rad * (std::cos(phi) * e1 + std::sin(phi) * e2);
}

// Draws `count` points uniformly on primitive p's own surface.
std::vector<V3> sample_primitive(const Primitive& p, int count, SynthRng& rng) {
  std::vector<V3> out;
  out.reserve(count);
  const double total = primitive_area(p);
  if (p.is_sphere()) {
    const V3 c = p.ra >= p.rb ? p.a : p.b;
    const double r = std::max(p.ra, p.rb);
    const V3 u = V3::UnitY(), e1 = V3::UnitX(), e2 = V3::UnitZ();
    for (int k = 0; k < count; ++k) out.push_back(on_sphere_zone(c, r, u, e1, e2, -r, r, rng));
    return out;
  }
  const double L = (p.b - p.a).norm();
  const V3 u = (p.b - p.a) / L;
  const V3 e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  const double s = (p.ra - p.rb) / L, c = std::sqrt(std::max(0.0, 1 - s * s));
  const double pi = 0.5 * kTwoPi;
  const double cap_a = 2 * pi * p.ra * p.ra * (1 + s);
  const double cap_b = 2 * pi * p.rb * p.rb * (1 - s);
  const double r0 = p.ra * c, r1 = p.rb * c, slant = L * c;
  for (int k = 0; k < count; ++k) {
    const double pick = rng.uniform() * total;
    if (pick < cap_a) {
      out.push_back(on_sphere_zone(p.a, p.ra, u, e1, e2, -p.ra, p.ra * s, rng));
    } else if (pick < cap_a + cap_b) {
      out.push_back(on_sphere_zone(p.b, p.rb, u, e1, e2, p.rb * s, p.rb, rng));
    } else {
      // Lateral frustum: area below radius r grows with r^2, so draw r^2 uniformly.
      const double w = rng.uniform();
      const double tau = std::abs(r1 - r0) > 1e-12
                             ? (std::sqrt(r0 * r0 + w * (r1 * r1 - r0 * r0)) - r0) / (r1 - r0) * slant
                             : w * slant;
      const double h = p.ra * s + tau * c, rad = r0 - tau * s;
      const double phi = kTwoPi * rng.uniform();
      out.push_back(p.a + h * u + rad * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
  }
  return out;
}

}  // namespace

namespace {

// A rigged character: area-uniform points on its triangles, kept where some of 26
// directions sees them from outside (points on a part hidden inside another are dropped).
SurfaceSamples sample_rigged(const ToyModel& model, int candidates, uint64_t key) {
  const RiggedToy& toy = *model.rigged;
  const std::vector<RiggedToy::SurfacePoint> where = toy.draw_surface_points(candidates, key);
  std::vector<V3> points(where.size());
  std::vector<int> labels(where.size(), -1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, where.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      points[i] = toy.position_of(where[i]);
      if (slab_sdf(model, points[i]) < 0 || !toy.seen_from_outside(points[i], where[i].triangle)) continue;
      labels[i] = toy.bone_at(points[i], toy.weights_at(where[i].triangle, where[i].barycentric));
    }
  });
  SurfaceSamples out;
  for (size_t i = 0; i < where.size(); ++i)
    if (labels[i] >= 0) out.points.push_back(points[i]), out.labels.push_back(labels[i]);
  return out;
}

}  // namespace

SurfaceSamples sample_surface(const ToyModel& model, int candidates, uint64_t key) {
  if (model.rigged) return sample_rigged(model, candidates, key);
  const size_t n = model.primitives.size();
  double total = 0;
  for (const auto& p : model.primitives) total += primitive_area(p);
  std::vector<std::vector<V3>> kept(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Primitive& p = model.primitives[i];
      const int count = static_cast<int>(std::lround(candidates * primitive_area(p) / total));
      SynthRng rng(mix64(key ^ mix64(i)));
      for (const V3& x : sample_primitive(p, count, rng)) {
        if (slab_sdf(model, x) < 0) continue;
        bool hidden = false;
        // Where two surfaces coincide (a shared joint sphere), the lower index
        // keeps the points, as toy_sdf's tie-break does.
        for (size_t j = 0; j < n && !hidden; ++j) {
          if (j == i) continue;
          const double d = primitive_sdf(model.primitives[j], x);
          hidden = j < i ? d < 1e-9 : d < -1e-9;
        }
        if (!hidden) kept[i].push_back(x);
      }
    }
  });
  SurfaceSamples out;
  for (size_t i = 0; i < n; ++i) {
    for (const V3& x : kept[i]) {
      out.points.push_back(x);
      out.labels.push_back(model.primitives[i].bone);
    }
  }
  return out;
}

}  // namespace skelseg
