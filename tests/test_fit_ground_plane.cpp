// fit_ground_plane against a known tilted plane: noisy points with outliers,
// degenerate inputs, orientation towards the cameras, determinism.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "skelseg/cleanup/fit_ground_plane.h"
#include "skelseg/core/error.h"

namespace {

using namespace skelseg;

struct TruthPlane {
  Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
  Eigen::Vector3d origin = Eigen::Vector3d(0.1, 0.05, -0.2);  // a point on it
  double offset() const { return -normal.dot(origin); }
  Eigen::Vector3d point(double a, double b) const {
    const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
    return origin + a * u + b * v;
  }
};

std::vector<Eigen::Vector3d> cameras_above(const TruthPlane& t) {
  return {t.point(0.3, 0) + 0.4 * t.normal, t.point(-0.3, 0.1) + 0.5 * t.normal,
          t.point(0, -0.3) + 0.3 * t.normal};
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

TEST(FitGroundPlane, NoisyPointsWithTwentyPercentOutliers) {
  const TruthPlane t;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> spread(-0.15, 0.15);
  std::normal_distribution<double> noise(0, 0.0008);
  std::uniform_real_distribution<double> off_plane(0.01, 0.08);
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> is_outlier;
  for (int i = 0; i < 60; ++i) {
    const bool outlier = i % 5 == 0;  // 20 %: clicks that hit the toy, above the ground
    const double a = spread(rng), b = spread(rng);
    const double height = outlier ? off_plane(rng) : noise(rng);
    points.push_back(t.point(a, b) + height * t.normal);
    is_outlier.push_back(outlier);
  }
  const GroundPlane plane = fit_ground_plane(points, cameras_above(t), {}, "a.json", "/ground/points");
  EXPECT_LT(angle_deg(plane.normal, t.normal), 1.0);
  EXPECT_NEAR(plane.offset, t.offset(), 0.001);
  EXPECT_NEAR(plane.normal.norm(), 1.0, 1e-12);
  EXPECT_LT(plane.rms, 0.0015);
  EXPECT_GT(plane.rms, 0.0003);
  EXPECT_EQ(plane.inliers.size() + plane.rejected.size(), points.size());
  for (int i : plane.rejected) EXPECT_TRUE(is_outlier[i]) << i;
  EXPECT_EQ(plane.rejected.size(), 12u);
  // Deterministic: the same input gives the same plane, bit for bit.
  const GroundPlane again = fit_ground_plane(points, cameras_above(t), {}, "a.json", "/ground/points");
  EXPECT_EQ(again.normal, plane.normal);
  EXPECT_EQ(again.offset, plane.offset);
}

TEST(FitGroundPlane, ExhaustiveTriplesForFewPoints) {
  const TruthPlane t;
  std::vector<Eigen::Vector3d> points = {t.point(0, 0), t.point(0.1, 0), t.point(0, 0.1),
                                         t.point(0.1, 0.1) + 0.0005 * t.normal,
                                         t.point(0.05, 0.05) + 0.03 * t.normal};
  const GroundPlane plane = fit_ground_plane(points, cameras_above(t), {}, "a.json", "/ground/points");
  EXPECT_EQ(plane.rejected, std::vector<int>{4});
  EXPECT_LT(angle_deg(plane.normal, t.normal), 1.0);
}

TEST(FitGroundPlane, NormalPointsTowardsTheCameras) {
  const TruthPlane t;
  std::vector<Eigen::Vector3d> points = {t.point(0, 0), t.point(0.1, 0), t.point(0, 0.1),
                                         t.point(-0.1, -0.05)};
  GroundPlane above = fit_ground_plane(points, cameras_above(t), {}, "a.json", "/ground/points");
  EXPECT_GT(above.normal.dot(t.normal), 0.999);
  for (const auto& c : cameras_above(t)) EXPECT_GT(above.signed_distance(c), 0);
  // Cameras below the plane (a rig looking up through glass): the normal flips.
  std::vector<Eigen::Vector3d> below;
  for (const auto& c : cameras_above(t)) below.push_back(c - 1.0 * t.normal);
  GroundPlane flipped = fit_ground_plane(points, below, {}, "a.json", "/ground/points");
  EXPECT_LT(flipped.normal.dot(t.normal), -0.999);
  EXPECT_NEAR(flipped.offset, -t.offset(), 1e-9);
  // Majority wins: two above, one below.
  std::vector<Eigen::Vector3d> mixed = cameras_above(t);
  mixed[0] -= 2.0 * t.normal;
  EXPECT_GT(fit_ground_plane(points, mixed, {}, "a.json", "/ground/points").normal.dot(t.normal), 0.999);
}

void expect_input_error(const std::vector<Eigen::Vector3d>& points, const std::string& needle) {
  try {
    fit_ground_plane(points, {}, {}, "ann.json", "/ground/points");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "ann.json");
    EXPECT_EQ(e.field(), "/ground/points");
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(FitGroundPlane, DegenerateInputsAreInputErrors) {
  const Eigen::Vector3d a(0.1, 0.2, 0.3), dir = Eigen::Vector3d(1, 2, -0.5).normalized();
  expect_input_error({a, a + 0.1 * dir, a + 0.25 * dir, a - 0.1 * dir}, "one line");
  expect_input_error({a, a, a}, "coincident");
  // Nearly on a line: 0.2 mm off it.
  const Eigen::Vector3d side = dir.unitOrthogonal();
  expect_input_error({a, a + 0.1 * dir + 0.0002 * side, a + 0.2 * dir}, "one line");
  expect_input_error({a, a + dir}, "at least 3 points");
  expect_input_error({a, a + dir, Eigen::Vector3d(NAN, 0, 0)}, "not finite");
  // Nearly coincident: within half a millimetre of each other.
  expect_input_error({a, a + Eigen::Vector3d(0.0003, 0, 0), a + Eigen::Vector3d(0, 0.0003, 0.0001)},
                     "coincident");
}

TEST(FitGroundPlane, GivenPlaneIsNormalisedAndOriented) {
  const TruthPlane t;
  const Eigen::Vector4d given(-2 * t.normal.x(), -2 * t.normal.y(), -2 * t.normal.z(), -2 * t.offset());
  const GroundPlane plane = orient_ground_plane(given, cameras_above(t), "a.json", "/ground/plane");
  EXPECT_NEAR((plane.normal - t.normal).norm(), 0, 1e-12);
  EXPECT_NEAR(plane.offset, t.offset(), 1e-12);
  EXPECT_EQ(plane.rms, 0);
  EXPECT_THROW(orient_ground_plane(Eigen::Vector4d(0, 0, 0, 1), {}, "a.json", "/ground/plane"),
               InputError);
}

}  // namespace
