#include "skelseg/report/register_report_stages.h"

#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/report/render_mesh_views.h"
#include "skelseg/report/render_node_frames.h"
#include "skelseg/report/render_removed_voxels.h"
#include "skelseg/report/render_test_poses.h"
#include "skelseg/report/render_texture_views.h"
#include "skelseg/skeleton/toy_facing_yaw.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "skelseg/skin/register_skin_stages.h"

namespace skelseg {

std::string ArtifactTraits<ReportFigures>::serialize(const ReportFigures& f) {
  ByteWriter w("SKFIGS01");
  nlohmann::json sections = nlohmann::json::array();
  for (const ReportSection& s : f.sections) {
    nlohmann::json figures = nlohmann::json::array();
    for (const ReportFigure& g : s.figures) figures.push_back({{"title", g.title}, {"caption", g.caption}});
    sections.push_back({{"title", s.title}, {"intro", s.intro}, {"figures", figures}});
  }
  w.json({{"sections", sections}});
  for (const ReportSection& s : f.sections)
    for (const ReportFigure& g : s.figures) w.blob(g.png);
  return w.take();
}

ReportFigures ArtifactTraits<ReportFigures>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKFIGS01", "cache");
  nlohmann::json h = r.json();
  ReportFigures f;
  for (const auto& s : h.at("sections")) {
    ReportSection section;
    section.title = s.at("title").get<std::string>();
    section.intro = s.at("intro").get<std::string>();
    for (const auto& g : s.at("figures"))
      section.figures.push_back({g.at("title").get<std::string>(), g.at("caption").get<std::string>(), ""});
    f.sections.push_back(std::move(section));
  }
  for (ReportSection& s : f.sections)
    for (ReportFigure& g : s.figures) g.png = r.blob();
  r.finish();
  return f;
}

namespace {

nlohmann::json figure_counts(const ReportFigures& figures) {
  size_t images = 0, bytes = 0;
  for (const auto& sec : figures.sections)
    for (const auto& f : sec.figures) ++images, bytes += f.png.size();
  return {{"images", images}, {"png_bytes", bytes}};
}

StageResult figures_result(ReportFigures figures) {
  nlohmann::json counts = figure_counts(figures);
  return StageResult{make_artifact(std::move(figures)), counts};
}

// The yaw that turns the report's model-frame views to the toy's front, from the nodes.
double facing_yaw(const Skeleton3d& skeleton, const Eigen::Isometry3d& world_to_model) {
  std::vector<Eigen::Vector3d> positions;
  for (const SkeletonNode3d& n : skeleton.nodes) positions.push_back(world_to_model * n.position);
  return toy_facing_yaw(skeleton.tree, positions);
}

ReportFigureOptions figure_options(const nlohmann::json& o) {
  JsonRef j(o, "config", "/report");
  ReportFigureOptions options;
  if (o.contains("image_size")) options.image_size = int(j["image_size"].integer_in(64, 4096));
  if (o.contains("node_frames")) options.node_frames = int(j["node_frames"].integer_in(0, 64));
  return options;
}

}  // namespace

