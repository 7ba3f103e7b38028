// The triangle hierarchy against brute force and closed forms: random triangle soups
// (nearest hit, closest point and closest facing point agree with a plain loop over every triangle written
// here another way: plane intersection and signed areas, not Möller–Trumbore or
// Ericson), a unit octahedron (entry and exit distances of a convex solid, closest points
// on its faces and beyond its corners), max_distance pruning, zero-area and thin
// triangles, coincident and exponentially spaced triangles (the fallback splits),
// empty meshes, broken indices, queries from several threads, and a 640x480 depth image
// of a 10k-triangle bumpy sphere checked against brute force, with its ray rate printed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/synth/triangle_bvh.h"

namespace {

using namespace skelseg;
using V3 = Eigen::Vector3d;
using Triangles = std::vector<std::array<int32_t, 3>>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

struct Soup {
  std::vector<V3> positions;
  Triangles triangles;
};

V3 uniform_in_box(std::mt19937& random, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  const double x = u(random), y = u(random), z = u(random);
  return {x, y, z};
}

// Triangles of sizes from 1 cm to 60 cm scattered over a 1 m box, overlapping, a tenth of
// them axis-aligned (boxes of zero thickness).
Soup random_soup(int count, uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> log_size(std::log(0.01), std::log(0.6));
  Soup soup;
  for (int t = 0; t < count; ++t) {
    const V3 center = uniform_in_box(random, 0.5);
    const double size = std::exp(log_size(random));
    const int flat_axis = t % 10 == 0 ? static_cast<int>(random() % 3) : -1;
    const int32_t first = static_cast<int32_t>(soup.positions.size());
    for (int corner = 0; corner < 3; ++corner) {
      V3 p = center + size * uniform_in_box(random, 1.0);
      if (flat_axis >= 0) p[flat_axis] = center[flat_axis];
      soup.positions.push_back(p);
    }
    soup.triangles.push_back({first, first + 1, first + 2});
  }
  return soup;
}

// --- Brute force, another way -------------------------------------------------------

bool inside_by_signed_areas(const V3& a, const V3& b, const V3& c, const V3& q) {
  const V3 n = (b - a).cross(c - a);
  return n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 &&
         n.dot((a - c).cross(q - c)) >= 0;
}

struct ReferenceHit {
  int triangle = -1;
  double t = kInf;
};

ReferenceHit brute_force_ray(const Soup& soup, const V3& o, const V3& d, double t_min, double t_max) {
  ReferenceHit best;
  for (size_t i = 0; i < soup.triangles.size(); ++i) {
    const V3& a = soup.positions[soup.triangles[i][0]];
    const V3& b = soup.positions[soup.triangles[i][1]];
    const V3& c = soup.positions[soup.triangles[i][2]];
    const V3 n = (b - a).cross(c - a);
    const double along = n.dot(d);
    if (along == 0 || n.norm() == 0) continue;
    const double t = n.dot(a - o) / along;
    if (!(t >= t_min && t <= t_max) || t >= best.t) continue;
    if (!inside_by_signed_areas(a, b, c, o + t * d)) continue;
    best.triangle = static_cast<int>(i);
    best.t = t;
  }
  return best;
}

V3 reference_closest_on_segment(const V3& a, const V3& b, const V3& p) {
  const double length2 = (b - a).squaredNorm();
  if (length2 == 0) return a;
  return a + std::clamp((p - a).dot(b - a) / length2, 0.0, 1.0) * (b - a);
}

// The plane projection when it falls inside, else the nearest of the three edges.
V3 reference_closest_on_triangle(const V3& a, const V3& b, const V3& c, const V3& p) {
  const V3 n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0) {
    const V3 q = p - n * (n.dot(p - a) / n.squaredNorm());
    if (inside_by_signed_areas(a, b, c, q)) return q;
  }
  V3 best = reference_closest_on_segment(a, b, p);
  for (const V3& q : {reference_closest_on_segment(b, c, p), reference_closest_on_segment(c, a, p)})
    if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
  return best;
}

double reference_distance_to_triangle(const Soup& soup, int t, const V3& p) {
  const auto& tri = soup.triangles[t];
  return (reference_closest_on_triangle(soup.positions[tri[0]], soup.positions[tri[1]],
                                        soup.positions[tri[2]], p) - p).norm();
}

double brute_force_distance(const Soup& soup, const V3& p) {
  double best = kInf;
  for (size_t t = 0; t < soup.triangles.size(); ++t)
    best = std::min(best, reference_distance_to_triangle(soup, static_cast<int>(t), p));
  return best;
}

