#include "skelseg/skin/register_skin_stages.h"

#include <algorithm>
#include <cmath>

#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "skelseg/core/log.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/skeleton/bone_shape_of.h"
#include "skelseg/distance/bone_core_seeds.h"
#include "skelseg/skin/depth_conductance.h"
#include "skelseg/skin/harmonic_bone_weights.h"
#include "skelseg/skin/skin_weights.h"
#include "skelseg/skin/weigh_by_bone_radius.h"
#include "skelseg/texture/register_texture_stages.h"

namespace skelseg {

// Weights are multiples of 1/65535 in [0, 1] (the stage quantises them): two bytes each
// here, read back exactly. Half the bytes an edit writes for the largest cache entry.
std::string ArtifactTraits<BoneWeights>::serialize(const BoneWeights& weights) {
  ByteWriter w("SKBWGT02");
  const size_t voxels = weights.weight.empty() ? 0 : weights.weight[0].size();
  w.reserve(4096 + weights.weight.size() * voxels * sizeof(uint16_t));
  w.json({{"bones", weights.bones}, {"voxels", voxels}, {"cut_threshold", weights.cut_threshold}});
  std::vector<uint16_t> q(voxels);
  for (const auto& b : weights.weight) {
    for (size_t i = 0; i < voxels; ++i) q[i] = uint16_t(std::lround(std::clamp(b[i], 0.0f, 1.0f) * 65535.0f));
    w.array(q);
  }
  return w.take();
}

BoneWeights ArtifactTraits<BoneWeights>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKBWGT02", "cache");
  nlohmann::json h = r.json();
  BoneWeights weights;
  weights.bones = h.at("bones").get<std::vector<std::string>>();
  weights.cut_threshold = int_of<int32_t>(h.at("cut_threshold"));
  const size_t voxels = int_of<size_t>(h.at("voxels"));
  if (voxels > 0)
    for (size_t b = 0; b < weights.bones.size(); ++b) {
      const std::vector<uint16_t> q = r.array<uint16_t>(voxels);
      std::vector<float> v(voxels);
      for (size_t i = 0; i < voxels; ++i) v[i] = float(q[i]) / 65535.0f;
      weights.weight.push_back(std::move(v));
    }
  r.finish();
  return weights;
}

std::string ArtifactTraits<Rig>::serialize(const Rig& rig) {
  ByteWriter w("SKRIG002");
  nlohmann::json joints = nlohmann::json::array();
  for (const RigJoint& j : rig.joints)
    joints.push_back({{"name", j.name}, {"parent", j.parent}, {"position", json_of(j.position)}});
  const std::string mesh = ArtifactTraits<Mesh>::serialize(rig.mesh);
  w.reserve(4096 + 256 * rig.joints.size() + mesh.size() +
            rig.skin.joints.size() * (sizeof(rig.skin.joints[0]) + sizeof(rig.skin.weights[0])));
  w.json({{"name", rig.name}, {"joints", joints}, {"vertices", rig.skin.joints.size()}});
  w.blob(mesh);
  w.array(rig.skin.joints);
  w.array(rig.skin.weights);
  w.blob(ArtifactTraits<MeshTexture>::serialize(rig.texture));
  return w.take();
}

Rig ArtifactTraits<Rig>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKRIG002", "cache");
  nlohmann::json h = r.json();
  Rig rig;
  rig.name = h.at("name").get<std::string>();
  for (const auto& j : h.at("joints"))
    rig.joints.push_back({j.at("name").get<std::string>(), int_of<int>(j.at("parent")), vec3_of(j.at("position"))});
  rig.mesh = ArtifactTraits<Mesh>::deserialize(r.blob());
  const size_t n = int_of<size_t>(h.at("vertices"));
  rig.skin.joints = r.array<std::array<uint16_t, kMaxSkinInfluences>>(n);
  rig.skin.weights = r.array<std::array<float, kMaxSkinInfluences>>(n);
  rig.texture = ArtifactTraits<MeshTexture>::deserialize(r.blob());
  r.finish();
  return rig;
}

namespace {

// The skeleton's nodes as joints, parents before children (a tree declared in any order
// is visited from its root), and the node -> joint index map.
std::vector<RigJoint> joints_of(const Skeleton3d& skeleton, const Eigen::Isometry3d& world_to_model,
                                std::vector<int>& joint_of_node) {
  const SkeletonTree& tree = skeleton.tree;
  std::vector<int> order = {tree.root()};
  for (size_t i = 0; i < order.size(); ++i)
    for (int n = 0; n < tree.size(); ++n)
      if (tree.parent[size_t(n)] == order[i]) order.push_back(n);
  if (int(order.size()) != tree.size()) throw InternalError("skeleton tree is not connected");
  joint_of_node.assign(size_t(tree.size()), -1);
  for (size_t j = 0; j < order.size(); ++j) joint_of_node[size_t(order[j])] = int(j);
  std::vector<RigJoint> joints;
  for (int n : order) {
    const int p = tree.parent[size_t(n)];
    joints.push_back({tree.names[size_t(n)], p < 0 ? -1 : joint_of_node[size_t(p)],
                      world_to_model * skeleton.nodes[size_t(n)].position});
  }
  return joints;
}

}  // namespace

