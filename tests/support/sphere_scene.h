// An analytic test scene for fusion: a sphere resting on the plane z = 0 (world z up),
// seen by cameras on a ring, with exact ray-sphere / ray-plane depths and colours.
// Header-only so that the benchmarks can render the same frames as the tests.
//
// Colours: the sphere is red where world x > centre x, blue where x < centre x; the plane
// is green. Depth is along the camera's z (m), 0 where a ray hits nothing.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "skelseg/core/camera.h"

namespace skelseg::testing {

struct SphereScene {
  Eigen::Vector3d centre = Eigen::Vector3d(0.0, 0.0, 0.06);  // m
  double radius = 0.06;                                       // m
  cv::Vec3b red = {220, 40, 30}, blue = {30, 60, 210}, plane = {60, 180, 70};

  // Ray parameter t (> 0) of the first hit of o + t*d, or -1; *on_sphere tells which.
  double hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, bool* on_sphere) const {
    double best = -1;
    const Eigen::Vector3d oc = o - centre;
    const double a = d.squaredNorm(), b = oc.dot(d), c = oc.squaredNorm() - radius * radius;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      if (t > 0) best = t, *on_sphere = true;
    }
    if (d.z() != 0) {
      const double t = -o.z() / d.z();
      if (t > 0 && (best < 0 || t < best)) best = t, *on_sphere = false;
    }
    return best;
  }
  cv::Vec3b colour_at(const Eigen::Vector3d& p, bool on_sphere) const {
    if (!on_sphere) return plane;
    return p.x() > centre.x() ? red : blue;
  }
};

// A camera at `position` looking at `target`, OpenCV axes (y down, world z up).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, y, z;
  pose.translation() = position;
  return pose;
}

// n cameras on a ring of `ring_radius` at `height`, all looking at `target`.
inline std::vector<Eigen::Isometry3d> ring_cameras(int n, double ring_radius = 0.45,
                                                   double height = 0.30,
                                                   const Eigen::Vector3d& target = {0, 0, 0.05}) {
  std::vector<Eigen::Isometry3d> poses;
  for (int f = 0; f < n; ++f) {
    const double a = 2 * M_PI * f / n + 0.1;
    poses.push_back(look_at(target + Eigen::Vector3d(ring_radius * std::cos(a),
                                                     ring_radius * std::sin(a), height),
                            target));
  }
  return poses;
}

inline Intrinsics vga_intrinsics() {
  Intrinsics in;
  in.width = 640, in.height = 480, in.fx = 570, in.fy = 570, in.cx = 319.5, in.cy = 239.5;
  return in;
}

// Renders depth (CV_32FC1, m; 0 = no hit) and, when colour is not null, RGB (CV_8UC3)
// for a camera with intrinsics `in` (distortion honoured) at pose camera_to_world.
// noise_sigma > 0 adds Gaussian depth noise (m) from a fixed seed.
inline cv::Mat render_depth(const SphereScene& scene, const Intrinsics& in,
                            const Eigen::Isometry3d& camera_to_world, cv::Mat* colour = nullptr,
                            double noise_sigma = 0.0, unsigned seed = 1) {
  cv::Mat depth(in.height, in.width, CV_32FC1, cv::Scalar(0));
  if (colour) colour->create(in.height, in.width, CV_8UC3), colour->setTo(cv::Scalar(0, 0, 0));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma > 0 ? noise_sigma : 1.0);
  const Eigen::Vector3d o = camera_to_world.translation();
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x) {
      const Eigen::Vector3d ray_cam = in.unproject(Eigen::Vector2d(x, y), 1.0);  // z = 1
      const Eigen::Vector3d d = camera_to_world.linear() * ray_cam;
      bool on_sphere = false;
      const double t = scene.hit(o, d, &on_sphere);
      if (t <= 0) continue;
      double z = t;  // ray_cam has z = 1, so t is the depth along z
      if (noise_sigma > 0) z += noise(rng);
      depth.at<float>(y, x) = float(z);
      if (colour) colour->at<cv::Vec3b>(y, x) = scene.colour_at(o + t * d, on_sphere);
    }
  return depth;
}

}  // namespace skelseg::testing
