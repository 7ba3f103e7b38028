// JSON forms of geometry for artifacts and reports: vectors as arrays, rigid transforms
// as 16 row-major numbers (FORMATS.md's convention), VolumeGrid as an object.
// Doubles are written with round-trip precision, so a value read back is bit-identical.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "skelseg/core/volume.h"

namespace skelseg {

// An integer of type Int from a JSON integer: a float (2.5, 1e30), a value outside Int's
// range or another type throws std::out_of_range (an artifact that cannot be read back is
// recomputed). nlohmann's get<Int>() would cast instead: undefined behaviour for a float
// out of Int's range, a silent wrap for a big integer.
template <class Int>
Int int_of(const nlohmann::json& j) {
  static_assert(std::is_integral_v<Int>);
  using Limits = std::numeric_limits<Int>;
  if (j.is_number_unsigned()) {
    const uint64_t u = j.get<uint64_t>();
    if (u <= static_cast<uint64_t>(Limits::max())) return static_cast<Int>(u);
  } else if (j.is_number_integer()) {
    const int64_t v = j.get<int64_t>();
    if constexpr (std::is_signed_v<Int>) {
      if (v >= static_cast<int64_t>(Limits::min()) && v <= static_cast<int64_t>(Limits::max())) return static_cast<Int>(v);
    } else {
      if (v >= 0 && static_cast<uint64_t>(v) <= static_cast<uint64_t>(Limits::max())) return static_cast<Int>(v);
    }
  } else {
    throw std::out_of_range("expected an integer, got " + j.dump());
  }
  throw std::out_of_range("integer out of range: " + j.dump());
}
template <class Int>
std::vector<Int> ints_of(const nlohmann::json& j) {
  if (!j.is_array()) throw std::out_of_range("expected an array of integers");
  std::vector<Int> out;
  out.reserve(j.size());
  for (const auto& v : j) out.push_back(int_of<Int>(v));
  return out;
}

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
  g.dims = {int_of<int>(j.at("dims").at(0)), int_of<int>(j.at("dims").at(1)), int_of<int>(j.at("dims").at(2))};
  return g;
}

}  // namespace skelseg
