// The report's pictures as stages, so they are cached like any other result and a job
// that changes nothing renders nothing. Each section is its own stage, keyed on what it
// reads, so it starts as soon as its inputs exist and an edit re-renders only the
// sections it changes (a radius edit leaves the node frames alone).
//
//   report_node_frames     (scan, annotations [key: clicks], skeleton [key: nodes])
//   report_mesh_views      (mesh, skeleton [key: tree])
//   report_removed_voxels  (mesh, clean, colors, index, segment, frame)
//   report_test_poses      (rig)
//   report_texture_views   (scan, rig [textured], frame): photo | texture | vertex colours
//                          from the scan's cameras, measured (render_texture_views.h);
//                          counts color_error_texture, color_error_vertex, photo_pixels
//                          -> ReportFigures of one section each (render_node_frames.h, ...)
//   join_report_figures    (mesh_views, removed_voxels, node_frames, test_poses, texture_views)
//                          -> ReportFigures: the five in page order, for report.html
// (The one stage that rendered all four sections at once, report_figures, was run by no
// shipped pipeline and was removed in issue 26 item 6: a pipeline naming it is refused.)
//     options section "report": image_size (all but node frames), node_frames,
//     texture_frames (9: the frames the texture section measures).
#pragma once

#include <vector>

#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"
#include "skelseg/report/report_html.h"

namespace skelseg {

struct ReportFigures {
  std::vector<ReportSection> sections;
};

template <>
struct ArtifactTraits<ReportFigures> {
  static constexpr const char* type = "report_figures";
  static std::string serialize(const ReportFigures& figures);
  static ReportFigures deserialize(const std::string& bytes);
};

void register_report_stages(StageRegistry& registry);

}  // namespace skelseg
