#include "skelseg/skin/register_skin_stages.h"

#include <algorithm>

#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "skelseg/skin/skin_weights.h"

namespace skelseg {

std::string ArtifactTraits<Rig>::serialize(const Rig& rig) {
  ByteWriter w("SKRIG001");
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
  return w.take();
}

Rig ArtifactTraits<Rig>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKRIG001", "cache");
  nlohmann::json h = r.json();
  Rig rig;
  rig.name = h.at("name").get<std::string>();
  for (const auto& j : h.at("joints"))
    rig.joints.push_back({j.at("name").get<std::string>(), int_of<int>(j.at("parent")), vec3_of(j.at("position"))});
  rig.mesh = ArtifactTraits<Mesh>::deserialize(r.blob());
  const size_t n = int_of<size_t>(h.at("vertices"));
  rig.skin.joints = r.array<std::array<uint16_t, kMaxSkinInfluences>>(n);
  rig.skin.weights = r.array<std::array<float, kMaxSkinInfluences>>(n);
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

void register_skin_stages(StageRegistry& registry) {
  registry.add_type<Rig>();
  Stage s;
  s.name = "skin_weights";
  s.version = 1;
  s.options_section = "skin";
  s.default_options = {{"falloff", SkinOptions{}.falloff}, {"max_influences", SkinOptions{}.max_influences}};
  s.inputs = {{"mesh", artifact_type<Mesh>()},
              {"index", artifact_type<SolidIndex>()},
              {"distance", collection_type(artifact_type<BoneField>())},
              {"skeleton", artifact_type<Skeleton3d>()},
              {"frame", artifact_type<ModelFrame>()}};
  s.output_type = artifact_type<Rig>();
  s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
    JsonRef j(o, "config", "/skin");
    SkinOptions options;
    options.falloff = j["falloff"].number();
    options.max_influences = int(j["max_influences"].integer_in(1, kMaxSkinInfluences));
    const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
    const Eigen::Isometry3d& world_to_model = in.value<ModelFrame>("frame").world_to_model;
    const CollectionArtifact& fields = in.collection("distance");
    std::vector<const std::vector<float>*> distance;
    for (const auto& bone : skeleton.tree.bones())
      distance.push_back(&fields.value<BoneField>(skeleton.tree.bone_name(bone)).distance);
    Rig rig;
    rig.mesh = in.value<Mesh>("mesh");
    rig.skin = skin_weights(rig.mesh, in.value<SolidIndex>("index"), distance, skeleton.tree, world_to_model, options);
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
                             {"mean_influences", rig.mesh.positions.empty() ? 0.0 : double(influences) / double(rig.mesh.positions.size())}};
    return StageResult{make_artifact(std::move(rig)), counts};
  };
  registry.add(std::move(s));
}

}  // namespace skelseg
