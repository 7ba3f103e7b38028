// write_gltf against truth: tinygltf reads back the same mesh, skin and skeleton; the
// Khronos validator finds nothing to report; Blender imports it, upright at true size,
// with the weights in the vertex groups and a bone that moves what it should.
#include "skelseg/io/write_gltf.h"
#include "skelseg/io/read_gltf_accessor.h"

#include <gtest/gtest.h>

#include <map>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include <nlohmann/json.hpp>

#include "skelseg/core/error.h"
#include "support/export_test_rig.h"
#include "support/testing.h"

namespace skelseg {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// Decoded accessors, by model and accessor (component() below); a model loaded later may
// take a freed one's address, so each load starts afresh.
std::map<std::pair<const tinygltf::Model*, int>, std::pair<int, std::vector<double>>>& decoded_accessors() {
  static std::map<std::pair<const tinygltf::Model*, int>, std::pair<int, std::vector<double>>> decoded;
  return decoded;
}

tinygltf::Model load_glb(const fs::path& path) {
  decoded_accessors().clear();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err;
  EXPECT_EQ(warn, "");
  return model;
}

// Element `i`, component `c` of an accessor, as a reader decodes it (the project's
// read_gltf_accessor: strides, normalised integers), each accessor decoded once.
double component(const tinygltf::Model& model, int accessor_index, size_t i, int c) {
  auto& entry = decoded_accessors()[{&model, accessor_index}];
  if (entry.second.empty()) {
    entry.first = tinygltf::GetNumComponentsInType(uint32_t(model.accessors[size_t(accessor_index)].type));
    entry.second = read_gltf_accessor(model, accessor_index, entry.first, "test.glb", "accessor");
  }
  return entry.second[i * size_t(entry.first) + size_t(c)];
}

uint8_t linear_to_srgb_byte(double linear) {
  const double c = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(255 * c));
}

