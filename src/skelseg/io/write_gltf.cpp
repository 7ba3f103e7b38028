#include "skelseg/io/write_gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>
#include <streambuf>

#include "skelseg/core/error.h"
#include "skelseg/io/check_rig_for_export.h"
#include "skelseg/io/split_rig_by_uv.h"
#include "skelseg/io/write_file_atomically.h"

namespace skelseg {
namespace {

// Appends raw arrays to one buffer, each in its own 4-byte-aligned buffer view. The
// buffer is reserved up front: the pointers add_view hands out must stay valid while
// later views are added.
class BufferBuilder {
 public:
  BufferBuilder(tinygltf::Model& model, size_t capacity) : model_(model) {
    model_.buffers.emplace_back();
    model_.buffers[0].data.reserve(capacity);
  }
  // Reserves `bytes` in a new view and returns (view index, where to write).
  std::pair<int, unsigned char*> add_view(size_t bytes, int target, int stride = 0) {
    std::vector<unsigned char>& data = model_.buffers[0].data;
    const size_t offset = (data.size() + 3) & ~size_t(3);
    const size_t end = offset + ((bytes + 3) & ~size_t(3));
    if (end > data.capacity()) throw InternalError("glTF buffer larger than reserved");
    data.resize(end, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = bytes;
    view.target = target;
    view.byteStride = size_t(stride);
    model_.bufferViews.push_back(view);
    return {static_cast<int>(model_.bufferViews.size() - 1), data.data() + offset};
  }
  int add_accessor(int view, int component_type, int type, size_t count, bool normalized = false) {
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.byteOffset = 0;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    accessor.normalized = normalized;
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size() - 1);
  }

