#include "skelseg/synth/choose_node_clicks.h"

#include <cmath>
#include <limits>

#include "skelseg/core/error.h"
#include "skelseg/synth/synth_random.h"

namespace skelseg {

namespace {

double angle_between(double a, double b) {
  const double two_pi = 2 * 3.14159265358979323846;
  double d = std::fmod(std::abs(a - b), two_pi);
  return d > 0.5 * two_pi ? two_pi - d : d;
}

}  // namespace

std::vector<std::vector<Click>> choose_node_clicks(const ToyModel& model,
                                                   const std::vector<RingCamera>& cameras,
                                                   const Intrinsics& K, double noise_px,
                                                   uint64_t key) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double margin = 0.08 * K.width;
  auto project = [&](int frame, const Eigen::Vector3d& p_model, Eigen::Vector2d* px) {
    const Eigen::Vector3d p_cam = cameras[frame].camera_to_model.inverse() * p_model;
    return K.project(p_cam, px) && px->x() >= margin && px->y() >= margin &&
           px->x() <= K.width - 1 - margin && px->y() <= K.height - 1 - margin;
  };
  std::vector<std::vector<Click>> out(model.tree.size());
  for (int n = 0; n < model.tree.size(); ++n) {
    SynthRng rng(mix64(key ^ mix64(static_cast<uint64_t>(n))));
    for (double want : {25.0 * kDeg, 115.0 * kDeg}) {
      int best = -1;
      double best_score = std::numeric_limits<double>::infinity();
      Eigen::Vector2d best_px;
      for (size_t f = 0; f < cameras.size(); ++f) {
        Eigen::Vector2d px;
        if (!project(static_cast<int>(f), model.nodes[n], &px)) continue;
        const double score = angle_between(cameras[f].azimuth, want) +
                             0.3 * std::abs(cameras[f].elevation - 30.0 * kDeg);
        if (score < best_score) {
          best_score = score;
          best = static_cast<int>(f);
          best_px = px;
        }
      }
      if (best < 0) throw InternalError("synth: node " + model.tree.names[n] + " is in no view");
      Click c;
      c.frame = best;
      // Drawn y first (gcc's order of the former call's arguments; see ring_cameras.cpp).
      const double noise_y = rng.normal_truncated(3.0), noise_x = rng.normal_truncated(3.0);
      c.pixel = best_px + noise_px * Eigen::Vector2d(noise_x, noise_y);
      out[n].push_back(c);
    }
  }
  return out;
}

}  // namespace skelseg
