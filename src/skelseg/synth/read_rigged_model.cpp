#include "skelseg/synth/read_rigged_model.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <functional>
#include <opencv2/core.hpp>

#include "skelseg/core/error.h"
#include "skelseg/io/decode_jpeg.h"
#include "skelseg/io/decode_png.h"
#include "skelseg/io/read_gltf_accessor.h"

namespace skelseg {

namespace {

// Keeps an image's encoded bytes; we decode them with our own codec afterwards.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

Eigen::Affine3d node_local(const tinygltf::Node& n, const std::string& file, const std::string& field) {
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) throw InputError(file, field + "/matrix", "expected 16 numbers");
    Eigen::Matrix4d a;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) a(r, c) = n.matrix[size_t(4 * c + r)];  // column-major
    m.matrix() = a;
    return m;
  }
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) throw InputError(file, field + "/translation", "expected 3 numbers");
    m.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) throw InputError(file, field + "/rotation", "expected 4 numbers");
    Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (!(q.norm() > 0.5)) throw InputError(file, field + "/rotation", "not a unit quaternion");
    m.rotate(q.normalized());
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) throw InputError(file, field + "/scale", "expected 3 numbers");
    m.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  }
  return m;
}

RiggedTexture decode_texture(const tinygltf::Image& image, const std::string& file, const std::string& field) {
  const std::string bytes(image.image.begin(), image.image.end());
  cv::Mat m;
  if (image.mimeType == "image/png") m = decode_png(bytes, file, field);
  else if (image.mimeType == "image/jpeg") m = decode_jpeg(bytes, file, field);
  else throw InputError(file, field + "/mimeType", "expected image/png or image/jpeg, got \"" + image.mimeType + "\"");
  if (m.depth() != CV_8U) throw InputError(file, field, "expected an 8-bit image");
  RiggedTexture t;
  t.width = m.cols;
  t.height = m.rows;
  t.rgb.resize(size_t(m.cols) * size_t(m.rows));
  const int ch = m.channels();
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const uint8_t* p = m.ptr<uint8_t>(y) + x * ch;
      auto& out = t.rgb[size_t(y) * size_t(m.cols) + size_t(x)];
      if (ch == 1) out = {p[0], p[0], p[0]};
      else out = {p[2], p[1], p[0]};  // B,G,R(,A) -> R,G,B
    }
  return t;
}

}  // namespace

int RiggedModel::node_index(const std::string& name) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return int(i);
  return -1;
}

std::vector<Eigen::Affine3d> RiggedModel::world_matrices(const std::vector<Eigen::Affine3d>& local) const {
  std::vector<Eigen::Affine3d> world(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i)
    world[i] = nodes[i].parent < 0 ? local[i] : world[size_t(nodes[i].parent)] * local[i];
  return world;
}

