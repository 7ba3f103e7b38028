// Report section 1, "Mesh coloured by bone": the separated mesh from the front, the side
// (the toy's left) and the top, coloured by bone, and a legend of the bone colours.
//
// In : the mesh (model frame, m; bones and normals as mesh_with_cuts and vertex_normals
//      leave them), the skeleton tree (bone names for the legend), options.image_size.
// Out: one ReportSection of four PNG figures; deterministic for any thread count.
#pragma once

#include "skelseg/core/mesh.h"
#include "skelseg/core/skeleton.h"
#include "skelseg/report/report_figure_options.h"
#include "skelseg/report/report_html.h"

namespace skelseg {

ReportSection render_mesh_views(const Mesh& mesh, const SkeletonTree& tree, const ReportFigureOptions& options = {});

}  // namespace skelseg
