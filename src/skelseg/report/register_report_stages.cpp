#include "skelseg/report/register_report_stages.h"

#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/report/render_report_figures.h"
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

void register_report_stages(StageRegistry& registry) {
  registry.add_type<ReportFigures>();
  Stage s;
  s.name = "report_figures";
  s.version = 2;  // 2: removed voxels from surface_colors, not the whole TSDF (same pictures)
  s.options_section = "report";
  s.default_options = {{"image_size", ReportFigureOptions{}.image_size},
                       {"node_frames", ReportFigureOptions{}.node_frames}};
  s.inputs = {{"rig", artifact_type<Rig>()},           {"clean", artifact_type<CleanVolume>()},
              {"colors", artifact_type<SurfaceColors>()}, {"index", artifact_type<SolidIndex>()},
              {"segment", artifact_type<Segmentation>()}, {"scan", artifact_type<Scan>()},
              {"annotations", artifact_type<Annotations>()}, {"skeleton", artifact_type<Skeleton3d>()},
              {"frame", artifact_type<ModelFrame>()}};
  s.output_type = artifact_type<ReportFigures>();
  s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
    JsonRef j(o, "config", "/report");
    ReportFigureOptions options;
    options.image_size = int(j["image_size"].integer_in(64, 4096));
    options.node_frames = int(j["node_frames"].integer_in(0, 64));
    const ReportFigureInputs inputs{in.value<Rig>("rig"),           in.value<CleanVolume>("clean"),
                                    in.value<SurfaceColors>("colors"), in.value<SolidIndex>("index"),
                                    in.value<Segmentation>("segment"), in.value<Scan>("scan"),
                                    in.value<Annotations>("annotations"), in.value<Skeleton3d>("skeleton"),
                                    in.value<ModelFrame>("frame").world_to_model};
    ReportFigures figures{render_report_figures(inputs, options)};
    size_t images = 0, bytes = 0;
    for (const auto& sec : figures.sections)
      for (const auto& f : sec.figures) ++images, bytes += f.png.size();
    nlohmann::json counts = {{"images", images}, {"png_bytes", bytes}};
    return StageResult{make_artifact(std::move(figures)), counts};
  };
  registry.add(std::move(s));
}

}  // namespace skelseg
