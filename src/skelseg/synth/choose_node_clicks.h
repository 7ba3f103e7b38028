// Node clicks in two views per node, as a person gives them.
//
// In : the model (true node positions, model frame), the cameras (camera_to_model),
//      the intrinsics, the click noise (px, standard deviation per axis, truncated
//      at 3 sigma), a key.
// Out: per node (parallel to model.tree.names), two clicks: the projection of the
//      true node into a front-ish view (azimuth near 25 deg) and a side view
//      (near 115 deg), each where the node projects at least 8% of the width
//      inside the image, plus noise.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/core/annotations.h"
#include "skelseg/core/camera.h"
#include "skelseg/synth/ring_cameras.h"
#include "skelseg/synth/toy_model.h"

namespace skelseg {

std::vector<std::vector<Click>> choose_node_clicks(const ToyModel& model,
                                                   const std::vector<RingCamera>& cameras,
                                                   const Intrinsics& intrinsics, double noise_px,
                                                   uint64_t key);

}  // namespace skelseg