V3 corner(const TriangleBvh& bvh, int triangle, int k) {
  return bvh.positions()[bvh.triangles()[triangle][k]];
}

V3 hit_point(const TriangleBvh& bvh, const TriangleHit& hit) {
  return (1 - hit.u - hit.v) * corner(bvh, hit.triangle, 0) + hit.u * corner(bvh, hit.triangle, 1) +
         hit.v * corner(bvh, hit.triangle, 2);
}

// The result is a point of its triangle, at its distance from p, with barycentric
// coordinates that reproduce it.
void expect_consistent(const TriangleBvh& bvh, const ClosestPoint& c, const V3& p) {
  ASSERT_GE(c.triangle, 0);
  EXPECT_NEAR(c.barycentric.sum(), 1.0, 1e-12);
  EXPECT_GE(c.barycentric.minCoeff(), -1e-12);
  const V3 from_weights = c.barycentric[0] * corner(bvh, c.triangle, 0) +
                          c.barycentric[1] * corner(bvh, c.triangle, 1) +
                          c.barycentric[2] * corner(bvh, c.triangle, 2);
  EXPECT_LT((from_weights - c.point).norm(), 1e-9);
  EXPECT_NEAR((p - c.point).norm(), c.distance, 1e-12);
}

// --- Random soups -------------------------------------------------------------------

TEST(TriangleBvh, NearestHitAgreesWithBruteForceOnARandomSoup) {
  const Soup soup = random_soup(400, 11);
  const TriangleBvh bvh(soup.positions, soup.triangles);
  ASSERT_FALSE(bvh.empty());
  std::mt19937 random(12);
  std::uniform_real_distribution<double> unit(0, 1);
  int hits = 0, hits_on_back = 0;
  const int rays = 6000;
  for (int r = 0; r < rays; ++r) {
    const V3 o = uniform_in_box(random, 1.5);
    // Towards the soup, at lengths from 0.1 to 10 (t is in units of |d|).
    const V3 d = (uniform_in_box(random, 0.6) - o).normalized() * std::exp(std::log(0.1) + unit(random) * std::log(100.0));
    double t_min = 0, t_max = kInf;
    if (r % 3 == 1) {
      t_min = unit(random) * 1.5 / d.norm();
      t_max = t_min + unit(random) * 2 / d.norm();
    } else if (r % 3 == 2) {
      t_min = -kInf;  // both ways along the line
    }
    SCOPED_TRACE(::testing::Message() << "ray " << r);
    const ReferenceHit expected = brute_force_ray(soup, o, d, t_min, t_max);
    TriangleHit hit;
    const bool found = bvh.intersect(o, d, t_min, t_max, &hit);
    ASSERT_EQ(found, expected.triangle >= 0);
    EXPECT_EQ(bvh.intersect(o, d, t_min, t_max, nullptr), found);
    if (!found) {
      EXPECT_EQ(hit.triangle, -1);  // left as it was
      continue;
    }
    ++hits;
    EXPECT_TRUE(hit.triangle == expected.triangle || std::abs(hit.t - expected.t) <= 1e-9)
        << hit.triangle << " at " << hit.t << ", expected " << expected.triangle << " at " << expected.t;
    EXPECT_GE(hit.t, t_min);
    EXPECT_LE(hit.t, t_max);
    EXPECT_GE(hit.u, 0);
    EXPECT_GE(hit.v, 0);
    EXPECT_LE(hit.u + hit.v, 1);
    EXPECT_LT((hit_point(bvh, hit) - (o + hit.t * d)).norm(), 1e-9);
    if (bvh.face_normal(hit.triangle).dot(d) > 0) ++hits_on_back;
  }
  std::printf("random soup: %d of %d rays hit, %d on a back face\n", hits, rays, hits_on_back);
  EXPECT_GT(hits, rays / 4);
  EXPECT_GT(hits_on_back, hits / 4);
}

