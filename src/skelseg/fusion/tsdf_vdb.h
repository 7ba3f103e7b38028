// Conversion of a TsdfVolume to and from OpenVDB grids, .vdb files and cache bytes.
//
// Grids (all share one transform):
//   "tsdf"   FloatGrid, metres, background +truncation, class GRID_UNKNOWN (unobserved
//            voxels are +truncation on both sides of the surface, so it is not an
//            OpenVDB narrow-band level set).
//   "weight" FloatGrid, background 0.
//   "color"  Vec3SGrid, RGB in 0..1 (byte / 255; bytes come back exactly as
//            round(value * 255)), background (0,0,0), vector type VEC_INVARIANT. Floats
//            rather than packed bytes: what vdb_view, Houdini and Blender read as colour.
//   "color_weight" FloatGrid, the colour average's weight, background 0.
// Active voxels = every voxel with weight > 0, in all four grids. Voxels with weight 0
// are not stored: by TsdfVolume's invariant they are (+truncation, 0, black, 0), so the
// round trip is lossless for every volume that keeps it (all volumes integrate_frame makes).
// Index space: OpenVDB voxel (i,j,k) is skelseg voxel (i,j,k). The transform maps index
// (i,j,k) to grid_to_world * ((i,j,k) + 0.5) * voxel_size (OpenVDB places index centres
// at integer coordinates), rotation included, so world positions agree with VolumeGrid.
// Metadata on "tsdf" keeps what the transform cannot carry bit-exactly:
//   skelseg_dims (vec3i), skelseg_voxel_size (double), skelseg_grid_to_world (mat4d,
//   column-vector convention as Eigen, stored transposed into OpenVDB's row-major Mat4d
//   layout: element (r,c) of grid_to_world is mat(c,r)), skelseg_truncation (float).
//
// Errors: missing grids or metadata, wrong grid types, voxels outside dims -> InputError
// (file = the .vdb path for read_tsdf_vdb, empty otherwise; field = the grid/metadata).
// A failed write -> InternalError. openvdb::initialize() is called internally as needed.
#pragma once

#include <openvdb/openvdb.h>

#include <filesystem>
#include <string>

#include "skelseg/core/volume.h"

namespace skelseg {

openvdb::GridPtrVec tsdf_to_vdb(const TsdfVolume& volume);
TsdfVolume tsdf_from_vdb(const openvdb::GridPtrVec& grids, const std::string& source = "");

// Writes the four grids to path via a temporary file in the same folder (fsync, then
// rename), so a killed run never leaves a partial .vdb. Readable by vdb_print / vdb_view.
void write_tsdf_vdb(const std::filesystem::path& path, const TsdfVolume& volume);
TsdfVolume read_tsdf_vdb(const std::filesystem::path& path);

// Lossless bytes for the stage cache. serialize_tsdf writes the faster format, a raw
// dump (measured against the VDB stream in bench/bench_serialize_tsdf.cpp):
//   "SKTSDF01", dims (3 x int32), voxel_size (double), grid_to_world (16 doubles,
//   row-major), truncation (float), tsdf (float x N), weight (float x N), rgb (3N bytes),
//   color_weight (float x N); little-endian, N = dims product.
// serialize_tsdf_vdb_stream writes the four grids as an in-memory OpenVDB stream.
// deserialize_tsdf reads either (told apart by the leading magic); bad bytes -> InputError.
std::string serialize_tsdf(const TsdfVolume& volume);
std::string serialize_tsdf_vdb_stream(const TsdfVolume& volume);
TsdfVolume deserialize_tsdf(const std::string& bytes, const std::string& source = "");

}  // namespace skelseg
