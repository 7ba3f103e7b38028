// Makes one rendered view observe the spurious inner blobs that list its frame,
// as a fusion artefact would: pixels whose ray passes through the toy and meets
// such a blob report the blob's near side instead of the toy's surface.
//
// In : a RenderedView (true depth, camera z in m), the blobs (model frame, see
//      choose_artifact_blobs.h), the intrinsics (pinhole) and camera_to_model of the
//      view, its frame index.
// Out: view.depth changed in place for those pixels (hit, incidence and colour are
//      kept: the colour camera still sees the real surface). A view whose frame no
//      blob lists is untouched. Returns the number of pixels changed.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "skelseg/core/camera.h"
#include "skelseg/synth/choose_artifact_blobs.h"
#include "skelseg/synth/render_depth.h"

namespace skelseg {

size_t inject_artifact_depth(RenderedView& view, const std::vector<ArtifactBlob>& blobs,
                             const Intrinsics& intrinsics,
                             const Eigen::Isometry3d& camera_to_model, int frame);

}  // namespace skelseg