TEST(TriangleBvh, ClosestPointAgreesWithBruteForceOnARandomSoup) {
  const Soup soup = random_soup(300, 21);
  const TriangleBvh bvh(soup.positions, soup.triangles);
  std::mt19937 random(22);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int q = 0; q < 5000; ++q) {
    V3 p;
    if (q % 2 == 0) {
      p = uniform_in_box(random, 1.5);
    } else {  // just off a triangle's surface, where neighbours compete
      const auto& tri = soup.triangles[random() % soup.triangles.size()];
      double w1 = unit(random), w2 = unit(random);
      if (w1 + w2 > 1) w1 = 1 - w1, w2 = 1 - w2;
      p = (1 - w1 - w2) * soup.positions[tri[0]] + w1 * soup.positions[tri[1]] + w2 * soup.positions[tri[2]] +
          1e-3 * uniform_in_box(random, 1.0);
    }
    SCOPED_TRACE(::testing::Message() << "point " << q);
    const ClosestPoint c = bvh.closest_point(p);
    expect_consistent(bvh, c, p);
    EXPECT_NEAR(c.distance, brute_force_distance(soup, p), 1e-9);
    EXPECT_NEAR(reference_distance_to_triangle(soup, c.triangle, p), c.distance, 1e-9);
  }
}

TEST(TriangleBvh, ClosestFacingPointAgreesWithBruteForceOverTheTrianglesFacingThatWay) {
  const Soup soup = random_soup(300, 23);
  const TriangleBvh bvh(soup.positions, soup.triangles);
  std::mt19937 random(24);
  int differs = 0;
  for (int q = 0; q < 3000; ++q) {
    const V3 p = uniform_in_box(random, 1.0);
    const V3 facing = uniform_in_box(random, 1.0);
    SCOPED_TRACE(::testing::Message() << "point " << q);
    double best = kInf;
    for (size_t t = 0; t < soup.triangles.size(); ++t) {
      const auto& tri = soup.triangles[t];
      const V3 n = (soup.positions[tri[1]] - soup.positions[tri[0]]).cross(soup.positions[tri[2]] - soup.positions[tri[0]]);
      if (n.dot(facing) > 0 && n.norm() > 1e-12) best = std::min(best, reference_distance_to_triangle(soup, int(t), p));
    }
    const ClosestPoint c = bvh.closest_facing_point(p, facing);
    ASSERT_GE(c.triangle, 0);
    expect_consistent(bvh, c, p);
    EXPECT_GT(bvh.face_normal(c.triangle).dot(facing), 0);
    EXPECT_NEAR(c.distance, best, 1e-9);
    differs += c.distance > bvh.closest_point(p).distance + 1e-9;
  }
  EXPECT_GT(differs, 300);  // the facing matters: often the closest triangle faces away
}

TEST(TriangleBvh, MaxDistanceOnlyFindsWhatIsWithinIt) {
  const Soup soup = random_soup(300, 31);
  const TriangleBvh bvh(soup.positions, soup.triangles);
  std::mt19937 random(32);
  std::uniform_real_distribution<double> unit(0, 1);
  int within = 0;
  for (int q = 0; q < 3000; ++q) {
    const V3 p = uniform_in_box(random, 1.5);
    const double exact = brute_force_distance(soup, p);
    const double limit = unit(random) * 0.6;
    SCOPED_TRACE(::testing::Message() << "point " << q << " limit " << limit << " exact " << exact);
    const ClosestPoint c = bvh.closest_point(p, limit);
    if (exact <= limit) {
      ++within;
      expect_consistent(bvh, c, p);
      EXPECT_NEAR(c.distance, exact, 1e-9);
    } else {
      EXPECT_EQ(c.triangle, -1);
      EXPECT_EQ(c.distance, kInf);
      EXPECT_EQ(c.point, V3::Zero());
    }
    // Just short of the closest point and just past it.
    EXPECT_EQ(bvh.closest_point(p, exact * (1 - 1e-9)).triangle, -1);
    EXPECT_GE(bvh.closest_point(p, exact * (1 + 1e-9)).triangle, 0);
  }
  EXPECT_GT(within, 300);
  EXPECT_LT(within, 2700);
  // A corner itself is within distance 0; a negative or NaN limit finds nothing.
  EXPECT_GE(bvh.closest_point(soup.positions[7], 0).triangle, 0);
  EXPECT_EQ(bvh.closest_point(soup.positions[7], 0).distance, 0);
  EXPECT_EQ(bvh.closest_point(soup.positions[7], -1).triangle, -1);
  EXPECT_EQ(bvh.closest_point(soup.positions[7], std::nan("")).triangle, -1);
}

// --- The unit octahedron |x| + |y| + |z| <= 1 -----------------------------------------

struct Octahedron {
  Soup soup;
  std::vector<V3> outward;  // per face, the sign vector n with n . x = 1 on the face
};

