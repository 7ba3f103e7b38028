#include "skelseg/fusion/register_fusion_stages.h"

#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/fusion/choose_volume_grid.h"
#include "skelseg/fusion/fuse_tsdf.h"
#include "skelseg/fusion/tsdf_vdb.h"
#include "skelseg/io/artifact_types.h"

namespace skelseg {

std::string ArtifactTraits<TsdfVolume>::serialize(const TsdfVolume& volume) { return serialize_tsdf(volume); }

TsdfVolume ArtifactTraits<TsdfVolume>::deserialize(const std::string& bytes) {
  return deserialize_tsdf(bytes, "cache");
}

nlohmann::json default_fusion_options() {
  FuseOptions d;
  return {{"truncation_voxels", d.truncation_voxels},
          {"max_weight", static_cast<double>(d.max_weight)},
          {"min_depth_m", d.min_depth},
          {"max_depth_m", d.max_depth},
          {"integrate_color", d.integrate_color},
          {"color_silhouette_margin", d.color_silhouette_margin}};
}

nlohmann::json default_world_volume_options() {
  VolumeConfig v;
  return {{"volume",
           {{"size_m", v.size_m},
            {"resolution", v.resolution},
            {"origin", nlohmann::json::array()},
            {"use_scan_hint", true}}}};
}

FuseOptions fuse_options_from_json(const nlohmann::json& o) {
  JsonRef j(o, "config", "/fusion");
  FuseOptions f;
  f.truncation_voxels = j["truncation_voxels"].positive();
  f.max_weight = static_cast<float>(j["max_weight"].positive());
  f.min_depth = j["min_depth_m"].non_negative();
  f.max_depth = j["max_depth_m"].positive();
  f.integrate_color = j["integrate_color"].boolean();
  f.color_silhouette_margin = static_cast<int>(j["color_silhouette_margin"].integer_in(-1, 64));
  try {
    f.check();
  } catch (const InputError& e) {
    throw InputError("config", "/fusion/" + e.field(), e.message());
  }
  return f;
}

VolumeGrid volume_grid_from_json(const nlohmann::json& o, const Scan& scan) {
  JsonRef v(o, "config", "/fusion");
  v = v["volume"];
  if (v["use_scan_hint"].boolean() && scan.volume) {
    return choose_volume_grid(*scan.volume, scan.description.string());
  }
  VolumeConfig config;
  config.size_m = v["size_m"].positive();
  config.resolution = static_cast<int>(v["resolution"].integer_in(8, 2048));
  JsonRef origin = v["origin"];
  if (!origin.is_array()) origin.fail("expected [] or [x, y, z]");
  if (origin.size() == 3) config.origin = origin.vec3();
  else if (origin.size() != 0) origin.fail("expected [] (centre on the cameras) or [x, y, z] in metres");
  std::vector<Eigen::Isometry3d> poses;
  for (const ScanFrame& f : scan.frames) poses.push_back(f.camera_to_world);
  return choose_volume_grid(config, poses, scan.description.string());
}

namespace {
StageResult fuse_into(const Scan& scan, const VolumeGrid& grid, const FuseOptions& fuse) {
  FuseStats stats;
  TsdfVolume volume = fuse_tsdf(scan, grid, fuse, &stats);
  nlohmann::json counts = {{"frames", stats.frames},
                           {"depth_pixels", stats.depth_pixels},
                           {"observed_voxels", stats.observed_voxels},
                           {"surface_voxels", stats.surface_voxels},
                           {"resolution", grid.dims.x()}};
  return StageResult{make_artifact(std::move(volume)), counts};
}
}  // namespace

void register_fusion_stages(StageRegistry& registry) {
  registry.add_type<TsdfVolume>();
  registry.add_type<ModelFrame>();
  {
    // Into an axis-aligned world cube: `skelseg fuse`, and pipelines without annotations.
    Stage s;
    s.name = "fuse_tsdf";
    s.version = 1;
    s.options_section = "fusion";
    s.default_options = default_fusion_options();
    s.default_options.update(default_world_volume_options());
    s.inputs = {{"scan", artifact_type<Scan>()}};
    s.output_type = artifact_type<TsdfVolume>();
    s.run = [](const StageInputs& in, const nlohmann::json& options, const std::string&, const StageContext&) {
      const Scan& scan = in.value<Scan>("scan");
      return fuse_into(scan, volume_grid_from_json(options, scan), fuse_options_from_json(options));
    };
    registry.add(std::move(s));
  }
  {
    // Into the grid aligned with the model frame (the model_frame stage places it).
    Stage s;
    s.name = "fuse_tsdf_model";
    s.version = 1;
    s.options_section = "fusion";
    s.default_options = default_fusion_options();
    s.inputs = {{"scan", artifact_type<Scan>()}, {"frame", artifact_type<ModelFrame>()}};
    s.output_type = artifact_type<TsdfVolume>();
    s.run = [](const StageInputs& in, const nlohmann::json& options, const std::string&, const StageContext&) {
      return fuse_into(in.value<Scan>("scan"), in.value<ModelFrame>("frame").grid, fuse_options_from_json(options));
    };
    registry.add(std::move(s));
  }
}

}  // namespace skelseg
