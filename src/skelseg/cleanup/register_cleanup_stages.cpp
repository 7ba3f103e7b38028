#include "skelseg/cleanup/register_cleanup_stages.h"

#include "skelseg/cleanup/ground_plane_from_annotations.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/io/artifact_types.h"

namespace skelseg {

std::string ArtifactTraits<GroundPlane>::serialize(const GroundPlane& p) {
  nlohmann::json j = {{"normal", json_of(p.normal)}, {"offset", p.offset}, {"rms", p.rms},
                      {"inliers", p.inliers}, {"rejected", p.rejected}};
  return j.dump();
}

GroundPlane ArtifactTraits<GroundPlane>::deserialize(const std::string& bytes) {
  nlohmann::json j = nlohmann::json::parse(bytes);
  GroundPlane p;
  p.normal = vec3_of(j.at("normal"));
  p.offset = j.at("offset").get<double>();
  p.rms = j.at("rms").get<double>();
  p.inliers = j.at("inliers").get<std::vector<int>>();
  p.rejected = j.at("rejected").get<std::vector<int>>();
  return p;
}

void register_cleanup_stages(StageRegistry& registry) {
  registry.add_type<GroundPlane>();
  Stage s;
  s.name = "fit_ground_plane";
  s.version = 1;
  s.options_section = "ground";
  GroundPlaneOptions g;
  LiftOptions l;
  s.default_options = {{"inlier_threshold_m", g.inlier_threshold},
                       {"click_search_radius_px", l.search_radius_px},
                       {"max_ransac_iterations", g.max_ransac_iterations}};
  s.inputs = {{"scan", artifact_type<Scan>()}, {"annotations", artifact_type<Annotations>()}};
  s.output_type = artifact_type<GroundPlane>();
  s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
    JsonRef j(o, "config", "/ground");
    GroundPlaneOptions g;
    g.inlier_threshold = j["inlier_threshold_m"].positive();
    g.max_ransac_iterations = static_cast<int>(j["max_ransac_iterations"].integer_in(1, 1000000));
    LiftOptions l;
    l.search_radius_px = j["click_search_radius_px"].non_negative();
    GroundPlane plane = ground_plane_from_annotations(in.value<Annotations>("annotations"), in.value<Scan>("scan"), g, l);
    nlohmann::json counts = {{"points", plane.inliers.size() + plane.rejected.size()},
                             {"inliers", plane.inliers.size()},
                             {"rejected", plane.rejected.size()}};
    return StageResult{make_artifact(std::move(plane)), counts};
  };
  registry.add(std::move(s));
}

}  // namespace skelseg