Octahedron unit_octahedron() {
  Octahedron o;
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {1.0, -1.0}) {
      V3 v = V3::Zero();
      v[axis] = s;
      o.soup.positions.push_back(v);  // index 2 axis + (s < 0)
    }
  for (int sx = 0; sx < 2; ++sx)
    for (int sy = 0; sy < 2; ++sy)
      for (int sz = 0; sz < 2; ++sz) {
        // Alternate the winding: faces count from both sides.
        if ((sx + sy + sz) % 2 == 0)
          o.soup.triangles.push_back({0 + sx, 2 + sy, 4 + sz});
        else
          o.soup.triangles.push_back({0 + sx, 4 + sz, 2 + sy});
        o.outward.push_back(V3(sx ? -1 : 1, sy ? -1 : 1, sz ? -1 : 1));
      }
  return o;
}

TEST(TriangleBvh, RaysHitTheOctahedronWhereItsFacePlanesSay) {
  const Octahedron oct = unit_octahedron();
  const TriangleBvh bvh(oct.soup.positions, oct.soup.triangles);
  std::mt19937 random(41);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int r = 0; r < 3000; ++r) {
    const bool from_inside = r % 4 == 3;
    const V3 o = from_inside ? uniform_in_box(random, 0.15) : V3(uniform_in_box(random, 1.0).normalized() * 3);
    const V3 d = (uniform_in_box(random, 0.3) - o).normalized() * (0.5 + unit(random));
    // The solid is where every n . x <= 1: the ray enters at the last plane it crosses
    // inward and leaves at the first it crosses outward.
    double enter = -kInf, leave = kInf;
    for (const V3& n : oct.outward) {
      const double t = (1 - n.dot(o)) / n.dot(d);
      if (n.dot(d) < 0) enter = std::max(enter, t);
      if (n.dot(d) > 0) leave = std::min(leave, t);
    }
    ASSERT_LT(enter, leave);
    const double expected = from_inside ? leave : enter;
    SCOPED_TRACE(::testing::Message() << "ray " << r);
    TriangleHit hit;
    ASSERT_TRUE(bvh.intersect(o, d, 0, kInf, &hit));
    EXPECT_NEAR(hit.t, expected, 1e-12);
    const V3 p = o + hit.t * d;
    EXPECT_NEAR(p.cwiseAbs().sum(), 1.0, 1e-12);
    const V3 n = oct.outward[hit.triangle];
    EXPECT_NEAR(std::abs(bvh.face_normal(hit.triangle).dot(n / std::sqrt(3.0))), 1.0, 1e-12);
    EXPECT_NEAR(n.dot(p), 1.0, 1e-12);
    // Stopping short of the surface misses; starting past the entry finds the exit.
    EXPECT_FALSE(bvh.intersect(o, d, 0, expected * (1 - 1e-9), nullptr));
    if (!from_inside) {
      ASSERT_TRUE(bvh.intersect(o, d, enter * (1 + 1e-9), kInf, &hit));
      EXPECT_NEAR(hit.t, leave, 1e-12);
    }
  }
  // Lines that pass farther than 1 from the centre miss (the corners lie on the unit
  // sphere: through o at distance 3 and k side, side perpendicular, the line passes
  // 3k / sqrt(9 + k^2) > 1 away for k > 1.07); so does a ray pointing away.
  for (int r = 0; r < 1000; ++r) {
    const V3 o = uniform_in_box(random, 1.0).normalized() * 3;
    V3 side = o.cross(uniform_in_box(random, 1.0)).normalized();
    const V3 d = (side * (1.1 + unit(random)) - o) * (0.5 + unit(random));
    EXPECT_FALSE(bvh.intersect(o, d, -kInf, kInf, nullptr)) << "ray " << r;
    EXPECT_FALSE(bvh.intersect(o, o, 0, kInf, nullptr)) << "ray " << r;
  }
}

