// The separated surface of a toy: a triangle mesh in the model frame whose vertices
// carry their bone, the solid voxel they were labelled from, and the fused colour.
//
// Frame and units: model frame (+Y up along the ground normal, origin on the ground
// plane), metres. Triangles wind counter-clockwise seen from outside the solid, so
// normals (unit, float) point out. One Mesh may hold several closed parts (the limbs the
// cuts separated); part[] names each vertex's connected part.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace skelseg {

struct Mesh {
  std::vector<Eigen::Vector3f> positions;      // model frame, m
  std::vector<Eigen::Vector3f> normals;        // unit, outward; parallel to positions
  std::vector<std::array<uint8_t, 3>> colors;  // RGB 0-255, the fused colour at the vertex
  // Per vertex: the bone (index into SkeletonTree::bones()), -1 when no bone reached it.
  std::vector<int32_t> bone;
  // Per vertex: the SolidIndex id of the solid voxel of the vertex's own part it takes
  // its bone from (skinning measures a bone's geodesic distance from there), -1 none.
  // The mesh stage may then move the bone to one sharing a node with the voxel's, by
  // the bone shapes (mesh/relabel_by_bone_shapes.h); the voxel stays.
  std::vector<int32_t> solid_voxel;
  // Per vertex: id of the vertex's connected part, 0..parts-1.
  std::vector<int32_t> part;
  std::vector<std::array<int32_t, 3>> triangles;  // vertex indices, CCW from outside

  size_t vertex_count() const { return positions.size(); }
};

}  // namespace skelseg