namespace {

std::string skin_method(const nlohmann::json& o) {
  const std::string method = JsonRef(o, "config", "/skin")["method"].string();
  if (method != "harmonic" && method != "geodesic")
    JsonRef(o, "config", "/skin")["method"].fail("expected \"harmonic\" or \"geodesic\"");
  return method;
}

}  // namespace

void register_skin_stages(StageRegistry& registry) {
  registry.add_type<BoneWeights>();
  registry.add_type<Rig>();
  {
    Stage s;
    s.name = "bone_weights";
    s.version = 2;  // 2: quantised to 1/65535
    s.options_section = "skin";
    s.default_options = {{"method", "harmonic"},
                         {"seed_scale", BoneCoreOptions{}.scale},
                         {"seed_trim", BoneCoreOptions{}.trim},
                         {"depth_exponent", kDefaultDepthExponent},
                         {"radius_falloff", kDefaultRadiusFalloff},
                         {"harmonic_tolerance", HarmonicOptions{}.tolerance}};
    s.inputs = {{"index", artifact_type<SolidIndex>()},
                {"segment", artifact_type<Segmentation>()},
                {"skeleton", artifact_type<Skeleton3d>()}};
    s.output_type = artifact_type<BoneWeights>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      JsonRef j(o, "config", "/skin");
      const std::string method = skin_method(o);
      BoneCoreOptions seed_options;
      seed_options.scale = j["seed_scale"].number();
      if (!(seed_options.scale > 0 && seed_options.scale <= 1)) j["seed_scale"].fail("expected a number in (0, 1]");
      seed_options.trim = j["seed_trim"].number();
      if (!(seed_options.trim >= 0 && seed_options.trim < 0.5)) j["seed_trim"].fail("expected a number in [0, 0.5)");
      const double exponent = j["depth_exponent"].number();
      if (!(exponent >= 0 && exponent <= 16)) j["depth_exponent"].fail("expected a number in [0, 16]");
      HarmonicOptions harmonic_options;
      harmonic_options.tolerance = j["harmonic_tolerance"].number();
      if (!(harmonic_options.tolerance >= 1e-8 && harmonic_options.tolerance <= 0.1))
        j["harmonic_tolerance"].fail("expected a number in [1e-8, 0.1]");
      const double radius_falloff = j["radius_falloff"].number();
      if (!(radius_falloff >= 0 && radius_falloff <= 100)) j["radius_falloff"].fail("expected a number in [0, 100] (0: off)");
      const SolidIndex& index = in.value<SolidIndex>("index");
      const Segmentation& segment = in.value<Segmentation>("segment");
      const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
      BoneWeights out;
      const auto bones = skeleton.tree.bones();
      for (const auto& b : bones) out.bones.push_back(skeleton.tree.bone_name(b));
      out.cut_threshold = segment.cut_threshold;
      if (method == "geodesic") return StageResult{make_artifact(std::move(out)), nlohmann::json{{"bones", 0}}};
      std::vector<int> children(size_t(skeleton.tree.size()), 0);
      for (int p : skeleton.tree.parent)
        if (p >= 0) ++children[size_t(p)];
      std::vector<std::vector<int32_t>> seeds;
      for (const auto& b : bones)
        seeds.push_back(bone_core_seeds(index, bone_shape_of(skeleton, b), children[size_t(b.second)] == 0, seed_options).voxels);
      HarmonicWeights harmonic =
          harmonic_bone_weights(index, seeds, depth_conductance(index, exponent), segment.cut_mask, harmonic_options);
      out.weight = std::move(harmonic.weight);
      if (radius_falloff > 0) {
        std::vector<BoneShape> judged;
        for (const auto& b : bones) judged.push_back(judged_bone_shape(bone_shape_of(skeleton, b)));
        weigh_by_bone_radius(out.weight, index, judged, radius_falloff);
      }
      // Multiples of 1/65535 in [0, 1], as the cache stores them (1.5e-5: far below what
      // the skin's four influences keep), so a cached run gives what a fresh one gives.
      for (auto& bone : out.weight)
        for (float& x : bone) x = float(std::lround(std::clamp(x, 0.0f, 1.0f) * 65535.0f)) / 65535.0f;
      int64_t reached = 0;
      for (uint8_t r : harmonic.reached) reached += r;
      const int most = harmonic.iterations.empty() ? 0 : *std::max_element(harmonic.iterations.begin(), harmonic.iterations.end());
      const double worst = harmonic.residual.empty() ? 0 : *std::max_element(harmonic.residual.begin(), harmonic.residual.end());
      if (worst > harmonic_options.tolerance)
        log_warn("bone_weights_unconverged", "the harmonic weights stopped before converging",
                 {{"worst_residual", worst}, {"iterations", most}});
      nlohmann::json counts = {{"bones", out.weight.size()}, {"reached_voxels", reached},
                               {"most_iterations", most}, {"worst_residual", worst}};
      return StageResult{make_artifact(std::move(out)), counts};
    };
    registry.add(std::move(s));
  }
  Stage s;
  s.name = "skin_weights";
  s.version = 3;  // 2: method harmonic (the bone_weights stage's); 3: the texture
  s.options_section = "skin";
  s.default_options = {{"method", "harmonic"}, {"falloff", SkinOptions{}.falloff}, {"max_influences", SkinOptions{}.max_influences}};
  s.inputs = {{"mesh", artifact_type<Mesh>()},
              {"index", artifact_type<SolidIndex>()},
              {"distance", collection_type(artifact_type<BoneField>())},
              {"weights", artifact_type<BoneWeights>()},
              {"skeleton", artifact_type<Skeleton3d>()},
              {"frame", artifact_type<ModelFrame>()},
              {"texture", artifact_type<MeshTexture>()}};
  s.output_type = artifact_type<Rig>();
  s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
    JsonRef j(o, "config", "/skin");
    SkinOptions options;
    options.falloff = j["falloff"].number();
    options.max_influences = int(j["max_influences"].integer_in(1, kMaxSkinInfluences));
    const std::string method = skin_method(o);
    const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
    const Eigen::Isometry3d& world_to_model = in.value<ModelFrame>("frame").world_to_model;
    const CollectionArtifact& fields = in.collection("distance");
    const BoneWeights& weights = in.value<BoneWeights>("weights");
    Rig rig;
    rig.mesh = in.value<Mesh>("mesh");
    if (method == "harmonic") {
      if (weights.weight.size() != skeleton.tree.bones().size())
        throw InternalError("skin_weights: the bone weights hold " + std::to_string(weights.weight.size()) +
                            " bones (method geodesic?) for " + std::to_string(skeleton.tree.bones().size()));
      rig.skin = skin_weights_from_bone_weights(rig.mesh, in.value<SolidIndex>("index"), weights.weight, skeleton.tree,
                                                weights.cut_threshold, options);
    } else {
      std::vector<const std::vector<float>*> distance;
      for (const auto& bone : skeleton.tree.bones())
        distance.push_back(&fields.value<BoneField>(skeleton.tree.bone_name(bone)).distance);
      rig.skin = skin_weights(rig.mesh, in.value<SolidIndex>("index"), distance, skeleton.tree, world_to_model, options);
    }
    rig.texture = in.value<MeshTexture>("texture");
    if (!rig.texture.empty() && rig.texture.corner_uv.size() != rig.mesh.triangles.size())
      throw InternalError("skin_weights: the texture's " + std::to_string(rig.texture.corner_uv.size()) +
                          " triangles are not the mesh's " + std::to_string(rig.mesh.triangles.size()));
    std::vector<int> joint_of_node;
    rig.joints = joints_of(skeleton, world_to_model, joint_of_node);
    for (auto& slots : rig.skin.joints)
      for (auto& joint : slots) joint = uint16_t(joint_of_node[joint]);
    // Unused slots hold joint 0 (weight 0) by contract: keep them on joint 0 after the remap.
    for (size_t v = 0; v < rig.skin.joints.size(); ++v)
      for (int k = 0; k < kMaxSkinInfluences; ++k)
        if (rig.skin.weights[v][size_t(k)] == 0.0f) rig.skin.joints[v][size_t(k)] = 0;
    int64_t influences = 0;
    for (const auto& w : rig.skin.weights) influences += std::count_if(w.begin(), w.end(), [](float x) { return x > 0; });
    nlohmann::json counts = {{"vertices", rig.mesh.positions.size()},
                             {"joints", rig.joints.size()},
                             {"mean_influences", rig.mesh.positions.empty() ? 0.0 : double(influences) / double(rig.mesh.positions.size())},
                             {"textured", rig.texture.empty() ? 0 : 1}};
    return StageResult{make_artifact(std::move(rig)), counts};
  };
  registry.add(std::move(s));
}

}  // namespace skelseg
