// Ground clicks a careful person would give in one synthetic frame.
//
// In : the rendered view (what each pixel truly sees), the written depth image
//      (CV_16UC1 mm), the frame index, how many clicks, the click noise (px, the
//      standard deviation per axis, truncated at 3 sigma), a key.
// Out: up to `count` clicks at pixels that truly see the slab's top face: every
//      pixel within the noise's reach (3 sigma * sqrt 2 + 1 px) of the true
//      pixel sees the top face and has depth, so the noisy click does too.
//      Clicks are spread out (at least width/6 px apart).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skelseg/core/annotations.h"
#include "skelseg/synth/render_depth.h"

namespace skelseg {

std::vector<Click> choose_ground_clicks(const RenderedView& view, const cv::Mat& depth_mm, int frame,
                                        int count, double noise_px, uint64_t key);

}  // namespace skelseg