TEST(TriangleBvh, ClosestPointsOfTheOctahedronLieUnderTheQueryOrAtACorner) {
  const Octahedron oct = unit_octahedron();
  const TriangleBvh bvh(oct.soup.positions, oct.soup.triangles);
  std::mt19937 random(51);
  std::uniform_real_distribution<double> weight(0.02, 0.96), unit(0.05, 0.9);
  // Off a face's inside along its normal: the foot is the closest point of the convex solid.
  for (int q = 0; q < 2000; ++q) {
    const int face = static_cast<int>(random() % 8);
    const auto& tri = oct.soup.triangles[face];
    double w1, w2;
    do {  // inside the face, off its edges
      w1 = weight(random);
      w2 = weight(random);
    } while (w1 + w2 > 0.98);
    const V3 foot = (1 - w1 - w2) * oct.soup.positions[tri[0]] + w1 * oct.soup.positions[tri[1]] +
                    w2 * oct.soup.positions[tri[2]];
    const double height = unit(random);
    const V3 p = foot + height * oct.outward[face].normalized();
    SCOPED_TRACE(::testing::Message() << "point " << q);
    const ClosestPoint c = bvh.closest_point(p);
    expect_consistent(bvh, c, p);
    EXPECT_EQ(c.triangle, face);
    EXPECT_LT((c.point - foot).norm(), 1e-12);
    EXPECT_NEAR(c.distance, height, 1e-12);
    EXPECT_NEAR(c.barycentric[1], w1, 1e-12);
    EXPECT_NEAR(c.barycentric[2], w2, 1e-12);
  }
  // Beyond a corner along its axis: the corner, at weight 1.
  for (size_t v = 0; v < oct.soup.positions.size(); ++v) {
    const V3 p = 2.5 * oct.soup.positions[v];
    const ClosestPoint c = bvh.closest_point(p);
    expect_consistent(bvh, c, p);
    EXPECT_EQ(c.point, oct.soup.positions[v]);
    EXPECT_EQ(c.distance, 1.5);
    EXPECT_EQ(c.barycentric.maxCoeff(), 1.0);
  }
  // The centre is 1/sqrt(3) from every face.
  EXPECT_NEAR(bvh.closest_point(V3::Zero()).distance, 1 / std::sqrt(3.0), 1e-14);
}

// --- Degenerate input ---------------------------------------------------------------

TEST(TriangleBvh, ZeroAreaTrianglesAreNeverHitAndActAsTheirEdges) {
  const std::vector<V3> positions = {
      {0, 0, 0}, {1, 0, 0}, {0.5, 0, 0},    // collinear
      {3, 3, 3},                            // a point, three times
      {0, 2, 0}, {1, 2, 0}, {0, 3, 0},      // a proper triangle
      {2, 0, 0}, {2, 1e-12, 0},             // and one with a corner doubled
  };
  const Triangles triangles = {{0, 1, 2}, {3, 3, 3}, {4, 5, 6}, {7, 8, 7}};
  const TriangleBvh bvh(positions, triangles);
  EXPECT_EQ(bvh.face_normal(0), V3::Zero());
  EXPECT_EQ(bvh.face_normal(1), V3::Zero());
  EXPECT_EQ(bvh.face_normal(3), V3::Zero());
  EXPECT_NEAR(std::abs(bvh.face_normal(2).z()), 1.0, 1e-15);
  EXPECT_THROW(bvh.face_normal(4), InternalError);

  // A sliver 1e-10 wide is zero-area too.
  const TriangleBvh sliver({{0, 0, 0}, {1, 0, 0}, {0.5, 1e-10, 0}}, {{0, 1, 2}});
  EXPECT_EQ(sliver.face_normal(0), V3::Zero());
  EXPECT_FALSE(sliver.intersect(V3(0.5, 0.5e-10, 1), V3(0, 0, -1), 0, kInf, nullptr));
  EXPECT_NEAR(sliver.closest_point(V3(0.5, 0.5e-10, 1)).distance, 1, 1e-15);

  // Rays straight through the segment and the point: no hit, nothing non-finite.
  TriangleHit hit;
  EXPECT_FALSE(bvh.intersect(V3(0.25, 0, 1), V3(0, 0, -1), 0, kInf, &hit));
  EXPECT_FALSE(bvh.intersect(V3(0.25, 1, 0), V3(0, -1, 0), 0, kInf, &hit));
  EXPECT_FALSE(bvh.intersect(V3(-1, 0, 0), V3(1, 0, 0), 0, kInf, &hit));  // along it
  EXPECT_FALSE(bvh.intersect(V3(3, 3, 0), V3(0, 0, 1), 0, kInf, &hit));
  EXPECT_FALSE(bvh.intersect(V3(2, 0, 1), V3(0, 0, -1), 0, kInf, &hit));
  EXPECT_EQ(hit.triangle, -1);
  ASSERT_TRUE(bvh.intersect(V3(0.25, 2.25, 1), V3(0, 0, -2), 0, kInf, &hit));
  EXPECT_EQ(hit.triangle, 2);
  EXPECT_DOUBLE_EQ(hit.t, 0.5);

  const auto expect_closest = [&](const V3& p, const V3& point, double distance) {
    SCOPED_TRACE(::testing::Message() << "point " << p.transpose());
    const ClosestPoint c = bvh.closest_point(p);
    ASSERT_TRUE(c.point.allFinite() && c.barycentric.allFinite() && std::isfinite(c.distance));
    expect_consistent(bvh, c, p);
    EXPECT_LT((c.point - point).norm(), 1e-15);
    EXPECT_NEAR(c.distance, distance, 1e-15);
  };
  expect_closest(V3(0.25, -0.3, 0), V3(0.25, 0, 0), 0.3);
  expect_closest(V3(0.75, 0, 0.5), V3(0.75, 0, 0), 0.5);
  expect_closest(V3(-0.4, 0, 0), V3(0, 0, 0), 0.4);
  expect_closest(V3(3, 3, 3.5), V3(3, 3, 3), 0.5);
  expect_closest(V3(2.5, 0, 0), V3(2, 0, 0), 0.5);
  expect_closest(V3(2, 0.5, 0), V3(2, 1e-12, 0), 0.5 - 1e-12);
  expect_closest(V3(0.25, 2.25, -0.1), V3(0.25, 2.25, 0), 0.1);

  // Beyond a corner shared with a zero-area triangle, the triangle with area is the answer,
  // whichever comes first.
  for (const Triangles& order : {Triangles{{0, 1, 2}, {1, 3, 4}}, Triangles{{1, 3, 4}, {0, 1, 2}}}) {
    const TriangleBvh shared({{0, 0, 0}, {1, 0, 0}, {0.5, 0, 0}, {2, 0, 0}, {1, 1, 0}}, order);
    const ClosestPoint c = shared.closest_point(V3(1, -0.5, 0.5));
    EXPECT_EQ(c.point, V3(1, 0, 0));
    EXPECT_NE(shared.face_normal(c.triangle), V3::Zero());
  }

  // A mesh of nothing but zero-area triangles.
  const TriangleBvh flat({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 1, 2}, {1, 1, 1}, {0, 2, 1}});
  EXPECT_FALSE(flat.empty());
  EXPECT_FALSE(flat.intersect(V3(1, 1, 0), V3(0, 0, 1), -kInf, kInf, nullptr));
  const ClosestPoint c = flat.closest_point(V3(1, 0, 1));
  EXPECT_LT((c.point - V3(2.0 / 3, 2.0 / 3, 2.0 / 3)).norm(), 1e-15);
}

