#include "skelseg/regress/read_glb_rig.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/io/read_gltf_accessor.h"

namespace skelseg {

namespace {

uint8_t linear_to_srgb_byte(double linear) {
  linear = std::min(1.0, std::max(0.0, linear));
  const double c = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(255 * c));
}

}  // namespace

Rig read_glb_rig(const std::filesystem::path& path) {
  const std::string file = path.string();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&model, &err, &warn, file))
    throw InputError(file, "", "not a readable .glb: " + (err.empty() ? warn : err));
  if (model.meshes.size() != 1 || model.meshes[0].primitives.size() != 1)
    throw InputError(file, "/meshes", "expected one mesh with one primitive");
  if (model.skins.size() != 1) throw InputError(file, "/skins", "expected one skin");
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  const std::string attributes = "/meshes/0/primitives/0/attributes/";
  auto attribute = [&](const char* name) {
    auto it = primitive.attributes.find(name);
    if (it == primitive.attributes.end()) throw InputError(file, attributes + name, "missing");
    return it->second;
  };

  Rig rig;
  rig.name = model.nodes.empty() ? "" : model.nodes[0].name;
  const std::vector<double> positions = read_gltf_accessor(model, attribute("POSITION"), 3, file, attributes + "POSITION");
  const size_t n = positions.size() / 3;
  auto per_vertex = [&](const char* name, int components) {
    std::vector<double> v = read_gltf_accessor(model, attribute(name), components, file, attributes + name);
    if (v.size() != n * size_t(components))
      throw InputError(file, attributes + name, "expected " + std::to_string(n) + " elements, as POSITION has");
    return v;
  };
  const std::vector<double> normals = per_vertex("NORMAL", 3);
  const std::vector<double> joints = per_vertex("JOINTS_0", 4);
  const std::vector<double> weights = per_vertex("WEIGHTS_0", 4);
  std::vector<double> colors;
  if (primitive.attributes.count("COLOR_0")) colors = per_vertex("COLOR_0", 3);

  Mesh& mesh = rig.mesh;
  mesh.positions.resize(n);
  mesh.normals.resize(n);
  mesh.colors.assign(n, {200, 200, 200});
  rig.skin.joints.resize(n);
  rig.skin.weights.resize(n);
  for (size_t v = 0; v < n; ++v) {
    for (int a = 0; a < 3; ++a) {
      mesh.positions[v][a] = float(positions[3 * v + size_t(a)]);
      mesh.normals[v][a] = float(normals[3 * v + size_t(a)]);
      if (!colors.empty()) mesh.colors[v][size_t(a)] = linear_to_srgb_byte(colors[3 * v + size_t(a)]);
    }
    for (int k = 0; k < kMaxSkinInfluences; ++k) {
      rig.skin.joints[v][size_t(k)] = uint16_t(joints[4 * v + size_t(k)]);
      rig.skin.weights[v][size_t(k)] = float(weights[4 * v + size_t(k)]);
    }
  }
  const std::vector<double> indices = read_gltf_accessor(model, primitive.indices, 1, file, "/meshes/0/primitives/0/indices");
  if (indices.size() % 3 != 0) throw InputError(file, "/meshes/0/primitives/0/indices", "not a multiple of 3");
  mesh.triangles.resize(indices.size() / 3);
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const double i = indices[3 * t + size_t(c)];
      if (i >= double(n)) throw InputError(file, "/meshes/0/primitives/0/indices", "vertex index out of range");
      mesh.triangles[t][size_t(c)] = int32_t(i);
    }

  // Joints: the skin's nodes, placed by the chain of translations from the scene root.
  std::vector<int> node_parent(model.nodes.size(), -1);
  for (size_t i = 0; i < model.nodes.size(); ++i)
    for (int c : model.nodes[i].children) {
      if (c < 0 || size_t(c) >= model.nodes.size() || node_parent[size_t(c)] >= 0)
        throw InputError(file, "/nodes/" + std::to_string(i) + "/children", "not a tree of valid node indices");
      node_parent[size_t(c)] = int(i);
    }
  const tinygltf::Skin& skin = model.skins[0];
  std::vector<int> joint_of_node(model.nodes.size(), -1);
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const int node = skin.joints[j];
    if (node < 0 || size_t(node) >= model.nodes.size())
      throw InputError(file, "/skins/0/joints/" + std::to_string(j), "no such node");
    joint_of_node[size_t(node)] = int(j);
  }
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const int node = skin.joints[j];
    RigJoint joint;
    joint.name = model.nodes[size_t(node)].name;
    size_t depth = 0;
    for (int at = node; at >= 0; at = node_parent[size_t(at)]) {
      if (++depth > model.nodes.size()) throw InputError(file, "/nodes", "the node hierarchy has a cycle");
      const tinygltf::Node& nd = model.nodes[size_t(at)];
      if (!nd.matrix.empty() || !nd.rotation.empty() || !nd.scale.empty())
        throw InputError(file, "/nodes/" + std::to_string(at), "joint nodes must hold only a translation");
      if (nd.translation.size() == 3) joint.position += Eigen::Vector3d(nd.translation.data());
      if (at != node && joint.parent < 0 && joint_of_node[size_t(at)] >= 0) joint.parent = joint_of_node[size_t(at)];
    }
    rig.joints.push_back(joint);
  }
  return rig;
}

}  // namespace skelseg
