// BoneShape against ground truth computed independently, in the 2D cross-section
// through the axis and the point: the hull's profile is the 2D convex hull of two
// circles (inside iff in a circle or in the quadrilateral of the outer tangent
// points), and the exact signed distance to a convex set is
// max over unit n of (q.n - h(n)), h(n) = max(o1.n + r1, o2.n + r2) its support function.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "skelseg/skeleton/bone_shape.h"

namespace {

using skelseg::BoneShape;
constexpr double kPi = 3.14159265358979323846;

struct Profile {
  Eigen::Vector2d q;  // (along axis from c1, distance from axis)
  double length, r1, r2;
};

Profile profile_of(const Eigen::Vector3d& c1, double r1, const Eigen::Vector3d& c2, double r2,
                   const Eigen::Vector3d& p) {
  const double length = (c2 - c1).norm();
  const Eigen::Vector3d a = (c2 - c1) / length;
  const double x = (p - c1).dot(a);
  const double y = ((p - c1) - x * a).norm();
  return {{x, y}, length, r1, r2};
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Inside test in the cross-section (needs |r2 - r1| < length).
bool truth_inside(const Profile& f) {
  const Eigen::Vector2d o1(0, 0), o2(f.length, 0);
  if ((f.q - o1).norm() <= f.r1 || (f.q - o2).norm() <= f.r2) return true;
  // Outer tangent line n.q = r1 with n.o2 + r2 = r1.
  const double nx = (f.r1 - f.r2) / f.length, ny = std::sqrt(1 - nx * nx);
  const Eigen::Vector2d up(nx, ny), down(nx, -ny);
  const Eigen::Vector2d quad[4] = {o1 + f.r1 * down, o2 + f.r2 * down, o2 + f.r2 * up,
                                   o1 + f.r1 * up};  // counter-clockwise
  for (int i = 0; i < 4; ++i) {
    if (cross2(quad[(i + 1) % 4] - quad[i], f.q - quad[i]) < 0) return false;
  }
  return true;
}

double truth_signed_distance(const Profile& f, int samples = 4000) {
  const Eigen::Vector2d o1(0, 0), o2(f.length, 0);
  double best = -1e300, best_theta = 0;
  auto value = [&](double theta) {
    const Eigen::Vector2d n(std::cos(theta), std::sin(theta));
    return f.q.dot(n) - std::max(o1.dot(n) + f.r1, o2.dot(n) + f.r2);
  };
  for (int i = 0; i < samples; ++i) {
    const double theta = 2 * kPi * i / samples;
    const double v = value(theta);
    if (v > best) best = v, best_theta = theta;
  }
  // Golden-section refinement around the best sample (the function is unimodal there).
  double lo = best_theta - 2 * kPi / samples, hi = best_theta + 2 * kPi / samples;
  for (int it = 0; it < 60; ++it) {
    const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
    if (value(m1) < value(m2)) lo = m1; else hi = m2;
  }
  return std::max(best, value(0.5 * (lo + hi)));
}

struct Case {
  Eigen::Vector3d c1;
  double r1;
  Eigen::Vector3d c2;
  double r2;
};

std::vector<Case> cases() {
  return {{{0, 0, 0}, 0.03, {0.1, 0.02, -0.01}, 0.015},    // r1 > r2
          {{0.01, -0.02, 0.03}, 0.01, {-0.05, 0.08, 0.02}, 0.04},  // r1 < r2
          {{0, 0, 0}, 0.02, {0, 0, 0.12}, 0.02},            // capsule
          {{0, 0, 0}, 0.05, {0.06, 0.01, 0}, 0.001},        // nearly contained
          {{0, 0, 0}, 0.0, {0.1, 0, 0}, 0.03}};             // a cone with its tip
}

TEST(BoneShape, PrecomputesCutSurfacesOfTheTangentCone) {
  const BoneShape b({0, 0, 0}, 0.03, {0.1, 0, 0}, 0.01);
  EXPECT_NEAR(b.sin_alpha, -0.2, 1e-15);
  EXPECT_NEAR(b.cos_alpha, std::sqrt(0.96), 1e-15);
  EXPECT_NEAR(b.cut_centre1.x(), 0.006, 1e-15);  // c1 - v r1 sin(alpha)
  EXPECT_NEAR(b.cut_centre2.x(), 0.102, 1e-15);
  EXPECT_NEAR(b.cut_radius1, 0.03 * std::sqrt(0.96), 1e-15);
  // The cut circles lie on the spheres.
  EXPECT_NEAR(std::hypot(b.cut_centre1.x(), b.cut_radius1), 0.03, 1e-15);
  EXPECT_NEAR(std::hypot(b.cut_centre2.x() - 0.1, b.cut_radius2), 0.01, 1e-15);
  EXPECT_FALSE(b.degenerate);
}

TEST(BoneShape, ContainsAgreesWithTheCrossSectionTruth) {
  std::mt19937_64 rng(7);
  for (const Case& c : cases()) {
    const BoneShape bone(c.c1, c.r1, c.c2, c.r2);
    const Eigen::Vector3d lo = c.c1.cwiseMin(c.c2).array() - 0.06;
    const Eigen::Vector3d hi = c.c1.cwiseMax(c.c2).array() + 0.06;
    std::uniform_real_distribution<double> u(0, 1);
    const int n = 100000;
    int inside = 0, disagree = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p{lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()),
                              lo.z() + u(rng) * (hi.z() - lo.z())};
      const Profile f = profile_of(c.c1, c.r1, c.c2, c.r2, p);
      const bool truth = truth_inside(f);
      inside += truth;
      if (bone.contains(p) != truth) {
        ++disagree;
        ASSERT_LT(std::abs(truth_signed_distance(f)), 1e-9) << "at " << p.transpose();
      }
    }
    EXPECT_GT(inside, n / 50);  // the sampling box is not mostly empty
    EXPECT_LE(disagree, n / 1000);
  }
}

