#include "skelseg/report/render_report_figures.h"

#include <tbb/parallel_invoke.h>

#include "skelseg/report/render_mesh_views.h"
#include "skelseg/report/render_node_frames.h"
#include "skelseg/report/render_removed_voxels.h"
#include "skelseg/report/render_test_poses.h"

namespace skelseg {

std::vector<ReportSection> render_report_figures(const ReportFigureInputs& in, const ReportFigureOptions& options) {
  std::vector<ReportSection> sections(4);
  const Mesh& mesh = in.rig.mesh;
  tbb::parallel_invoke(
      [&] { sections[0] = render_mesh_views(mesh, in.skeleton.tree, options); },
      [&] {
        sections[1] = render_removed_voxels(mesh, in.clean, in.colors, in.index, in.segmentation, in.world_to_model,
                                            options);
      },
      [&] { sections[2] = render_node_frames(in.scan, in.annotations, in.skeleton, options); },
      [&] { sections[3] = render_test_poses(in.rig, options); });
  return sections;
}

}  // namespace skelseg
