// Reads a rig back from a .glb that write_gltf wrote (io/write_gltf.h describes the
// layout; FORMATS.md section 3), for comparing a run's output with a stored baseline.
//
// In : the .glb path. Out: a Rig: mesh positions (model frame, m), normals, colours
//   (glTF's linear COLOR_0 back to 0-255 sRGB), triangles; joints = the skin's joints in
//   skin order, named as their nodes, parent = the nearest ancestor that is a skin joint
//   (-1 for the root), position = the sum of the translations from the scene root
//   (model frame, m); skin joints/weights per vertex as stored. Mesh::bone, part and
//   solid_voxel are left empty (a .glb does not hold them). Nothing is checked beyond
//   what reading needs: validity is check_rig_outputs.h's job.
// Errors: InputError(path, JSON pointer into the glTF, message) for a file tinygltf
//   cannot load, no mesh/primitive/skin, a missing attribute, an accessor of the wrong
//   type or count, an index out of range.
#pragma once

#include <filesystem>

#include "skelseg/core/rig.h"

namespace skelseg {

Rig read_glb_rig(const std::filesystem::path& path);

}  // namespace skelseg
