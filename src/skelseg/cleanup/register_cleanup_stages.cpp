#include "skelseg/cleanup/register_cleanup_stages.h"

#include "skelseg/cleanup/ground_plane_from_annotations.h"
#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/fusion/register_fusion_stages.h"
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
  p.inliers = ints_of<int>(j.at("inliers"));
  p.rejected = ints_of<int>(j.at("rejected"));
  return p;
}

namespace {
nlohmann::json counts_json(const CleanCounts& c) {
  return {{"ground_removed", c.ground_removed},
          {"ground_removed_occupied", c.ground_removed_occupied},
          {"interior_artifacts_removed", c.interior_artifacts_removed},
          {"filled_unobserved", c.filled_unobserved},
          {"filled", c.filled},
          {"solid", c.solid},
          {"bottom_cap", c.bottom_cap}};
}
}  // namespace

std::string ArtifactTraits<CleanVolume>::serialize(const CleanVolume& v) {
  ByteWriter w("SKCLEAN1");
  w.json({{"grid", json_of(v.grid)},
          {"truncation", v.truncation},
          {"cut_height", v.cut_height},
          {"ground_layers", v.ground_layers},
          {"counts", counts_json(v.counts)}});
  w.array(v.sdf);
  w.array(v.solid);
  return w.take();
}

CleanVolume ArtifactTraits<CleanVolume>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKCLEAN1", "cache");
  nlohmann::json h = r.json();
  CleanVolume v;
  v.grid = volume_grid_of(h.at("grid"));
  v.truncation = h.at("truncation").get<float>();
  v.cut_height = h.at("cut_height").get<double>();
  v.ground_layers = int_of<int>(h.at("ground_layers"));
  const nlohmann::json& c = h.at("counts");
  v.counts.ground_removed = int_of<size_t>(c.at("ground_removed"));
  v.counts.ground_removed_occupied = int_of<size_t>(c.at("ground_removed_occupied"));
  v.counts.interior_artifacts_removed = int_of<size_t>(c.at("interior_artifacts_removed"));
  v.counts.filled_unobserved = int_of<size_t>(c.at("filled_unobserved"));
  v.counts.filled = int_of<size_t>(c.at("filled"));
  v.counts.solid = int_of<size_t>(c.at("solid"));
  v.counts.bottom_cap = int_of<size_t>(c.at("bottom_cap"));
  const size_t n = v.grid.count();
  v.sdf = r.array<float>(n);
  v.solid = r.array<uint8_t>(n);
  r.finish();
  return v;
}

std::string ArtifactTraits<SurfaceColors>::serialize(const SurfaceColors& c) {
  ByteWriter w("SKSCOL01");
  w.json({{"grid", json_of(c.grid)},
          {"colored", c.voxel.size()},
          {"ground_observed", c.ground_observed.size()},
          {"filled_observed_free", c.filled_observed_free.size()}});
  w.array(c.voxel);
  w.array(c.color);
  w.array(c.weight);
  w.array(c.ground_observed);
  w.array(c.filled_observed_free);
  return w.take();
}

SurfaceColors ArtifactTraits<SurfaceColors>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKSCOL01", "cache");
  nlohmann::json h = r.json();
  SurfaceColors c;
  c.grid = volume_grid_of(h.at("grid"));
  const size_t n = int_of<size_t>(h.at("colored"));
  c.voxel = r.array<int32_t>(n);
  c.color = r.array<std::array<uint8_t, 3>>(n);
  c.weight = r.array<float>(n);
  c.ground_observed = r.array<int32_t>(int_of<size_t>(h.at("ground_observed")));
  c.filled_observed_free = r.array<int32_t>(int_of<size_t>(h.at("filled_observed_free")));
  r.finish();
  return c;
}

void register_cleanup_stages(StageRegistry& registry) {
  registry.add_type<GroundPlane>();
  registry.add_type<CleanVolume>();
  registry.add_type<SurfaceColors>();
  {
    Stage s;
    s.name = "extract_surface_colors";
    s.version = 1;
    s.inputs = {{"tsdf", artifact_type<TsdfVolume>()}, {"clean", artifact_type<CleanVolume>()}};
    s.output_type = artifact_type<SurfaceColors>();
    s.run = [](const StageInputs& in, const nlohmann::json&, const std::string&, const StageContext&) {
      SurfaceColors colors = extract_surface_colors(in.value<TsdfVolume>("tsdf"), in.value<CleanVolume>("clean"));
      nlohmann::json counts = {{"colored_voxels", colors.voxel.size()},
                               {"ground_observed", colors.ground_observed.size()},
                               {"filled_observed_free", colors.filled_observed_free.size()}};
      return StageResult{make_artifact(std::move(colors)), counts};
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "clean_volume";
    s.version = 1;
    s.options_section = "cleanup";
    CleanVolumeOptions d;
    s.default_options = {{"ground_margin_voxels", d.ground_margin_voxels},
                         {"surface_epsilon_voxels", d.surface_epsilon_voxels}};
    s.inputs = {{"tsdf", artifact_type<TsdfVolume>()}, {"frame", artifact_type<ModelFrame>()}};
    s.output_type = artifact_type<CleanVolume>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      JsonRef j(o, "config", "/cleanup");
      CleanVolumeOptions options;
      options.ground_margin_voxels = j["ground_margin_voxels"].non_negative();
      options.surface_epsilon_voxels = j["surface_epsilon_voxels"].positive();
      try {
        options.check();
      } catch (const InputError& e) {
        throw InputError("config", "/cleanup/" + e.field(), e.message());
      }
      CleanVolume clean = clean_volume(in.value<TsdfVolume>("tsdf"), in.value<ModelFrame>("frame").world_to_model, options);
      nlohmann::json counts = counts_json(clean.counts);
      return StageResult{make_artifact(std::move(clean)), counts};
    };
    registry.add(std::move(s));
  }
  Stage s;
  s.name = "fit_ground_plane";
  s.version = 1;
  s.options_section = "ground";
  GroundPlaneOptions g;
  LiftOptions l;
  s.default_options = {{"inlier_threshold_m", g.inlier_threshold},
                       {"click_search_radius_px", l.search_radius_px},
                       {"max_ransac_iterations", g.max_ransac_iterations}};
  s.inputs = {{"scan", artifact_type<Scan>()}, {"annotations", artifact_type<Annotations>(), "ground"}};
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
