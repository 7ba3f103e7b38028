#include "skelseg/synth/read_model_pose.h"

#include "skelseg/core/json_reader.h"
#include "skelseg/synth/toy_model.h"

namespace skelseg {

ModelPose read_model_pose(const std::filesystem::path& path) {
  const nlohmann::json doc = read_json_file(path);
  ModelPose pose;
  pose.file = path.string();
  const JsonRef root(doc, pose.file);
  root.only_keys({"format", "name", "model", "size_m", "rotations", "skeleton", "comment"});
  if (root["format"].string() != "skelseg-pose/1") root["format"].fail("expected \"skelseg-pose/1\"");
  pose.name = root["name"].string();
  if (pose.name.empty() || pose.name.find('/') != std::string::npos) root["name"].fail("expected a file-name-safe name");
  if (root.has("model")) pose.model = root["model"].string();
  pose.size_m = root["size_m"].positive();
  if (pose.size_m < 0.05 || pose.size_m > 0.24) root["size_m"].fail("expected 0.05..0.24 m (the scan volume is 0.25 m)");
  if (root.has("rotations")) {
    const JsonRef rotations = root["rotations"];
    if (!rotations.is_array()) rotations.fail("expected an array");
    for (size_t i = 0; i < rotations.size(); ++i) {
      const JsonRef r = rotations[i];
      r.only_keys({"joint", "about", "axis", "deg"});
      ModelPoseRotation rot;
      rot.joint = r["joint"].string();
      if (r.has("about")) rot.about = r["about"].string();
      const Eigen::Vector3d axis = r["axis"].vec3();
      if (!(axis.norm() > 1e-9)) r["axis"].fail("expected a non-zero axis");
      rot.axis = axis.normalized();
      rot.degrees = r["deg"].number();
      pose.rotations.push_back(rot);
    }
  }
  // The skeleton inline, or a file of its own beside the pose (one mapping, many poses).
  nlohmann::json skeleton_doc;
  std::string skeleton_file = pose.file;
  std::string skeleton_pointer = "/skeleton";
  if (root["skeleton"].value().is_string()) {
    const std::filesystem::path sf = path.parent_path() / root["skeleton"].string();
    skeleton_doc = read_json_file(sf);
    skeleton_file = sf.string();
    skeleton_pointer = "";
  } else {
    skeleton_doc = root["skeleton"].value();
  }
  const JsonRef skeleton(skeleton_doc, skeleton_file, skeleton_pointer);
  pose.skeleton_file = skeleton_file;
  pose.skeleton_pointer = skeleton_pointer;
  if (!skeleton.is_object()) skeleton.fail("expected an object (or the name of a file holding one)");
  skeleton.only_keys({"template", "nodes", "weights", "comment"});
  pose.skeleton_template = skeleton["template"].string();
  if (pose.skeleton_template != "humanoid" && pose.skeleton_template != "quadruped")
    skeleton["template"].fail("expected \"humanoid\" or \"quadruped\"");
  pose.tree = toy_skeleton(pose.skeleton_template);
  const JsonRef nodes = skeleton["nodes"];
  for (const std::string& name : nodes.keys())
    if (pose.tree.index_of(name) < 0) nodes[name].fail("not a node of the " + pose.skeleton_template + " template");
  for (int n = 0; n < pose.tree.size(); ++n) {
    const std::string& name = pose.tree.names[size_t(n)];
    if (!nodes.has(name)) nodes.fail("the template's node \"" + name + "\" has no place");
    const JsonRef node = nodes[name];
    node.only_keys({"joint", "end_of"});
    ModelPoseNode place;
    if (node.has("joint") == node.has("end_of")) node.fail("expected exactly one of \"joint\" and \"end_of\"");
    if (node.has("joint")) {
      place.joint = node["joint"].string();
    } else {
      const JsonRef list = node["end_of"];
      if (!list.is_array() || list.size() == 0) list.fail("expected a non-empty array of joint names");
      for (size_t i = 0; i < list.size(); ++i) place.end_of.push_back(list[i].string());
    }
    pose.nodes.push_back(place);
  }
  const JsonRef weights = skeleton["weights"];
  std::vector<bool> has_bone(size_t(pose.tree.size()), false);
  for (int n = 0; n < pose.tree.size(); ++n)
    if (pose.tree.parent[size_t(n)] >= 0) has_bone[size_t(pose.tree.parent[size_t(n)])] = true;
  for (const std::string& joint : weights.keys()) {
    const std::string node = weights[joint].string();
    const int index = pose.tree.index_of(node);
    if (index < 0) weights[joint].fail("\"" + node + "\" is not a node of the " + pose.skeleton_template + " template");
    if (!has_bone[size_t(index)]) weights[joint].fail("node \"" + node + "\" is a leaf: no bone leaves it, so its joint moves nothing");
    pose.weights[joint] = node;
  }
  if (pose.weights.empty()) weights.fail("expected at least one joint");
  return pose;
}

}  // namespace skelseg