 private:
  tinygltf::Model& model_;
};

// glTF vertex colours are linear; the fused colours are sRGB-encoded bytes.
std::array<float, 256> srgb_to_linear_table() {
  std::array<float, 256> table{};
  for (int i = 0; i < 256; ++i) {
    const double c = i / 255.0;
    table[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
  }
  return table;
}

// An ostream target that appends to a pre-reserved string: an ostringstream would
// grow by doubling and copy the megabytes of the BIN chunk several times.
class StringSink : public std::streambuf {
 public:
  explicit StringSink(std::string& out) : out_(out) {}

 protected:
  int_type overflow(int_type c) override {
    if (c != traits_type::eof()) out_.push_back(static_cast<char>(c));
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_.append(s, static_cast<size_t>(n));
    return n;
  }

 private:
  std::string& out_;
};

template <class T>
void put(unsigned char*& out, T value) {
  std::memcpy(out, &value, sizeof value);
  out += sizeof value;
}

}  // namespace

std::string glb_bytes(const Rig& textured_or_not, const std::string& source, const std::string& name_override) {
  const std::string& name = name_override.empty() ? textured_or_not.name : name_override;
  check_rig_for_export(textured_or_not, source);
  const bool textured = !textured_or_not.texture.empty();
  SplitRig split;
  if (textured) split = split_rig_by_uv(textured_or_not);
  const Rig& rig = textured ? split.rig : textured_or_not;
  const Mesh& mesh = rig.mesh;
  const size_t n = mesh.vertex_count();
  const size_t joints = rig.joints.size();
  const std::string& png = textured_or_not.texture.png;

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("skelseg ") + SKELSEG_VERSION;
  // Positions, normals, colours, joints (at most 8 bytes), weights, indices (at most 4
  // bytes each), matrices; each view padded by at most 3 bytes.
  BufferBuilder buffer(model, n * (12 + 12 + 12 + 8 + 8 + 4) + mesh.triangles.size() * 12 +
                                  joints * 64 + png.size() + 9 * 3);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;

  // Quantised (KHR_mesh_quantization; issue 24 item 3) when every coordinate lies within
  // 1 m of the model origin, as a toy's do: positions and normals as normalised int16 (a
  // step of 1/32767 m = 31 um; normals to 3e-5), each padded to 8 bytes as vertex
  // attributes must be 4-byte aligned. No dequantising transform is needed, which matters:
  // a skinned mesh's node transform is ignored by glTF readers. Otherwise float32.
  bool quantised = true;
  for (const Eigen::Vector3f& p : mesh.positions) quantised = quantised && p.cwiseAbs().maxCoeff() <= 1.0f;
  auto to_short = [](float x) { return static_cast<int16_t>(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f)); };
  {  // POSITION, with the min/max glTF requires (of the values as stored: the integers when
     // quantised, as the Khronos validator checks them).
    auto [view, out] = buffer.add_view(n * (quantised ? 8 : 12), TINYGLTF_TARGET_ARRAY_BUFFER, quantised ? 8 : 0);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    Eigen::Vector3d hi = -lo;
    for (const Eigen::Vector3f& p : mesh.positions) {
      Eigen::Vector3d decoded;
      for (int a = 0; a < 3; ++a) {
        if (quantised) {
          const int16_t q = to_short(p[a]);
          put(out, q);
          decoded[a] = q;
        } else {
          put(out, p[a]);
          decoded[a] = p[a];
        }
      }
      if (quantised) put(out, int16_t(0));
      lo = lo.cwiseMin(decoded);
      hi = hi.cwiseMax(decoded);
    }
    int accessor = buffer.add_accessor(view, quantised ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT,
                                       TINYGLTF_TYPE_VEC3, n, quantised);
    model.accessors[accessor].minValues = {lo.x(), lo.y(), lo.z()};
    model.accessors[accessor].maxValues = {hi.x(), hi.y(), hi.z()};
    primitive.attributes["POSITION"] = accessor;
  }
  {  // NORMAL: unit (the validator checks the decoded length).
    auto [view, out] = buffer.add_view(n * (quantised ? 8 : 12), TINYGLTF_TARGET_ARRAY_BUFFER, quantised ? 8 : 0);
    for (const Eigen::Vector3f& normal : mesh.normals) {
      const Eigen::Vector3f u = normal.normalized();
      for (int a = 0; a < 3; ++a) {
        if (quantised) {
          put(out, to_short(u[a]));
        } else {
          put(out, u[a]);
        }
      }
      if (quantised) put(out, int16_t(0));
    }
    primitive.attributes["NORMAL"] = buffer.add_accessor(
        view, quantised ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n, quantised);
  }
  if (quantised) {
    model.extensionsUsed.push_back("KHR_mesh_quantization");
    model.extensionsRequired.push_back("KHR_mesh_quantization");
  }
  if (textured) {  // TEXCOORD_0 as normalised uint16 (KHR_mesh_quantization), 4 bytes.
    auto [view, out] = buffer.add_view(n * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    for (const auto& q : split.uv) {
      put(out, q[0]);
      put(out, q[1]);
    }
    primitive.attributes["TEXCOORD_0"] =
        buffer.add_accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC2, n, true);
    if (std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_mesh_quantization") ==
        model.extensionsUsed.end()) {
      model.extensionsUsed.push_back("KHR_mesh_quantization");
      model.extensionsRequired.push_back("KHR_mesh_quantization");
    }
  }
  // COLOR_0, linear, as normalised uint16 (core glTF allows it), padded to 8 bytes. Not
  // with a texture: glTF makes COLOR_0 a multiplier of the base colour (specification
  // 3.9.2; three.js and Blender's importer apply it), so the fused colour would darken
  // the photos' (the FBX keeps its colour layer, which importers do not multiply).
  if (!textured) {
    static const std::array<float, 256> linear = srgb_to_linear_table();
    auto [view, out] = buffer.add_view(n * 8, TINYGLTF_TARGET_ARRAY_BUFFER, 8);
    for (const auto& rgb : mesh.colors) {
      for (int a = 0; a < 3; ++a) put(out, static_cast<uint16_t>(std::lround(linear[rgb[a]] * 65535.0f)));
      put(out, uint16_t(0));
    }
    primitive.attributes["COLOR_0"] =
        buffer.add_accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC3, n, true);
  }
  {  // JOINTS_0 and WEIGHTS_0. Weights as normalised uint16 (core glTF allows it; 8 bytes a
     // vertex, not float's 16: a fifth of a textured toy's vertex data), each vertex's four
     // summing to exactly 65535 (the rounding's remainder goes to the largest slot), so they
     // sum to 1 as the validator and the skinning want; a slot whose weight is 0 names joint 0.
    const bool bytes = joints < 256;
    auto [joint_view, joint_out] =
        buffer.add_view(n * 4 * (bytes ? 1 : 2), TINYGLTF_TARGET_ARRAY_BUFFER);
    auto [weight_view, weight_out] = buffer.add_view(n * 8, TINYGLTF_TARGET_ARRAY_BUFFER);
    for (size_t v = 0; v < n; ++v) {
      const auto& w = rig.skin.weights[v];
      const double sum = (double(w[0]) + w[1]) + (double(w[2]) + w[3]);
      std::array<int32_t, 4> q{};
      int largest = 0, total = 0;
      for (int k = 0; k < 4; ++k) {
        q[k] = int32_t(std::lround(double(w[k]) / sum * 65535.0));
        total += q[k];
        largest = w[k] > w[largest] ? k : largest;
      }
      q[largest] += 65535 - total;
      for (int k = 0; k < 4; ++k) {
        const uint16_t joint = q[k] > 0 ? rig.skin.joints[v][k] : 0;
        if (bytes) {
          put(joint_out, static_cast<uint8_t>(joint));
        } else {
          put(joint_out, joint);
        }
        put(weight_out, static_cast<uint16_t>(q[k]));
      }
    }
    primitive.attributes["JOINTS_0"] =
        buffer.add_accessor(joint_view,
                            bytes ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                                  : TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                            TINYGLTF_TYPE_VEC4, n);
    primitive.attributes["WEIGHTS_0"] =
        buffer.add_accessor(weight_view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, n, true);
  }
  {  // Indices.
    const bool shorts = n <= 65536;
    const size_t count = mesh.triangles.size() * 3;
    auto [view, out] =
        buffer.add_view(count * (shorts ? 2 : 4), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    for (const auto& triangle : mesh.triangles) {
      for (int32_t v : triangle) {
        if (shorts) {
          put(out, static_cast<uint16_t>(v));
        } else {
          put(out, static_cast<uint32_t>(v));
        }
      }
    }
    primitive.indices = buffer.add_accessor(
        view, shorts ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
        TINYGLTF_TYPE_SCALAR, count);
  }

  tinygltf::Material material;
  material.name = "scan";
  material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  // The default glTF material is fully metallic; a plush toy is not.
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  if (textured) {  // The atlas as a PNG inside the BIN chunk.
    auto [view, out] = buffer.add_view(png.size(), 0);
    std::memcpy(out, png.data(), png.size());
    tinygltf::Image image;
    image.bufferView = view;
    image.mimeType = "image/png";
    model.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = 0;
    texture.sampler = 0;
    model.textures.push_back(texture);
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
  }
  model.materials.push_back(material);
  primitive.material = 0;

  tinygltf::Mesh gltf_mesh;
  gltf_mesh.name = name;
  gltf_mesh.primitives.push_back(primitive);
  model.meshes.push_back(gltf_mesh);

  // Nodes: the mesh node first, then one per joint (node 1 + j).
  tinygltf::Node mesh_node;
  mesh_node.name = name.empty() ? "mesh" : name;
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model.nodes.push_back(mesh_node);
  int root = -1;
  for (size_t j = 0; j < joints; ++j) {
    const RigJoint& joint = rig.joints[j];
    tinygltf::Node node;
    node.name = joint.name;
    const Eigen::Vector3d local =
        joint.parent < 0 ? joint.position : joint.position - rig.joints[joint.parent].position;
    // Written as float32 values, so a reader's float sum along the chain stays close to
    // the inverse bind matrices below.
    node.translation = {static_cast<float>(local.x()), static_cast<float>(local.y()),
                        static_cast<float>(local.z())};
    model.nodes.push_back(node);
    if (joint.parent < 0) {
      root = static_cast<int>(j);
    } else {
      model.nodes[1 + joint.parent].children.push_back(static_cast<int>(1 + j));
    }
  }

  tinygltf::Skin skin;
  skin.name = "skeleton";
  skin.skeleton = 1 + root;
  {
    auto [view, out] = buffer.add_view(joints * 64, 0);
    for (size_t j = 0; j < joints; ++j) {
      skin.joints.push_back(static_cast<int>(1 + j));
      const Eigen::Vector3d& p = rig.joints[j].position;
      // Column-major translation(-p).
      const float matrix[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, static_cast<float>(-p.x()),
                                static_cast<float>(-p.y()), static_cast<float>(-p.z()), 1};
      for (float m : matrix) put(out, m);
    }
    skin.inverseBindMatrices =
        buffer.add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, joints);
  }
  model.skins.push_back(skin);

  tinygltf::Scene scene;
  scene.name = name;
  scene.nodes = {0, 1 + root};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::string bytes;
  bytes.reserve(model.buffers[0].data.size() + 64 * 1024 + 256 * joints);
  StringSink sink(bytes);
  std::ostream stream(&sink);
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, stream, false, true) || !stream) {
    throw InternalError("cannot encode " + source + " as glTF");
  }
  return bytes;
}

void write_gltf(const Rig& rig, const std::string& path) {
  write_file_atomically(path, glb_bytes(rig, path));
}

}  // namespace skelseg
