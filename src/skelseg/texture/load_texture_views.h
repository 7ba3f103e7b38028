// The scan's colour frames as TextureViews (texture_view.h): photos and depth maps read
// (in parallel, TBB), poses mapped to the mesh's model frame, sharpness measured.
//
// In : the scan, world -> model transform, at most max_frames (>= 1).
// Out: one view per chosen frame: of the frames with a colour image, max_frames evenly
//      spread over the scan's order (all of them when there are fewer); empty when no
//      frame has colour. frame_index (optional) receives each view's frame in the scan.
//      Sharpness: sqrt of the photo's Laplacian variance over the sharpest chosen
//      photo's, at least 0.05 (1 for every frame when all are flat).
// Errors: the InputErrors of load_color / load_depth (a missing or bad image, named).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "skelseg/core/scan.h"
#include "skelseg/texture/texture_view.h"

namespace skelseg {

std::vector<TextureView> load_texture_views(const Scan& scan, const Eigen::Isometry3d& world_to_model, size_t max_frames,
                                            std::vector<size_t>* frame_index = nullptr);

}  // namespace skelseg