void register_report_stages(StageRegistry& registry) {
  registry.add_type<ReportFigures>();
  const nlohmann::json image_size = {{"image_size", ReportFigureOptions{}.image_size}};
  {
    Stage s;
    s.name = "report_mesh_views";
    s.version = 2;  // 2: the views turned to the toy's front
    s.options_section = "report";
    s.default_options = image_size;
    // Keyed on the nodes' names and positions (the legend, the facing), not their radii.
    s.inputs = {{"mesh", artifact_type<Mesh>()},
                {"skeleton", artifact_type<Skeleton3d>(), "nodes"},
                {"frame", artifact_type<ModelFrame>()}};
    s.output_type = artifact_type<ReportFigures>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
      ReportFigureOptions options = figure_options(o);
      options.yaw = facing_yaw(skeleton, in.value<ModelFrame>("frame").world_to_model);
      return figures_result(ReportFigures{{render_mesh_views(in.value<Mesh>("mesh"), skeleton.tree, options)}});
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "report_removed_voxels";
    s.version = 2;  // 2: the views turned to the toy's front
    s.options_section = "report";
    s.default_options = image_size;
    s.inputs = {{"mesh", artifact_type<Mesh>()},           {"clean", artifact_type<CleanVolume>()},
                {"colors", artifact_type<SurfaceColors>()}, {"index", artifact_type<SolidIndex>()},
                {"segment", artifact_type<Segmentation>()}, {"frame", artifact_type<ModelFrame>()},
                {"skeleton", artifact_type<Skeleton3d>(), "nodes"}};  // the facing
    s.output_type = artifact_type<ReportFigures>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      const Eigen::Isometry3d& world_to_model = in.value<ModelFrame>("frame").world_to_model;
      ReportFigureOptions options = figure_options(o);
      options.yaw = facing_yaw(in.value<Skeleton3d>("skeleton"), world_to_model);
      return figures_result(ReportFigures{{render_removed_voxels(
          in.value<Mesh>("mesh"), in.value<CleanVolume>("clean"), in.value<SurfaceColors>("colors"),
          in.value<SolidIndex>("index"), in.value<Segmentation>("segment"), world_to_model, options)}});
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "report_node_frames";
    s.version = 1;
    s.options_section = "report";
    s.default_options = {{"node_frames", ReportFigureOptions{}.node_frames}};
    // Keyed on the clicks and the nodes' positions: a radius edit leaves it a cache hit.
    s.inputs = {{"scan", artifact_type<Scan>()},
                {"annotations", artifact_type<Annotations>(), "clicks"},
                {"skeleton", artifact_type<Skeleton3d>(), "nodes"}};
    s.output_type = artifact_type<ReportFigures>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      return figures_result(ReportFigures{{render_node_frames(in.value<Scan>("scan"), in.value<Annotations>("annotations"),
                                                              in.value<Skeleton3d>("skeleton"), figure_options(o))}});
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "report_test_poses";
    s.version = 2;  // 2: the views turned to the toy's front
    s.options_section = "report";
    s.default_options = image_size;
    s.inputs = {{"rig", artifact_type<Rig>()}};
    s.output_type = artifact_type<ReportFigures>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      const Rig& rig = in.value<Rig>("rig");
      ReportFigureOptions options = figure_options(o);
      options.yaw = toy_facing_yaw(rig.joints);
      return figures_result(ReportFigures{{render_test_poses(rig, options)}});
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "report_texture_views";
    s.version = 1;
    s.options_section = "report";
    s.default_options = {{"image_size", ReportFigureOptions{}.image_size}, {"texture_frames", 9}};
    s.inputs = {{"scan", artifact_type<Scan>()}, {"rig", artifact_type<Rig>()}, {"frame", artifact_type<ModelFrame>()}};
    s.output_type = artifact_type<ReportFigures>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      JsonRef j(o, "config", "/report");
      const size_t frames = size_t(j["texture_frames"].integer_in(1, 100000));
      const ModelFrame& frame = in.value<ModelFrame>("frame");
      // The texture stage's default depth tolerance: 2 voxels.
      TextureReport report = render_texture_views(in.value<Scan>("scan"), in.value<Rig>("rig"), frame.world_to_model,
                                                  2 * frame.grid.voxel_size, frames, figure_options(o));
      ReportFigures figures{{std::move(report.section)}};
      nlohmann::json counts = figure_counts(figures);
      counts["frames_measured"] = report.frames_measured;
      counts["photo_pixels"] = report.error.pixels;
      counts["color_error_vertex"] = report.error.vertex;
      if (!in.value<Rig>("rig").texture.empty()) counts["color_error_texture"] = report.error.textured;
      return StageResult{make_artifact(std::move(figures)), counts};
    };
    registry.add(std::move(s));
  }
  {
    // The sections in page order, for report.html.
    Stage s;
    s.name = "join_report_figures";
    s.version = 2;  // 2: the texture section
    s.inputs = {{"mesh_views", artifact_type<ReportFigures>()},
                {"removed_voxels", artifact_type<ReportFigures>()},
                {"node_frames", artifact_type<ReportFigures>()},
                {"test_poses", artifact_type<ReportFigures>()},
                {"texture_views", artifact_type<ReportFigures>()}};
    s.output_type = artifact_type<ReportFigures>();
    s.run = [](const StageInputs& in, const nlohmann::json&, const std::string&, const StageContext&) {
      ReportFigures all;
      for (const char* part : {"mesh_views", "removed_voxels", "node_frames", "test_poses", "texture_views"})
        for (const ReportSection& section : in.value<ReportFigures>(part).sections) all.sections.push_back(section);
      return figures_result(std::move(all));
    };
    registry.add(std::move(s));
  }
}

}  // namespace skelseg
