// The boundary of a voxel set as a closed triangle mesh, for pictures of voxels (the
// report's removed ground, artefacts and cut voxels) and as a stand-in surface.
//
// In : a SolidIndex of the voxels to show (make_solid_index of any dense mask), the
//      transform from the index's world frame (grid.grid_to_world's target) to the output
//      frame (e.g. world_to_model), optionally a label per solid id (e.g. its bone).
// Out: Mesh in the output frame (m): every voxel face without a solid neighbour becomes
//      four CCW triangles (seen from outside) fanned about the face's centre; corner
//      vertices are shared between faces, so the mesh is closed. Per vertex: solid_voxel =
//      the solid id of the voxel whose face created it first (ids in increasing order),
//      bone = label[solid_voxel] (-1 without labels), part 0. normals and colors are left
//      empty (render flat, colour as you like). Deterministic.
// Cost: one pass over the solid ids and their 6 neighbours; a hash map of corners.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/distance/solid_index.h"

namespace skelseg {

Mesh voxel_boundary_mesh(const SolidIndex& index, const Eigen::Isometry3d& world_to_frame,
                         const std::vector<int32_t>* label = nullptr);

}  // namespace skelseg