// The rig a tinygltf load gives back must be the rig written.
void expect_same_rig(const Rig& rig, const tinygltf::Model& model) {
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  ASSERT_EQ(model.skins.size(), 1u);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  const size_t n = rig.mesh.vertex_count();
  const size_t joints = rig.joints.size();
  for (const char* attribute : {"POSITION", "NORMAL", "COLOR_0", "JOINTS_0", "WEIGHTS_0"}) {
    ASSERT_TRUE(primitive.attributes.count(attribute)) << attribute;
    EXPECT_EQ(model.accessors[primitive.attributes.at(attribute)].count, n) << attribute;
  }
  const int position = primitive.attributes.at("POSITION");
  const int normal = primitive.attributes.at("NORMAL");
  const int color = primitive.attributes.at("COLOR_0");
  const int joint = primitive.attributes.at("JOINTS_0");
  const int weight = primitive.attributes.at("WEIGHTS_0");
  EXPECT_EQ(model.accessors[joint].componentType, joints < 256
                                                      ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                                                      : TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  EXPECT_EQ(model.accessors[weight].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  EXPECT_TRUE(model.accessors[weight].normalized);

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (size_t v = 0; v < n; ++v) {
    const Eigen::Vector3f& p = rig.mesh.positions[v];
    const Eigen::Vector3f u = rig.mesh.normals[v].normalized();
    for (int a = 0; a < 3; ++a) {
      // Quantised (normalised int16 metres, KHR_mesh_quantization): within half a step.
      ASSERT_NEAR(component(model, position, v, a), p[a], 0.5 / 32767 + 1e-7) << "vertex " << v;
      ASSERT_NEAR(component(model, normal, v, a), u[a], 0.5 / 32767 + 1e-6) << "vertex " << v;
      ASSERT_EQ(linear_to_srgb_byte(component(model, color, v, a)), rig.mesh.colors[v][a])
          << "vertex " << v;
    }
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const double w = component(model, weight, v, k);
      // Rounded to 1/65535 and the rounding's remainder (at most 2 steps) on the largest.
      ASSERT_NEAR(w, rig.skin.weights[v][k], 2.5 / 65535) << "vertex " << v;
      // Zero-weight slots name joint 0; others the rig's joint.
      ASSERT_EQ(component(model, joint, v, k), w > 0 ? rig.skin.joints[v][k] : 0) << v;
      sum += w;
    }
    // Stored as uint16 summing to exactly 65535: 1 up to the decoding's rounding.
    ASSERT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
  // The bounds are the stored values': the int16s (the validator checks them so).
  EXPECT_EQ(model.accessors[position].componentType, TINYGLTF_COMPONENT_TYPE_SHORT);
  EXPECT_TRUE(model.accessors[position].normalized);
  EXPECT_EQ(model.extensionsRequired, std::vector<std::string>{"KHR_mesh_quantization"});
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(model.accessors[position].minValues[a], std::lround(lo[a] * 32767));
    EXPECT_EQ(model.accessors[position].maxValues[a], std::lround(hi[a] * 32767));
  }
  const int indices = primitive.indices;
  ASSERT_EQ(model.accessors[indices].count, 3 * rig.mesh.triangles.size());
  EXPECT_EQ(model.accessors[indices].componentType,
            n <= 65536 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                       : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  for (size_t t = 0; t < rig.mesh.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(component(model, indices, 3 * t + c, 0), rig.mesh.triangles[t][c]);
    }
  }

  // Skeleton: skin joint j is Rig joint j, named and parented alike, and the node
  // translations add up to the joint positions.
  const tinygltf::Skin& skin = model.skins[0];
  ASSERT_EQ(skin.joints.size(), joints);
  std::vector<int> parent_of(model.nodes.size(), -1);
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    for (int c : model.nodes[i].children) parent_of[c] = static_cast<int>(i);
  }
  for (size_t j = 0; j < joints; ++j) {
    const tinygltf::Node& node = model.nodes[skin.joints[j]];
    EXPECT_EQ(node.name, rig.joints[j].name);
    const int parent = parent_of[skin.joints[j]];
    if (rig.joints[j].parent < 0) {
      EXPECT_EQ(parent, -1);
      EXPECT_EQ(skin.skeleton, skin.joints[j]);
    } else {
      EXPECT_EQ(parent, skin.joints[rig.joints[j].parent]) << rig.joints[j].name;
    }
    Eigen::Vector3d world = Eigen::Vector3d::Zero();
    for (int at = skin.joints[j]; at >= 0; at = parent_of[at]) {
      ASSERT_EQ(model.nodes[at].translation.size(), 3u);
      EXPECT_TRUE(model.nodes[at].rotation.empty() && model.nodes[at].scale.empty());
      world += Eigen::Vector3d(model.nodes[at].translation.data());
    }
    EXPECT_NEAR((world - rig.joints[j].position).norm(), 0, 1e-6) << rig.joints[j].name;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        const double expected = r == c ? 1.0 : (c == 3 && r < 3 ? -rig.joints[j].position[r] : 0.0);
        EXPECT_NEAR(component(model, skin.inverseBindMatrices, j, 4 * c + r), expected, 1e-7);
      }
    }
  }

  // The mesh node: at the scene root, untransformed, with the mesh and skin.
  ASSERT_EQ(model.scenes.size(), 1u);
  int mesh_node = -1;
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    if (model.nodes[i].mesh == 0) mesh_node = static_cast<int>(i);
  }
  ASSERT_GE(mesh_node, 0);
  const tinygltf::Node& node = model.nodes[mesh_node];
  EXPECT_EQ(node.skin, 0);
  EXPECT_EQ(parent_of[mesh_node], -1);
  EXPECT_TRUE(node.translation.empty() && node.rotation.empty() && node.scale.empty() &&
              node.matrix.empty());
  const std::vector<int>& roots = model.scenes[0].nodes;
  EXPECT_NE(std::find(roots.begin(), roots.end(), mesh_node), roots.end());
}

