// Turns a rendered view's true depth into a sensor's 16-bit depth image.
//
// In : the true depth (m) and incidence of a RenderedView, a stream key (seed and
//      frame), the options below.
// Out: CV_16UC1 depth in millimetres (depth_scale 1000), 0 = no data.
// With noise: z += N(0, sigma), sigma = sigma_at_half_m * (z / 0.5 m)^2 (1 mm at
// 0.5 m by default, as structured-light sensors grow with z^2); pixels seen at
// grazing incidence drop out (always when |cos| < dropout_cos_always, with a
// probability falling linearly to 0 at dropout_cos_start); a fraction
// outlier_fraction of valid pixels jumps by +-(outlier_min..outlier_max) m.
// Always: rounding to whole millimetres. Per-pixel random streams make the
// result independent of the thread count.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "skelseg/synth/render_depth.h"

namespace skelseg {

struct DepthNoiseOptions {
  bool enabled = true;               // false: exact depth, only the 1 mm quantisation
  double sigma_at_half_m = 0.001;    // m, standard deviation at z = 0.5 m
  double dropout_cos_always = 0.10;  // |cos incidence| below this: no data (about 84 deg)
  double dropout_cos_start = 0.25;   // |cos incidence| below this: may drop out (about 75 deg)
  double outlier_fraction = 0.0005;  // of valid pixels
  double outlier_min = 0.02, outlier_max = 0.10;  // m, size of an outlier's jump
};

cv::Mat depth_noise(const RenderedView& view, const DepthNoiseOptions& options, uint64_t key);

}  // namespace skelseg
