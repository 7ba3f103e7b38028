#include "skelseg/skeleton/register_skeleton_stages.h"

#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/core/digest.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/fusion/choose_volume_grid.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/skeleton/model_frame.h"

namespace skelseg {

std::string ArtifactTraits<ModelFrame>::serialize(const ModelFrame& frame) {
  nlohmann::json j = {{"world_to_model", json_of(frame.world_to_model)}, {"grid", json_of(frame.grid)}};
  return j.dump();
}

ModelFrame ArtifactTraits<ModelFrame>::deserialize(const std::string& bytes) {
  nlohmann::json j = nlohmann::json::parse(bytes);
  ModelFrame frame;
  frame.world_to_model = isometry_of(j.at("world_to_model"));
  frame.grid = volume_grid_of(j.at("grid"));
  return frame;
}

std::string ArtifactTraits<Skeleton3d>::serialize(const Skeleton3d& s) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const SkeletonNode3d& n : s.nodes) {
    nodes.push_back({{"name", n.name},
                     {"position", json_of(n.position)},
                     {"radius", n.radius ? nlohmann::json(*n.radius) : nlohmann::json(nullptr)},
                     {"reprojection_px", n.reprojection_px},
                     {"triangulated", n.triangulated},
                     {"radius_estimated", n.radius_estimated}});
  }
  nlohmann::json j = {{"names", s.tree.names}, {"parent", s.tree.parent}, {"nodes", nodes}};
  return j.dump();
}

Skeleton3d ArtifactTraits<Skeleton3d>::deserialize(const std::string& bytes) {
  nlohmann::json j = nlohmann::json::parse(bytes);
  Skeleton3d s;
  s.tree.names = j.at("names").get<std::vector<std::string>>();
  s.tree.parent = ints_of<int>(j.at("parent"));
  for (const auto& n : j.at("nodes")) {
    SkeletonNode3d node;
    node.name = n.at("name").get<std::string>();
    node.position = vec3_of(n.at("position"));
    if (!n.at("radius").is_null()) node.radius = n.at("radius").get<double>();
    node.reprojection_px = n.at("reprojection_px").get<std::vector<double>>();
    node.triangulated = n.at("triangulated").get<bool>();
    node.radius_estimated = n.at("radius_estimated").get<bool>();
    s.nodes.push_back(std::move(node));
  }
  return s;
}

std::string ArtifactTraits<Skeleton3d>::digest_for(const Skeleton3d& s, const std::string& item) {
  // "tree": the node names and parents only (the report's bone legend). "nodes": those and
  // every node's position and reprojection errors, not its radius (the report's node
  // frames).
  if (item == "tree" || item == "nodes") {
    Digest d;
    d.text("skeleton " + item).u64(s.tree.names.size());
    for (size_t n = 0; n < s.tree.names.size(); ++n) d.text(s.tree.names[n]).u64(uint64_t(int64_t(s.tree.parent[n])));
    if (item == "nodes") {
      d.u64(s.nodes.size());
      for (const SkeletonNode3d& node : s.nodes) {
        d.text(node.name).f64(node.position.x()).f64(node.position.y()).f64(node.position.z());
        d.u64(node.reprojection_px.size());
        for (double e : node.reprojection_px) d.f64(e);
      }
    }
    return d.hex();
  }
  // A bone "parent->child" reads its two nodes only (position and radius).
  const size_t arrow = item.find("->");
  const int a = arrow == std::string::npos ? -1 : s.tree.index_of(item.substr(0, arrow));
  const int b = arrow == std::string::npos ? -1 : s.tree.index_of(item.substr(arrow + 2));
  if (a < 0 || b < 0) return digest_of(ArtifactTraits<Skeleton3d>::serialize(s));
  Digest d;
  d.text("bone").text(item);
  for (int n : {a, b}) {
    const SkeletonNode3d& node = s.nodes[n];
    d.text(node.name).f64(node.position.x()).f64(node.position.y()).f64(node.position.z());
    d.u64(node.radius ? 1 : 0).f64(node.radius.value_or(0.0));
  }
  return d.hex();
}