// A needle 1 m long and 1 um wide, turned off the axes: its closest points are exact to
// a nanometre (the weights lose machine epsilon / 1e-6; the dot-product expansion of
// the region test would lose epsilon / 1e-12, about 1e-4).
TEST(TriangleBvh, ThinTrianglesKeepTheirClosestPointsExact) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.7, V3(1, 2, 3).normalized()).toRotationMatrix();
  const V3 offset(0.3, -0.2, 0.1);
  const auto place = [&](const V3& p) -> V3 { return turn * p + offset; };
  const TriangleBvh bvh({place(V3(0, 0, 0)), place(V3(1, 0, 0)), place(V3(1, 1e-6, 0))}, {{0, 1, 2}});
  const V3 normal = turn * V3(0, 0, 1);
  EXPECT_NEAR(bvh.face_normal(0).dot(normal), 1.0, 1e-9);
  std::mt19937 random(61);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int q = 0; q < 1000; ++q) {
    const double x = 0.01 + 0.98 * unit(random);
    const V3 foot = place(V3(x, x * 1e-6 * (0.01 + 0.98 * unit(random)), 0));
    const double height = unit(random) - 0.5;
    const V3 p = foot + height * normal;
    SCOPED_TRACE(::testing::Message() << "point " << q);
    const ClosestPoint c = bvh.closest_point(p);
    expect_consistent(bvh, c, p);
    EXPECT_LT((c.point - foot).norm(), 1e-9);
    EXPECT_NEAR(c.distance, std::abs(height), 1e-9);
    TriangleHit hit;
    ASSERT_TRUE(bvh.intersect(foot + normal, -normal, 0, kInf, &hit));
    EXPECT_NEAR(hit.t, 1.0, 1e-9);  // also epsilon / 1e-6: the sliver's plane is that uncertain
  }
}

