#include "skelseg/skeleton/choose_model_grid.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/core/source_error.h"

namespace skelseg {

ModelFrame choose_model_grid(const Eigen::Isometry3d& world_to_model,
                             const std::vector<Eigen::Vector3d>& node_positions_world,
                             const std::vector<double>& node_radii,
                             const std::vector<std::string>& node_names,
                             const std::vector<std::string>& node_sources,
                             const ModelGridOptions& options) {
  if (!(options.size_m > 0) || options.resolution < 8) {
    throw InputError("config", "/fusion/volume", "the volume needs size_m > 0 and resolution >= 8");
  }
  const double voxel = options.size_m / options.resolution;
  std::vector<Eigen::Vector3d> model(node_positions_world.size());
  for (size_t i = 0; i < model.size(); ++i) model[i] = world_to_model * node_positions_world[i];
  // Centred horizontally on the model origin, which the model frame puts under the
  // toy's centre: the cube then moves only with the ground and the cameras, never with
  // a node edit (so an edit never re-runs fusion).
  Eigen::Vector3d corner(-0.5 * options.size_m, -options.below_ground_voxels * voxel, -0.5 * options.size_m);
  // Snap the corner to the voxel lattice of the model frame: the same toy and options
  // give the same grid, and voxel layers sit at whole voxels above the ground.
  corner.x() = std::floor(corner.x() / voxel) * voxel;
  corner.z() = std::floor(corner.z() / voxel) * voxel;

  const Eigen::Vector3d top = corner + Eigen::Vector3d::Constant(options.size_m);
  size_t worst = 0;
  double worst_out = 0;
  for (size_t i = 0; i < model.size(); ++i) {
    double r = i < node_radii.size() ? node_radii[i] : 0.0;
    Eigen::Vector3d below = (corner + Eigen::Vector3d::Constant(r)) - model[i];
    Eigen::Vector3d above = model[i] - (top - Eigen::Vector3d::Constant(r));
    double out = std::max(below.maxCoeff(), above.maxCoeff());
    if (out > worst_out) {
      worst_out = out;
      worst = i;
    }
  }
  if (worst_out > 0) {  // the node farthest out is named
    std::ostringstream msg;
    msg << "node " << node_names.at(worst) << " (with its radius) lies "
        << (worst_out < 0.01 ? std::round(worst_out * 1e4) / 10 : std::round(worst_out * 1000))
        << " mm outside the " << options.size_m << " m fusion volume placed on the ground around the skeleton; "
        << "check its clicks or position, or raise fusion.volume.size_m";
    throw input_error_at(worst < node_sources.size() ? node_sources[worst] : node_names.at(worst), msg.str());
  }
  ModelFrame frame;
  frame.world_to_model = world_to_model;
  frame.grid.voxel_size = voxel;
  frame.grid.dims = Eigen::Vector3i::Constant(options.resolution);
  frame.grid.grid_to_world = world_to_model.inverse() * Eigen::Translation3d(corner);
  return frame;
}

}  // namespace skelseg
