// The rig as binary FBX 7.4, written by the project.
//
// Why our own writer: Debian's assimp 5.2 writes corrupt binary FBX (nested records
// lose their null sentinels, assimp issue 4686, fixed only after 5.2.5) and writes no
// BindPose, which skinned imports need.
//
// In: a Rig (model frame: +Y up, metres; rest pose = the scanned pose) that passes
// check_rig_for_export. Out: one little-endian binary FBX 7400 file:
//   header "Kaydara FBX Binary  \0\x1a\0" + version; node records (end offset, property
//   count, property bytes, name, properties, children, then a 13-byte null sentinel
//   after the children, or in place of them when a record has no properties); a null
//   record ends the top level; then the standard footer.
//   FBXHeaderExtension, FileId, CreationTime, Creator;
//   GlobalSettings: UpAxis 1 (+Y), FrontAxis 2 (+Z), CoordAxis 0 (+X), UnitScaleFactor
//     100 (1 unit = 100 cm: positions stay in metres and import at true size; Blender's
//     importer scales by UnitScaleFactor / 100);
//   Documents, References, Definitions (object counts);
//   Objects: Geometry "Mesh" (Vertices, PolygonVertexIndex with each triangle's last
//     index stored as -(i+1), LayerElementNormal ByVertice/Direct, LayerElementColor
//     ByPolygonVertex/IndexToDirect with the sRGB colours / 255 and alpha 1, Layer 0);
//     Model "Mesh" at the root, untransformed; one Model "LimbNode" per joint (same
//     name, Lcl Translation relative to its parent) with a NodeAttribute "LimbNode";
//     a Deformer "Skin" with one SubDeformer "Cluster" per joint (Indexes, Weights of
//     the vertices it moves, Transform = translation(-joint), TransformLink =
//     translation(joint)); a Pose "BindPose" with the mesh and every joint;
//   with a texture (Rig::texture): LayerElementUV "UVMap" (ByPolygonVertex/IndexToDirect,
//     deduplicated, v = 1 - glTF's v) and LayerElementMaterial (AllSame, material 0) in
//     layer 0; a Material (lambert, DiffuseColor white), a Texture "TextureVideoClip" and
//     a Video "Clip" whose Content embeds the PNG (FileName/RelativeFilename: NAME.png,
//     the name Blender's importer packs it under);
//   Connections (OO): mesh model -> root, geometry -> mesh model, joints -> parent or
//     root, attribute -> joint, skin -> geometry, cluster -> skin, joint -> cluster;
//     material -> mesh model, texture -> material (OP "DiffuseColor"), video -> texture.
// Arrays of 128 bytes or more are zlib-compressed (array encoding 1, level 1, as Blender's
// exporter writes them: issue 24 item 3); smaller ones are raw (encoding 0).
// The FileId/CreationTime/footer are fixed, so the same rig gives the same bytes.
// fbx_bytes returns the file's bytes; write_fbx writes them atomically (temp + rename).
// Errors: InputError(path, field, ...) for a bad rig (check_rig_for_export);
// InternalError "cannot write PATH: ..." when the file cannot be written.
#pragma once

#include <string>

#include "skelseg/core/rig.h"

namespace skelseg {

// name: the mesh's name in the file; empty: rig.name.
std::string fbx_bytes(const Rig& rig, const std::string& source = "rig.fbx", const std::string& name = "");
void write_fbx(const Rig& rig, const std::string& path);

}  // namespace skelseg