RiggedModel read_rigged_model(const std::filesystem::path& glb) {
  const std::string file = glb.string();
  tinygltf::Model gltf;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, nullptr);
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&gltf, &err, &warn, file))
    throw InputError(file, "", "not a readable .glb: " + (err.empty() ? warn : err));
  if (gltf.scenes.empty()) throw InputError(file, "/scenes", "no scene");
  const int scene = gltf.defaultScene >= 0 ? gltf.defaultScene : 0;
  if (size_t(scene) >= gltf.scenes.size()) throw InputError(file, "/scene", "no such scene");

  // The scene's nodes, parents first (breadth-first from the scene's roots).
  RiggedModel model;
  model.file = file;
  std::vector<int> ours(gltf.nodes.size(), -1);
  std::vector<int> order;
  for (int root : gltf.scenes[size_t(scene)].nodes) {
    if (root < 0 || size_t(root) >= gltf.nodes.size())
      throw InputError(file, "/scenes/" + std::to_string(scene) + "/nodes", "no such node");
    if (ours[size_t(root)] >= 0) throw InputError(file, "/scenes/" + std::to_string(scene) + "/nodes", "a node listed twice");
    ours[size_t(root)] = int(order.size());
    order.push_back(root);
    model.nodes.push_back({});
  }
  for (size_t k = 0; k < order.size(); ++k) {
    const int g = order[k];
    const std::string field = "/nodes/" + std::to_string(g);
    RiggedNode& n = model.nodes[k];
    n.name = gltf.nodes[size_t(g)].name.empty() ? "node" + std::to_string(g) : gltf.nodes[size_t(g)].name;
    n.local = node_local(gltf.nodes[size_t(g)], file, field);
    for (int c : gltf.nodes[size_t(g)].children) {
      if (c < 0 || size_t(c) >= gltf.nodes.size() || ours[size_t(c)] >= 0)
        throw InputError(file, field + "/children", "not a tree of valid node indices");
      ours[size_t(c)] = int(order.size());
      order.push_back(c);
      RiggedNode child;
      child.parent = int(k);
      model.nodes.push_back(child);
    }
  }
  for (size_t s = 0; s < gltf.skins.size(); ++s)
    for (size_t j = 0; j < gltf.skins[s].joints.size(); ++j) {
      const int g = gltf.skins[s].joints[j];
      if (g < 0 || size_t(g) >= gltf.nodes.size())
        throw InputError(file, "/skins/" + std::to_string(s) + "/joints/" + std::to_string(j), "no such node");
      if (ours[size_t(g)] >= 0) model.nodes[size_t(ours[size_t(g)])].is_joint = true;
    }
  std::vector<Eigen::Affine3d> local;
  for (const auto& n : model.nodes) local.push_back(n.local);
  const std::vector<Eigen::Affine3d> world = model.world_matrices(local);

  model.textures.resize(gltf.images.size());
  std::vector<bool> texture_decoded(gltf.images.size(), false);

  for (size_t k = 0; k < order.size(); ++k) {
    const tinygltf::Node& gnode = gltf.nodes[size_t(order[k])];
    if (gnode.mesh < 0) continue;
    const std::string node_field = "/nodes/" + std::to_string(order[k]);
    if (size_t(gnode.mesh) >= gltf.meshes.size()) throw InputError(file, node_field + "/mesh", "no such mesh");
    const bool skinned = gnode.skin >= 0;
    const tinygltf::Skin* skin = nullptr;
    std::vector<Eigen::Matrix4d> inverse_bind;
    int rigid_joint = -1;
    if (skinned) {
      if (size_t(gnode.skin) >= gltf.skins.size()) throw InputError(file, node_field + "/skin", "no such skin");
      skin = &gltf.skins[size_t(gnode.skin)];
      const std::string skin_field = "/skins/" + std::to_string(gnode.skin);
      inverse_bind.assign(skin->joints.size(), Eigen::Matrix4d::Identity());
      if (skin->inverseBindMatrices >= 0) {
        const std::vector<double> m =
            read_gltf_accessor(gltf, skin->inverseBindMatrices, 16, file, skin_field + "/inverseBindMatrices");
        if (m.size() != 16 * skin->joints.size())
          throw InputError(file, skin_field + "/inverseBindMatrices", "expected one matrix per joint");
        for (size_t j = 0; j < skin->joints.size(); ++j)
          for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) inverse_bind[j](r, c) = m[16 * j + size_t(4 * c + r)];
      }
      for (int joint : skin->joints)
        if (ours[size_t(joint)] < 0) throw InputError(file, skin_field + "/joints", "a joint outside the scene");
    } else {
      for (int at = int(k); at >= 0; at = model.nodes[size_t(at)].parent)
        if (model.nodes[size_t(at)].is_joint) {
          rigid_joint = at;
          break;
        }
      if (rigid_joint < 0)
        throw InputError(file, node_field, "a mesh without a skin and under no joint: nothing would move it");
    }
    const tinygltf::Mesh& mesh = gltf.meshes[size_t(gnode.mesh)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string pf = "/meshes/" + std::to_string(gnode.mesh) + "/primitives/" + std::to_string(p);
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
        throw InputError(file, pf + "/mode", "only triangles (mode 4) are supported");
      auto attribute = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
      };
      if (attribute("POSITION") < 0) throw InputError(file, pf + "/attributes/POSITION", "missing");
      const std::vector<double> pos = read_gltf_accessor(gltf, attribute("POSITION"), 3, file, pf + "/attributes/POSITION");
      const size_t n = pos.size() / 3;
      auto per_vertex = [&](const char* name, int components) {
        const std::string f = pf + "/attributes/" + name;
        std::vector<double> v = read_gltf_accessor(gltf, attribute(name), components, file, f);
        if (v.size() != n * size_t(components))
          throw InputError(file, f, "expected " + std::to_string(n) + " elements, as POSITION has");
        return v;
      };
      std::vector<double> joints, weights;
      if (skinned) {
        if (attribute("JOINTS_0") < 0 || attribute("WEIGHTS_0") < 0)
          throw InputError(file, pf + "/attributes", "a skinned mesh without JOINTS_0 and WEIGHTS_0");
        joints = per_vertex("JOINTS_0", 4);
        weights = per_vertex("WEIGHTS_0", 4);
      }
      // Material: base colour factor and texture.
      Eigen::Vector3d factor(0.8, 0.8, 0.8);
      int texture = -1;
      std::vector<double> uv;
      if (prim.material >= 0) {
        if (size_t(prim.material) >= gltf.materials.size()) throw InputError(file, pf + "/material", "no such material");
        const auto& pbr = gltf.materials[size_t(prim.material)].pbrMetallicRoughness;
        if (pbr.baseColorFactor.size() >= 3) factor = Eigen::Vector3d(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]);
        if (pbr.baseColorTexture.index >= 0) {
          const std::string mf = "/materials/" + std::to_string(prim.material) + "/pbrMetallicRoughness/baseColorTexture";
          if (size_t(pbr.baseColorTexture.index) >= gltf.textures.size()) throw InputError(file, mf, "no such texture");
          const int source = gltf.textures[size_t(pbr.baseColorTexture.index)].source;
          if (source < 0 || size_t(source) >= gltf.images.size()) throw InputError(file, mf, "a texture without an image");
          const std::string set = "TEXCOORD_" + std::to_string(pbr.baseColorTexture.texCoord);
          if (attribute(set.c_str()) < 0) throw InputError(file, pf + "/attributes/" + set, "missing, the base colour texture needs it");
          uv = per_vertex(set.c_str(), 2);
          if (!texture_decoded[size_t(source)]) {
            model.textures[size_t(source)] = decode_texture(gltf.images[size_t(source)], file, "/images/" + std::to_string(source));
            texture_decoded[size_t(source)] = true;
          }
          texture = source;
        }
      }
      const size_t base = model.positions.size();
      for (size_t v = 0; v < n; ++v) {
        const Eigen::Vector3d x(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
        std::array<RiggedInfluence, 4> inf{};
        Eigen::Vector3d rest = Eigen::Vector3d::Zero();
        if (skinned) {
          double sum = 0;
          for (int s = 0; s < 4; ++s) sum += weights[4 * v + size_t(s)];
          if (!(sum > 1e-6)) throw InputError(file, pf + "/attributes/WEIGHTS_0", "vertex " + std::to_string(v) + " has no weight");
          for (int s = 0; s < 4; ++s) {
            const double w = weights[4 * v + size_t(s)] / sum;
            if (w <= 0) continue;
            const double j = joints[4 * v + size_t(s)];
            if (!(j >= 0 && j < double(skin->joints.size())))
              throw InputError(file, pf + "/attributes/JOINTS_0", "vertex " + std::to_string(v) + ": joint out of range");
            const int node = ours[size_t(skin->joints[size_t(j)])];
            const Eigen::Vector4d in_joint = inverse_bind[size_t(j)] * x.homogeneous();
            inf[size_t(s)] = {node, w, in_joint.head<3>()};
            rest += w * (world[size_t(node)] * in_joint.head<3>());
          }
        } else {
          rest = world[k] * x;
          inf[0] = {rigid_joint, 1.0, world[size_t(rigid_joint)].inverse() * rest};
        }
        // Slots sorted by weight; empty ones last.
        std::sort(inf.begin(), inf.end(), [](const RiggedInfluence& a, const RiggedInfluence& b) { return a.weight > b.weight; });
        for (auto& i : inf)
          if (i.weight <= 0) i = RiggedInfluence{};
        model.positions.push_back(rest);
        model.influences.push_back(inf);
        model.base_color.push_back(factor);
        model.texture.push_back(texture);
        model.uv.push_back(texture >= 0 ? Eigen::Vector2d(uv[2 * v], uv[2 * v + 1]) : Eigen::Vector2d::Zero());
      }
      std::vector<double> indices;
      if (prim.indices >= 0) {
        indices = read_gltf_accessor(gltf, prim.indices, 1, file, pf + "/indices");
      } else {
        for (size_t v = 0; v < n; ++v) indices.push_back(double(v));
      }
      if (indices.size() % 3 != 0) throw InputError(file, pf + "/indices", "not a multiple of 3");
      for (size_t t = 0; t < indices.size(); t += 3) {
        std::array<int32_t, 3> tri{};
        for (int c = 0; c < 3; ++c) {
          const double i = indices[t + size_t(c)];
          if (!(i >= 0 && i < double(n))) throw InputError(file, pf + "/indices", "vertex index out of range");
          tri[size_t(c)] = int32_t(base + size_t(i));
        }
        model.triangles.push_back(tri);
      }
    }
  }
  if (model.triangles.empty()) throw InputError(file, "/meshes", "the scene holds no triangles");
  return model;
}

}  // namespace skelseg
