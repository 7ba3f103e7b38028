// Before/after pictures of one scan for the regression page: the baseline's rig and the
// new one, rendered by the project's software rasteriser (render/render_mesh.h) with
// one shared scale and placement, so a shift shows as a shift.
//
// In : the baseline and the new rig (model frame, m), the distance (mm) that saturates
//   the difference colouring (the surface_p95_mm threshold, say), the image size (px).
// Out: per view (front, side, top) three PNGs: the baseline and the new mesh, vertices
//   coloured by their dominant joint (the same joint name gets the same colour in both;
//   bone_palette colours, indexed by the baseline's joint order, then the new-only
//   joints), and the new mesh coloured by each vertex's distance to the baseline's
//   surface (white 0 -> red at `saturate_mm` and beyond). Deterministic.
#pragma once

#include <string>
#include <vector>

#include "skelseg/core/rig.h"

namespace skelseg {

struct BeforeAfterView {
  std::string view;          // "front", "side", "top"
  std::string baseline_png;  // PNG bytes
  std::string new_png;
  std::string difference_png;
};

std::vector<BeforeAfterView> render_before_after(const Rig& baseline, const Rig& now, double saturate_mm,
                                                 int image_size = 320);

}  // namespace skelseg
