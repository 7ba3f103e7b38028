// JSON forms of geometry for artifacts and reports: vectors as arrays, rigid transforms
// as 16 row-major numbers (FORMATS.md's convention), VolumeGrid as an object.
// Doubles are written with round-trip precision, so a value read back is bit-identical.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "skelseg/core/volume.h"

namespace skelseg {

inline nlohmann::json json_of(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline nlohmann::json json_of(const Eigen::Vector4d& v) { return {v.x(), v.y(), v.z(), v.w()}; }
inline nlohmann::json json_of(const Eigen::Isometry3d& t) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(t.matrix()(r, c));
  return a;
}
inline Eigen::Vector3d vec3_of(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
inline Eigen::Isometry3d isometry_of(const nlohmann::json& j) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = j.at(r * 4 + c).get<double>();
  return t;
}
inline nlohmann::json json_of(const VolumeGrid& g) {
  return {{"grid_to_world", json_of(g.grid_to_world)},
          {"voxel_size", g.voxel_size},
          {"dims", {g.dims.x(), g.dims.y(), g.dims.z()}}};
}
inline VolumeGrid volume_grid_of(const nlohmann::json& j) {
  VolumeGrid g;
  g.grid_to_world = isometry_of(j.at("grid_to_world"));
  g.voxel_size = j.at("voxel_size").get<double>();
  g.dims = {j.at("dims").at(0).get<int>(), j.at("dims").at(1).get<int>(), j.at("dims").at(2).get<int>()};
  return g;
}

}  // namespace skelseg
