// An artist's rigged character from a .glb: its node hierarchy, its triangles and the
// artist's skin weights, for posing and scanning it as a toy (synth/pose_rigged_model.h).
//
// In : a glTF 2.0 binary (.glb) with one scene. Every triangle primitive of every mesh
//      instance in the scene is read (modes TRIANGLES; others, lines and points, are an
//      error). A skinned instance (node with `skin`) uses its JOINTS_0/WEIGHTS_0 and the
//      skin's inverse bind matrices (glTF 2.0 section 3.7.3: the joints' world matrices
//      place it; the mesh node's own transform is ignored). An instance without a skin is
//      a rigid part: it follows its nearest ancestor that is a joint of some skin, with
//      weight 1 (a model made of pieces parented to bones); with no such ancestor it is
//      an InputError (nothing would move it). Morph targets are ignored (base shape).
// Out: scene-frame positions of the bind pose (the model's own units; glTF is +Y up);
//      per vertex up to four influences (node index, weight, and the vertex in that
//      node's rest frame, so a posed node's world matrix places it); the base colour as
//      a factor (linear RGB) and optionally a texture (RGB, sRGB bytes, rows top-down,
//      glTF's UV origin top-left) with per-vertex UVs.
// Errors: InputError(file, JSON pointer, ...) for anything unreadable or inconsistent.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

struct RiggedNode {
  std::string name;  // glTF node name ("node<i>" when unnamed)
  int parent = -1;   // index into RiggedModel::nodes
  Eigen::Affine3d local = Eigen::Affine3d::Identity();  // TRS or matrix, parent frame
  bool is_joint = false;                                // a joint of some skin
};

struct RiggedInfluence {
  int node = -1;  // into RiggedModel::nodes
  double weight = 0;
  Eigen::Vector3d rest_local = Eigen::Vector3d::Zero();  // the vertex in the node's rest frame
};

struct RiggedTexture {
  int width = 0, height = 0;
  std::vector<std::array<uint8_t, 3>> rgb;  // row-major, sRGB
};

struct RiggedModel {
  std::string file;
  std::vector<RiggedNode> nodes;  // parents before children
  std::vector<Eigen::Vector3d> positions;  // bind pose, scene frame, the file's units
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<std::array<RiggedInfluence, 4>> influences;  // unused slots: node -1, weight 0
  // Colour: per vertex the material's base colour factor (linear RGB) and, when the
  // material has a base-colour texture, its index into `textures` and the vertex's UV.
  std::vector<Eigen::Vector3d> base_color;
  std::vector<int> texture;  // -1 none
  std::vector<Eigen::Vector2d> uv;
  std::vector<RiggedTexture> textures;

  int node_index(const std::string& name) const;  // -1 when absent
  // Every node's world matrix from the given local matrices (parents first).
  std::vector<Eigen::Affine3d> world_matrices(const std::vector<Eigen::Affine3d>& local) const;
};

RiggedModel read_rigged_model(const std::filesystem::path& glb);

}  // namespace skelseg