void expect_validator_clean(const fs::path& glb) {
  const std::string missing = testing::gltf_validator_missing();
  if (!missing.empty()) GTEST_SKIP() << "glTF validator not run: " << missing;
  const testing::CommandResult result = testing::run_gltf_validator(glb);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  const auto report = nlohmann::json::parse(result.output);
  EXPECT_EQ(report.at("errors"), 0) << result.output;
  EXPECT_EQ(report.at("warnings"), 0) << result.output;
}

TEST(WriteGltf, TinygltfReadsBackTheSameRig) {
  ScratchDir dir("write_gltf_roundtrip");
  const Rig rig = testing::cylinder_rig();
  write_gltf(rig, (dir / "cylinder.glb").string());
  expect_same_rig(rig, load_glb(dir / "cylinder.glb"));
}

TEST(WriteGltf, ValidatorReportsNothing) {
  ScratchDir dir("write_gltf_validator");
  write_gltf(testing::cylinder_rig(), (dir / "cylinder.glb").string());
  expect_validator_clean(dir / "cylinder.glb");
}

// Four influences with awkward float weights, 300 joints (UNSIGNED_SHORT joints) and
// more than 65536 vertices (UNSIGNED_INT indices): read back and validated.
TEST(WriteGltf, ManyJointsManyVerticesAndFourInfluences) {
  ScratchDir dir("write_gltf_large");
  Rig rig = testing::cylinder_rig(64, 1100);
  ASSERT_GT(rig.mesh.vertex_count(), 65536u);
  rig.joints.clear();
  for (int j = 0; j < 300; ++j) {
    rig.joints.push_back({"joint_" + std::to_string(j), j - 1, Eigen::Vector3d(0, 0.4 * j / 299, 0)});
  }
  std::mt19937 random(5);
  std::uniform_int_distribution<int> pick(0, 299);
  std::uniform_real_distribution<double> share(0.01, 1.0);
  for (size_t v = 0; v < rig.mesh.vertex_count(); ++v) {
    std::array<double, 4> w{share(random), share(random), share(random), share(random)};
    const double sum = w[0] + w[1] + w[2] + w[3];
    std::sort(w.rbegin(), w.rend());
    std::array<int, 4> j{};
    for (int k = 0; k < 4; ++k) {
      do {
        j[k] = pick(random);
      } while (std::find(j.begin(), j.begin() + k, j[k]) != j.begin() + k);
      rig.skin.joints[v][k] = static_cast<uint16_t>(j[k]);
      rig.skin.weights[v][k] = static_cast<float>(w[k] / sum);
    }
  }
  write_gltf(rig, (dir / "large.glb").string());
  expect_same_rig(rig, load_glb(dir / "large.glb"));
  expect_validator_clean(dir / "large.glb");
}

TEST(WriteGltf, BlenderImportsItUprightWithWorkingSkin) {
  const std::string missing = testing::blender_missing();
  if (!missing.empty()) GTEST_SKIP() << "Blender check not run: " << missing;
  ScratchDir dir("write_gltf_blender");
  const Rig rig = testing::cylinder_rig();
  write_gltf(rig, (dir / "cylinder.glb").string());
  const testing::CommandResult result = testing::run_blender_check(dir / "cylinder.glb", rig, "spine");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("blender_check_rig: {"), std::string::npos) << result.output;
}