// 100 copies of one triangle (no centroid spread: median splits) and 480 triangles at
// x = 2^-i (the binned SAH peels a few off per level, 129 levels deep without the
// median splits below its depth; the query stack holds 128).
TEST(TriangleBvh, FallbackSplitsHandleCoincidentAndExponentiallySpacedTriangles) {
  Soup copies;
  copies.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int i = 0; i < 100; ++i) copies.triangles.push_back({0, 1, 2});
  const TriangleBvh same(copies.positions, copies.triangles);
  TriangleHit hit;
  ASSERT_TRUE(same.intersect(V3(0.2, 0.2, 1), V3(0, 0, -1), 0, kInf, &hit));
  EXPECT_EQ(hit.t, 1.0);
  EXPECT_NEAR(same.closest_point(V3(0.2, 0.2, -2)).distance, 2.0, 1e-15);

  Soup spaced;
  for (int i = 0; i < 480; ++i) {
    const double x = std::ldexp(1.0, -i), s = x / 4;
    const int32_t first = static_cast<int32_t>(spaced.positions.size());
    spaced.positions.push_back(V3(x, -s, 0));
    spaced.positions.push_back(V3(x + s, s, 0));
    spaced.positions.push_back(V3(x - s, s, 0));
    spaced.triangles.push_back({first, first + 1, first + 2});
  }
  const TriangleBvh bvh(spaced.positions, spaced.triangles);
  for (int i = 0; i < 480; ++i) {
    const double x = std::ldexp(1.0, -i);
    ASSERT_TRUE(bvh.intersect(V3(x, 0, 1), V3(0, 0, -1), 0, kInf, &hit)) << i;
    EXPECT_EQ(hit.triangle, i);
    const ClosestPoint c = bvh.closest_point(V3(x, 0, x));
    EXPECT_EQ(c.triangle, i);
    EXPECT_NEAR(c.distance, x, x * 1e-12);
  }
  std::mt19937 random(71);
  for (int q = 0; q < 500; ++q) {
    const V3 p = uniform_in_box(random, 1.0);
    EXPECT_NEAR(bvh.closest_point(p).distance, brute_force_distance(spaced, p), 1e-12);
  }
}

TEST(TriangleBvh, AnEmptyMeshHitsNothing) {
  for (const TriangleBvh& bvh : {TriangleBvh(), TriangleBvh({{0, 0, 0}, {1, 0, 0}}, {})}) {
    EXPECT_TRUE(bvh.empty());
    TriangleHit hit;
    hit.t = 7;
    EXPECT_FALSE(bvh.intersect(V3::Zero(), V3(0, 0, 1), -kInf, kInf, &hit));
    EXPECT_EQ(hit.t, 7);
    const ClosestPoint c = bvh.closest_point(V3::Zero());
    EXPECT_EQ(c.triangle, -1);
    EXPECT_EQ(c.distance, kInf);
  }
}

TEST(TriangleBvh, BrokenMeshesAreInternalErrors) {
  const std::vector<V3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_NO_THROW((TriangleBvh(positions, {{0, 1, 2}})));
  EXPECT_THROW((TriangleBvh(positions, {{0, 1, 2}, {0, 3, 2}})), InternalError);
  EXPECT_THROW((TriangleBvh(positions, {{-1, 1, 2}})), InternalError);
  EXPECT_THROW((TriangleBvh({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}, {{0, 1, 2}})), InternalError);
  // A non-finite vertex no triangle uses is no matter.
  EXPECT_NO_THROW((TriangleBvh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {kInf, 0, 0}}, {{0, 1, 2}})));
}

// Queries from two threads at once give what one thread gives; so does a second build.
TEST(TriangleBvh, ConcurrentQueriesAndRebuildsAgree) {
  const Soup soup = random_soup(500, 81);
  const TriangleBvh bvh(soup.positions, soup.triangles);
  const TriangleBvh again(soup.positions, soup.triangles);
  std::mt19937 random(82);
  std::vector<std::pair<V3, V3>> queries;
  for (int q = 0; q < 4000; ++q) queries.push_back({uniform_in_box(random, 1.5), uniform_in_box(random, 1.0)});
  struct Answer {
    TriangleHit hit;
    ClosestPoint closest;
  };
  const auto answer_all = [&](const TriangleBvh& tree, std::vector<Answer>* answers) {
    answers->resize(queries.size());
    for (size_t q = 0; q < queries.size(); ++q) {
      tree.intersect(queries[q].first, queries[q].second, 0, kInf, &(*answers)[q].hit);
      (*answers)[q].closest = tree.closest_point(queries[q].first);
    }
  };
  std::vector<Answer> serial, rebuilt, first, second;
  answer_all(bvh, &serial);
  answer_all(again, &rebuilt);
  std::thread a([&] { answer_all(bvh, &first); });
  std::thread b([&] { answer_all(bvh, &second); });
  a.join();
  b.join();
  for (const auto* other : {&rebuilt, &first, &second})
    for (size_t q = 0; q < queries.size(); ++q) {
      EXPECT_EQ((*other)[q].hit.triangle, serial[q].hit.triangle);
      EXPECT_EQ((*other)[q].hit.t, serial[q].hit.t);
      EXPECT_EQ((*other)[q].closest.triangle, serial[q].closest.triangle);
      EXPECT_EQ((*other)[q].closest.point, serial[q].closest.point);
    }
}