TEST(BoneShape, SignedDistanceIsExact) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 0.05);
  for (const Case& c : cases()) {
    const BoneShape bone(c.c1, c.r1, c.c2, c.r2);
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3d p = 0.5 * (c.c1 + c.c2) + Eigen::Vector3d{g(rng), g(rng), g(rng)};
      const Profile f = profile_of(c.c1, c.r1, c.c2, c.r2, p);
      const double truth = truth_signed_distance(f);
      ASSERT_NEAR(bone.signed_distance(p), truth, 1e-9) << "at " << p.transpose();
      EXPECT_EQ(bone.contains(p), truth <= 0) << "at " << p.transpose();
    }
  }
}

TEST(BoneShape, OneSphereInsideTheOtherIsTheBiggerSphere) {
  const Eigen::Vector3d c1(0, 0, 0), c2(0.02, 0, 0);
  for (const BoneShape& b : {BoneShape(c1, 0.05, c2, 0.02), BoneShape(c2, 0.02, c1, 0.05),
                             BoneShape(c1, 0.05, c1, 0.02)}) {
    EXPECT_TRUE(b.degenerate);
    EXPECT_TRUE(b.contains({0.0499, 0, 0}));
    EXPECT_TRUE(b.contains({-0.0499, 0, 0}));
    EXPECT_FALSE(b.contains({0.0501, 0, 0}));
    EXPECT_FALSE(b.contains({0, 0.0501, 0}));
    EXPECT_NEAR(b.signed_distance({0.1, 0, 0}), 0.05, 1e-15);
    EXPECT_NEAR(b.signed_distance({0, 0, 0}), -0.05, 1e-15);
  }
}

TEST(BoneShape, PaperAbsoluteValueWouldAcceptPointsBehindTheCut) {
  // A point behind c1's cut plane but outside sphere 1 must be outside; with
  // t1 = |v.w| it would be mirrored forward and wrongly accepted.
  const BoneShape b({0, 0, 0}, 0.02, {0.1, 0, 0}, 0.02);
  const Eigen::Vector3d behind(-0.015, 0.015, 0);  // |p - c1| = 0.0212 > r1
  EXPECT_FALSE(b.contains(behind));
  EXPECT_NEAR(b.signed_distance(behind), std::hypot(0.015, 0.015) - 0.02, 1e-15);
  EXPECT_TRUE(b.contains({0.05, 0.0199, 0}));
  EXPECT_FALSE(b.contains({0.05, 0.0201, 0}));
}

TEST(BoneShape, RejectsNegativeRadius) {
  EXPECT_THROW(BoneShape({0, 0, 0}, -0.01, {1, 0, 0}, 0.01), std::invalid_argument);
}

}  // namespace