// A textured rig: one glTF vertex per (vertex, UV) pair, so every triangle corner reads
// back its own position, weights and UV; the PNG is inside the file as the material's
// base colour; COLOR_0 is left out (glTF would multiply it into the texture).
TEST(WriteGltf, TexturedRigCarriesItsUvsAndImage) {
  ScratchDir dir("write_gltf_textured");
  const Rig rig = testing::textured_cylinder_rig();
  write_gltf(rig, (dir / "textured.glb").string());
  const tinygltf::Model model = load_glb(dir / "textured.glb");
  ASSERT_EQ(model.meshes.size(), 1u);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  EXPECT_EQ(primitive.attributes.count("COLOR_0"), 0u);
  ASSERT_EQ(primitive.attributes.count("TEXCOORD_0"), 1u);
  const int position = primitive.attributes.at("POSITION"), uv = primitive.attributes.at("TEXCOORD_0");
  const int weights = primitive.attributes.at("WEIGHTS_0");
  const size_t written = model.accessors[size_t(position)].count;
  // The side's seam (u = 0 and u = 1) and the caps' rims split vertices; nothing else does.
  EXPECT_GT(written, rig.mesh.vertex_count());
  EXPECT_LE(written, rig.mesh.vertex_count() + 17 + 2 * 24 + 2);
  const std::vector<double> index = read_gltf_accessor(model, primitive.indices, 1, "textured.glb", "indices");
  ASSERT_EQ(index.size(), 3 * rig.mesh.triangles.size());
  for (size_t t = 0; t < rig.mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const size_t g = size_t(index[3 * t + size_t(k)]);
      const size_t v = size_t(rig.mesh.triangles[t][size_t(k)]);
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(component(model, position, g, a), rig.mesh.positions[v][a], 4e-5) << "corner " << t << "," << k;
      for (int a = 0; a < 2; ++a)
        ASSERT_NEAR(component(model, uv, g, a), rig.texture.corner_uv[t][size_t(k)][a], 1.0 / 65535) << t << "," << k;
      ASSERT_NEAR(component(model, weights, g, 0), rig.skin.weights[v][0], 2.5 / 65535);
    }
  ASSERT_EQ(model.images.size(), 1u);
  EXPECT_EQ(model.images[0].mimeType, "image/png");
  const tinygltf::BufferView& view = model.bufferViews[size_t(model.images[0].bufferView)];
  const std::string stored(reinterpret_cast<const char*>(model.buffers[0].data.data() + view.byteOffset), view.byteLength);
  EXPECT_EQ(stored, rig.texture.png);
  ASSERT_EQ(model.materials.size(), 1u);
  EXPECT_EQ(model.materials[0].pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(model.textures.at(0).source, 0);
  expect_validator_clean(dir / "textured.glb");
}

TEST(WriteGltf, BlenderImportsTheTextureOnTheMaterial) {
  const std::string missing = testing::blender_missing();
  if (!missing.empty()) GTEST_SKIP() << "Blender check not run: " << missing;
  ScratchDir dir("write_gltf_blender_textured");
  const Rig rig = testing::textured_cylinder_rig();
  write_gltf(rig, (dir / "textured.glb").string());
  const testing::CommandResult result = testing::run_blender_check(dir / "textured.glb", rig, "spine");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("\"texture\": {\"uvs\""), std::string::npos) << result.output;
}

// A web viewer's loader: three.js builds one skinned mesh with its bones, the UVs and the
// texture (untextured: the vertex colours, which it then applies).
TEST(WriteGltf, ThreeJsLoadsTheSkinnedMeshAndItsTexture) {
  const std::string missing = testing::threejs_missing();
  if (!missing.empty()) GTEST_SKIP() << "three.js check not run: " << missing;
  ScratchDir dir("write_gltf_threejs");
  for (const bool textured : {true, false}) {
    const Rig rig = textured ? testing::textured_cylinder_rig() : testing::cylinder_rig();
    const fs::path glb = dir / (textured ? "textured.glb" : "plain.glb");
    write_gltf(rig, glb.string());
    const testing::CommandResult result = testing::run_threejs_load(glb);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const nlohmann::json loaded = nlohmann::json::parse(result.output);
    ASSERT_EQ(loaded.at("meshes").size(), 1u) << result.output;
    const nlohmann::json& mesh = loaded["meshes"][0];
    EXPECT_TRUE(mesh.at("skinned").get<bool>());
    EXPECT_EQ(mesh.at("bones"), rig.joints.size());
    EXPECT_EQ(mesh.at("triangles"), rig.mesh.triangles.size());
    const auto attributes = mesh.at("attributes").get<std::vector<std::string>>();
    const bool has_uv = std::find(attributes.begin(), attributes.end(), "uv") != attributes.end();
    const bool has_color = std::find(attributes.begin(), attributes.end(), "color") != attributes.end();
    EXPECT_EQ(has_uv, textured) << result.output;
    EXPECT_EQ(has_color, !textured) << result.output;
    EXPECT_EQ(mesh.at("vertex_colors").get<bool>(), !textured);
    if (textured) {
      ASSERT_TRUE(mesh.at("texture").is_object()) << result.output;
      EXPECT_EQ(mesh["texture"].at("width"), rig.texture.width);
      EXPECT_EQ(mesh["texture"].at("height"), rig.texture.height);
    } else {
      EXPECT_TRUE(mesh.at("texture").is_null());
    }
  }
}

