// The report's pictures as a stage, so they are cached like any other result and a job
// that changes nothing renders nothing.
//
//   report_figures  (rig, clean, fuse, index, segment, scan, annotations, skeleton, frame)
//                   -> ReportFigures (render_report_figures.h)
//     options section "report": image_size, node_frames.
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
