// A rigged mesh ready for export: the separated mesh, its joints (one per skeleton
// node) and per-vertex skin weights.
//
// Frame and units: model frame (+Y up, origin on the ground plane), metres. The rest
// pose is the scanned pose: joints sit at the node positions with identity rotation.
// The weight of bone parent->child belongs to the parent's joint (FORMATS.md section 3).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/core/mesh_texture.h"

namespace skelseg {

// Up to four influences per vertex (glTF's one JOINTS_0/WEIGHTS_0 set).
constexpr int kMaxSkinInfluences = 4;

struct SkinWeights {
  // Per vertex, parallel to Mesh::positions. Slots are sorted by decreasing weight;
  // weights sum to 1; unused slots hold joint 0 with weight 0.
  std::vector<std::array<uint16_t, kMaxSkinInfluences>> joints;  // joint = node index
  std::vector<std::array<float, kMaxSkinInfluences>> weights;
};

struct RigJoint {
  std::string name;                                    // the skeleton node's name
  int parent = -1;                                     // index into Rig::joints, -1 = root
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // model frame, m
};

struct Rig {
  std::string name;               // the job's name (file stem of the outputs)
  std::vector<RigJoint> joints;   // parents come before children
  Mesh mesh;
  SkinWeights skin;
  MeshTexture texture;  // empty: no texture (the vertex colours only)
};

}  // namespace skelseg