void register_skeleton_stages(StageRegistry& registry) {
  registry.add_type<Skeleton3d>();
  {
    Stage s;
    s.name = "triangulate_nodes";
    s.version = 1;
    s.options_section = "skeleton";
    SkeletonOptions d;
    s.default_options = {{"max_reprojection_px", d.max_reprojection_px},
                         {"min_ray_angle_deg", d.triangulation.min_ray_angle_deg}};
    s.inputs = {{"scan", artifact_type<Scan>()}, {"annotations", artifact_type<Annotations>()}};
    s.output_type = artifact_type<Skeleton3d>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      JsonRef j(o, "config", "/skeleton");
      SkeletonOptions options;
      options.max_reprojection_px = j["max_reprojection_px"].positive();
      options.triangulation.min_ray_angle_deg = j["min_ray_angle_deg"].positive();
      Skeleton3d skeleton = build_skeleton(in.value<Annotations>("annotations"), in.value<Scan>("scan"), options);
      size_t triangulated = 0;
      for (const auto& n : skeleton.nodes) triangulated += n.triangulated ? 1 : 0;
      nlohmann::json counts = {{"nodes", skeleton.nodes.size()},
                               {"triangulated", triangulated},
                               {"given", skeleton.nodes.size() - triangulated}};
      return StageResult{make_artifact(std::move(skeleton)), counts};
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "model_frame";
    s.version = 1;
    s.options_section = "fusion";
    ModelGridOptions d;
    s.default_options = {{"volume",
                          {{"size_m", d.size_m},
                           {"resolution", d.resolution},
                           {"use_scan_hint", true},
                           {"below_ground_voxels", d.below_ground_voxels}}}};
    s.inputs = {{"scan", artifact_type<Scan>()},
                {"annotations", artifact_type<Annotations>()},
                {"ground", artifact_type<GroundPlane>()},
                {"skeleton", artifact_type<Skeleton3d>()}};
    s.output_type = artifact_type<ModelFrame>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      JsonRef v = JsonRef(o, "config", "/fusion")["volume"];
      const Scan& scan = in.value<Scan>("scan");
      const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
      ModelGridOptions options;
      options.size_m = v["size_m"].positive();
      options.resolution = static_cast<int>(v["resolution"].integer_in(8, 2048));
      options.below_ground_voxels = v["below_ground_voxels"].non_negative();
      if (v["use_scan_hint"].boolean() && scan.volume) {
        options.size_m = scan.volume->size;
        options.resolution = scan.volume->resolution;
      }
      std::vector<Eigen::Vector3d> positions;
      std::vector<double> radii;
      std::vector<std::string> sources;
      for (const SkeletonNode3d& n : skeleton.nodes) {
        positions.push_back(n.position);
        radii.push_back(n.radius.value_or(0.0));
        sources.push_back(n.name);
      }
      const Annotations& annotations = in.value<Annotations>("annotations");
      for (size_t i = 0; i < sources.size() && i < annotations.nodes.size(); ++i)
        sources[i] = annotations.nodes[i].source;
      // The origin goes under the point the cameras look at (their optical axes' least-
      // squares meeting point), so that the model frame, and with it the fusion grid,
      // depends on the scan and the ground only: editing a node never re-runs fusion.
      // Rigs whose axes do not meet (a sweep) fall back to the nodes' centroid.
      std::vector<Eigen::Isometry3d> poses;
      for (const ScanFrame& f : scan.frames) poses.push_back(f.camera_to_world);
      std::vector<Eigen::Vector3d> centre = positions;
      try {
        centre = {closest_point_to_optical_axes(poses, scan.description.string())};
      } catch (const InputError&) {
      }
      Eigen::Isometry3d w2m = world_to_model(in.value<GroundPlane>("ground"), centre);
      ModelFrame frame = choose_model_grid(w2m, positions, radii, skeleton.tree.names, sources, options);
      nlohmann::json counts = {{"resolution", frame.grid.dims.x()}};
      return StageResult{make_artifact(std::move(frame)), counts};
    };
    registry.add(std::move(s));
  }
}

}  // namespace skelseg
