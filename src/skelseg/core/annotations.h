// What a person gave after looking at the colour frames: ground clicks, points or
// a plane, and the skeleton's nodes (clicks in two or more frames, or a position)
// with their radii. See FORMATS.md section 2. Positions in world metres; pixels
// in colour-image coordinates.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "skelseg/core/skeleton.h"

namespace skelseg {

struct Click {
  int frame = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  std::string source;  // "annotations.json:/ground/clicks/2", for errors
};

struct GroundAnnotation {
  std::vector<Click> clicks;
  std::vector<Eigen::Vector3d> points;  // world
  std::optional<Eigen::Vector4d> plane; // a b c d with ax+by+cz+d = 0, world
};

struct NodeAnnotation {
  std::vector<Click> clicks;
  std::optional<Eigen::Vector3d> position;  // world; wins over clicks
  std::optional<double> radius;             // m; estimated downstream when absent
  std::string source;                       // "annotations.json:/skeleton/nodes/l_elbow"
};

struct Annotations {
  std::filesystem::path file;
  GroundAnnotation ground;
  std::string skeleton_template;      // "humanoid", "quadruped", or "" for an inline tree
  SkeletonTree tree;
  std::vector<NodeAnnotation> nodes;  // parallel to tree.names
};

}  // namespace skelseg
