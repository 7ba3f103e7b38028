#include "skelseg/synth/ring_cameras.h"

#include <cmath>

#include "skelseg/synth/synth_random.h"

namespace skelseg {

std::vector<RingCamera> ring_cameras(int cameras, int rings, const Eigen::Vector3d& target,
                                     uint64_t key) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double elevations3[3] = {15, 30, 45}, elevations2[2] = {20, 40};
  const double distances3[3] = {0.52, 0.48, 0.45}, distances2[2] = {0.5, 0.46};
  SynthRng rng(key);
  std::vector<RingCamera> out;
  for (int r = 0; r < rings; ++r) {
    const int n = cameras / rings + (r < cameras % rings ? 1 : 0);
    const double el = ((rings == 3 ? elevations3[r] : elevations2[r]) + rng.uniform(-2, 2)) * kDeg;
    const double dist = rings == 3 ? distances3[r] : distances2[r];
    for (int k = 0; k < n; ++k) {
      RingCamera c;
      c.ring = r;
      c.elevation = el;
      c.azimuth = 2 * 3.14159265358979323846 * (k + 0.5 * r) / n + rng.uniform(-2, 2) * kDeg;
      const double d = dist + rng.uniform(-0.02, 0.02);
      const Eigen::Vector3d eye =
          target + d * Eigen::Vector3d(std::cos(el) * std::sin(c.azimuth), std::sin(el),
                                       std::cos(el) * std::cos(c.azimuth));
      // Named draws, last coordinate first: the order of a call's arguments is unspecified
      // (gcc evaluates them right to left, clang left to right), and this is gcc's order, so
      // the scans gcc builds always made keep their bytes and clang builds now match them.
      const double aim_z = rng.uniform(-1, 1), aim_y = rng.uniform(-1, 1), aim_x = rng.uniform(-1, 1);
      const Eigen::Vector3d aim = target + Eigen::Vector3d(aim_x, aim_y, aim_z) * 0.004;
      const Eigen::Vector3d z = (aim - eye).normalized();
      const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
      const Eigen::Vector3d y = z.cross(x);
      c.camera_to_model.linear().col(0) = x;
      c.camera_to_model.linear().col(1) = y;
      c.camera_to_model.linear().col(2) = z;
      c.camera_to_model.translation() = eye;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace skelseg
