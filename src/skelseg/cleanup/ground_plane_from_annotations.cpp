#include "skelseg/cleanup/ground_plane_from_annotations.h"

#include <map>

#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"

namespace skelseg {

GroundPlane ground_plane_from_annotations(const Annotations& annotations, const Scan& scan,
                                          const GroundPlaneOptions& options,
                                          const LiftOptions& lift) {
  const std::string file = annotations.file.string();
  const GroundAnnotation& ground = annotations.ground;
  std::vector<Eigen::Vector3d> cameras;
  cameras.reserve(scan.frames.size());
  for (const auto& f : scan.frames) cameras.push_back(f.camera_to_world.translation());

  if (ground.plane) return orient_ground_plane(*ground.plane, cameras, file, "/ground/plane");
  if (!ground.points.empty()) {
    return fit_ground_plane(ground.points, cameras, options, file, "/ground/points");
  }
  if (ground.clicks.empty()) {
    throw InputError(file, "/ground", "no ground clicks, points or plane are given");
  }
  std::map<int, std::vector<size_t>> clicks_by_frame;
  for (size_t i = 0; i < ground.clicks.size(); ++i) {
    clicks_by_frame[ground.clicks[i].frame].push_back(i);
  }
  std::vector<Eigen::Vector3d> points(ground.clicks.size());
  for (const auto& [frame, indices] : clicks_by_frame) {
    if (frame < 0 || static_cast<size_t>(frame) >= scan.frames.size()) {
      // lift_click names the click and the frame.
      points[indices.front()] = lift_click(scan, ground.clicks[indices.front()], cv::Mat(), lift);
    }
    const cv::Mat depth = load_depth(scan, static_cast<size_t>(frame));
    for (size_t i : indices) points[i] = lift_click(scan, ground.clicks[i], depth, lift);
  }
  return fit_ground_plane(points, cameras, options, file, "/ground/clicks");
}

}  // namespace skelseg
