// The rig as glTF 2.0 binary (.glb), written with tinygltf.
//
// In: a Rig (model frame: +Y up, metres; rest pose = the scanned pose) that passes
// check_rig_for_export. Out: one .glb holding
//   - one mesh, one primitive (TRIANGLES): POSITION and NORMAL quantised
//     (KHR_mesh_quantization, in extensionsUsed and extensionsRequired: normalised SHORT
//     VEC3 in metres, a step of 31 um, each padded to 8 bytes; min/max as the stored
//     integers) when every coordinate lies within 1 m of the origin, else FLOAT VEC3
//     (min/max, normals renormalised in float) and no extension; COLOR_0 (normalised
//     UNSIGNED_SHORT VEC3, padded to 8 bytes: the 0-255 sRGB colours converted to linear
//     as glTF requires), JOINTS_0 (UNSIGNED_BYTE VEC4 for < 256
//     joints, else UNSIGNED_SHORT), WEIGHTS_0 (normalised UNSIGNED_SHORT VEC4, each
//     vertex's four summing to exactly 65535; zero-weight slots name joint 0), indices (UNSIGNED_SHORT
//     below 65536 vertices, else UNSIGNED_INT); a matte material (metallic 0, rough 1);
//   - node 0: the mesh node, named after the rig, at the scene root, untransformed;
//   - nodes 1..J: one per Rig::joints entry, same name, parented as the skeleton,
//     translation relative to the parent (rest rotations are identity);
//   - one skin: joints in Rig::joints order (so skin joint j = Rig joint j), skeleton =
//     the root joint, inverseBindMatrices = translation(-joint position).
// glb_bytes returns the file's bytes; write_gltf writes them atomically (temp + rename).
// Errors: InputError(path, field, ...) for a bad rig (check_rig_for_export);
// InternalError "cannot write PATH: ..." when the file cannot be written.
#pragma once

#include <string>

#include "skelseg/core/rig.h"

namespace skelseg {

// name: the mesh and scene name in the file; empty: rig.name (a job passes the scan's
// name, so the cached rig, which is shared by scans, need not be copied to rename it).
std::string glb_bytes(const Rig& rig, const std::string& source = "rig.glb", const std::string& name = "");
void write_gltf(const Rig& rig, const std::string& path);

}  // namespace skelseg