// Beyond 1 m from the origin normalised int16 cannot hold a position: float32 then, and the
// file needs no extension.
TEST(WriteGltf, ARigBeyondOneMetreIsWrittenInFloats) {
  ScratchDir dir("write_gltf_big");
  Rig rig = testing::cylinder_rig();
  for (auto& p : rig.mesh.positions) p *= 20.0f;
  for (auto& j : rig.joints) j.position *= 20.0;
  const fs::path path = dir / "big.glb";
  write_gltf(rig, path.string());
  const tinygltf::Model model = load_glb(path);
  const int position = model.meshes[0].primitives[0].attributes.at("POSITION");
  EXPECT_EQ(model.accessors[size_t(position)].componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_TRUE(model.extensionsRequired.empty());
  for (size_t v = 0; v < rig.mesh.vertex_count(); ++v)
    for (int a = 0; a < 3; ++a) ASSERT_EQ(component(model, position, v, a), rig.mesh.positions[v][a]);
  expect_validator_clean(path);
}

TEST(WriteGltf, BadRigIsAnInputErrorNamingTheFile) {
  ScratchDir dir("write_gltf_bad");
  const std::string path = (dir / "empty.glb").string();
  Rig empty = testing::cylinder_rig();
  empty.mesh = Mesh{};
  empty.skin = SkinWeights{};
  EXPECT_EQ(testing::error_of([&] { write_gltf(empty, path); }),
            path + ":mesh: empty mesh: nothing to export");
  Rig bad_weights = testing::cylinder_rig();
  bad_weights.skin.weights[7] = {0.5f, 0.2f, 0, 0};
  EXPECT_EQ(testing::error_of([&] { write_gltf(bad_weights, path); }),
            path + ":skin/weights/7: weights sum to 0.700000, not 1");
  Rig two_roots = testing::cylinder_rig();
  two_roots.joints[2].parent = -1;
  EXPECT_EQ(testing::error_of([&] { write_gltf(two_roots, path); }),
            path + ":joints: 2 root joints (the skin needs one)");
  EXPECT_FALSE(fs::exists(path));
}

// A write that fails leaves nothing under the final name and no temporary file.
TEST(WriteGltf, FailedWriteNamesThePathAndLeavesNothing) {
  ScratchDir dir("write_gltf_fail");
  const Rig rig = testing::cylinder_rig();
  const std::string missing_folder = (dir / "no" / "such" / "a.glb").string();
  try {
    write_gltf(rig, missing_folder);
    ADD_FAILURE() << "no error";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find(missing_folder), std::string::npos) << e.what();
  }
  // The final name is a non-empty folder: the temporary file is written, the rename fails.
  const fs::path occupied = dir / "occupied.glb";
  fs::create_directories(occupied / "inside");
  EXPECT_THROW(write_gltf(rig, occupied.string()), InternalError);
  EXPECT_TRUE(fs::is_directory(occupied / "inside"));
  size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "occupied.glb") << "left behind: " << entry.path();
  }
  EXPECT_EQ(entries, 1u);
}

}  // namespace
}  // namespace skelseg
