#include "skelseg/synth/depth_noise.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "skelseg/synth/synth_random.h"

namespace skelseg {

cv::Mat depth_noise(const RenderedView& view, const DepthNoiseOptions& o, uint64_t key) {
  cv::Mat out(view.height, view.width, CV_16UC1, cv::Scalar(0));
  tbb::parallel_for(tbb::blocked_range<int>(0, view.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* row = out.ptr<uint16_t>(y);
      for (int x = 0; x < view.width; ++x) {
        const size_t i = static_cast<size_t>(y) * view.width + x;
        double z = view.depth[i];
        if (z <= 0) continue;
        if (o.enabled) {
          SynthRng rng(mix64(key ^ mix64(i)));
          const double c = view.cos_incidence[i];
          if (c < o.dropout_cos_always) continue;
          if (c < o.dropout_cos_start &&
              rng.uniform() < (o.dropout_cos_start - c) / (o.dropout_cos_start - o.dropout_cos_always))
            continue;
          const double q = z / 0.5;
          z += o.sigma_at_half_m * q * q * rng.normal();
          if (rng.uniform() < o.outlier_fraction) {
            const double jump = rng.uniform(o.outlier_min, o.outlier_max);
            z += rng.uniform() < 0.5 ? -jump : jump;
          }
        }
        const long mm = std::lround(z * 1000.0);
        if (mm > 0 && mm <= 65535) row[x] = static_cast<uint16_t>(mm);
      }
    }
  });
  return out;
}

}  // namespace skelseg