// --- A depth image ------------------------------------------------------------------

// A lat-long sphere of radius 1 +- 0.15 (bumps), 100 x 50 quads: 10 000 triangles, the
// 200 at the poles of zero area.
Soup bumpy_sphere() {
  const int around = 100, rows = 50;
  Soup soup;
  for (int i = 0; i <= rows; ++i)
    for (int j = 0; j < around; ++j) {
      const double polar = kPi * i / rows, azimuth = 2 * kPi * j / around;
      const V3 dir(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
      const double radius = 1 + 0.15 * std::sin(5 * polar) * std::cos(7 * azimuth);
      soup.positions.push_back(radius * dir);
    }
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < around; ++j) {
      const int32_t a = i * around + j, b = i * around + (j + 1) % around;
      const int32_t c = a + around, d = b + around;
      soup.triangles.push_back({a, c, b});
      soup.triangles.push_back({b, c, d});
    }
  return soup;
}

TEST(TriangleBvh, DepthImageOfA10kTriangleMeshMatchesBruteForce) {
  const Soup soup = bumpy_sphere();
  ASSERT_EQ(soup.triangles.size(), 10000u);
  const auto build_start = std::chrono::steady_clock::now();
  const TriangleBvh bvh(soup.positions, soup.triangles);
  const double build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();

  // A pinhole camera 2.4 m away on +z looking down -z; d's z component is -1, so t is depth.
  const int width = 640, height = 480;
  const double focal = 500, cx = 319.5, cy = 239.5;
  const V3 eye(0.1, -0.05, 2.4);
  const auto ray_of = [&](int x, int y) { return V3((x - cx) / focal, (y - cy) / focal, -1); };
  std::vector<double> depth(width * height, 0);
  std::vector<int> triangle(width * height, -1);
  const auto start = std::chrono::steady_clock::now();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      TriangleHit hit;
      if (bvh.intersect(eye, ray_of(x, y), 0, kInf, &hit)) {
        depth[y * width + x] = hit.t;
        triangle[y * width + x] = hit.triangle;
      }
    }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int hits = 0;
  for (int t : triangle) hits += t >= 0;
  std::printf("bumpy sphere: %zu triangles built in %.1f ms; %d x %d rays (%d hit) in %.1f ms: %.2f Mrays/s, one thread\n",
              soup.triangles.size(), build_seconds * 1e3, width, height, hits, seconds * 1e3,
              width * height / seconds * 1e-6);
  EXPECT_GT(hits, width * height / 5);
  EXPECT_LT(hits, width * height);

  for (int pixel = 0; pixel < width * height; pixel += 97) {
    const int x = pixel % width, y = pixel / width;
    const ReferenceHit expected = brute_force_ray(soup, eye, ray_of(x, y), 0, kInf);
    ASSERT_EQ(triangle[pixel] >= 0, expected.triangle >= 0) << x << "," << y;
    if (expected.triangle < 0) continue;
    EXPECT_TRUE(triangle[pixel] == expected.triangle || std::abs(depth[pixel] - expected.t) <= 1e-9)
        << x << "," << y;
    EXPECT_NE(bvh.face_normal(triangle[pixel]), V3::Zero());
  }

  std::mt19937 random(91);
  std::vector<V3> points;
  for (int q = 0; q < 20000; ++q) points.push_back(uniform_in_box(random, 1.3));
  const auto closest_start = std::chrono::steady_clock::now();
  double total = 0;
  for (const V3& p : points) total += bvh.closest_point(p).distance;
  const double closest_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - closest_start).count();
  std::printf("bumpy sphere: %zu closest points in %.1f ms (mean distance %.3f m)\n", points.size(),
              closest_seconds * 1e3, total / points.size());
  for (size_t q = 0; q < points.size(); q += 40)
    EXPECT_NEAR(bvh.closest_point(points[q]).distance, brute_force_distance(soup, points[q]), 1e-9) << q;
}

}  // namespace
