// The 3D skeleton of a job from its annotations: every node's world position,
// radius and reprojection errors, checked.
//
// In : annotations (tree + nodes parallel to tree.names), the scan, options.
// Out: Skeleton3d: the tree and, per node (same order), its position (world, m): the
//      given `position` when present (it wins over clicks: an adjusted node; its
//      clicks are then not used and reprojection_px stays empty), else
//      triangulate_node's; radius (m) when given, else empty (estimated downstream);
//      reprojection_px per click (px).
// Errors: triangulate_node's; a triangulated node whose largest reprojection error
//   exceeds options.max_reprojection_px is an InputError at the node's source naming
//   the worst click and its error (a click on the wrong spot or in the wrong frame).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"
#include "skelseg/skeleton/triangulate_node.h"

namespace skelseg {

struct SkeletonOptions {
  TriangulationOptions triangulation;
  double max_reprojection_px = 5.0;  // px; larger means a click is off
};

struct SkeletonNode3d {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, m
  std::optional<double> radius;                        // m; empty: to be estimated
  std::vector<double> reprojection_px;                 // per click; empty for a given position
  bool triangulated = false;                           // false when the position was given
  bool radius_estimated = false;                       // true once estimated from the solid
};

struct Skeleton3d {
  SkeletonTree tree;
  std::vector<SkeletonNode3d> nodes;  // parallel to tree.names
};

Skeleton3d build_skeleton(const Annotations& annotations, const Scan& scan,
                          const SkeletonOptions& options = {});

}  // namespace skelseg
