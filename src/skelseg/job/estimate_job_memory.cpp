#include "skelseg/job/estimate_job_memory.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace skelseg {

namespace {
constexpr uint64_t kProcessBytes = 140'000'000;
constexpr uint64_t kBytesPerVoxel = 44;
constexpr uint64_t kFramesInFlight = 6;
constexpr uint64_t kBytesPerPixel = 6;  // per image: depth, or colour
constexpr uint64_t kBytesPerFrameRecord = 4'000;
constexpr uint64_t kBytesPerNode = 4'000;

uint64_t pixels(const Intrinsics& k) {
  return static_cast<uint64_t>(std::max(k.width, 0)) * static_cast<uint64_t>(std::max(k.height, 0));
}
}  // namespace

JobMemoryEstimate estimate_job_memory(const Scan& scan, const Annotations& annotations,
                                      const Pipeline& pipeline, const StageOptions& options,
                                      const std::string& config_file) {
  JobMemoryEstimate e;
  e.process_bytes = kProcessBytes;
  // The largest volume any stage builds: its `volume` options, or the scan's hint.
  for (const PipelineNode& node : pipeline.nodes) {
    const nlohmann::json& o = options_for(options, *node.stage);
    if (!o.is_object() || !o.contains("volume") || !o["volume"].is_object()) continue;
    const nlohmann::json& v = o["volume"];
    int resolution = 0;
    std::string file, field, text;
    if (v.value("use_scan_hint", false) && scan.volume) {
      resolution = scan.volume->resolution;
      text = std::to_string(resolution);
      file = scan.description.string();
      field = "/volume/resolution";
    } else if (v.contains("resolution") && v["resolution"].is_number()) {
      // Any number the stage's range check takes (2048 or 2048.0), read wide and clamped: a
      // value beyond int's range must estimate huge, not wrap (the stage names the field later).
      const nlohmann::json& r = v["resolution"];
      const double wide = r.is_number_unsigned() ? double(r.get<uint64_t>())
                          : r.is_number_integer() ? double(r.get<int64_t>())
                                                  : r.get<double>();
      resolution = std::isfinite(wide) ? static_cast<int>(std::clamp(std::floor(wide), 0.0, double(INT32_MAX))) : 0;
      // As written, but a whole-number float (2048.0) reads as the integer it means.
      text = r.is_number_float() && std::isfinite(wide) && wide == std::floor(wide) && std::abs(wide) < 1e18
                 ? std::to_string(static_cast<long long>(wide))
                 : r.dump();
      file = config_file;
      field = "/" + node.stage->options_section + "/volume/resolution";
    }
    if (resolution > e.resolution) {
      e.resolution = resolution;
      e.resolution_file = file;
      e.resolution_field = field;
      e.resolution_text = text;
    }
  }
  const uint64_t n = static_cast<uint64_t>(std::max(e.resolution, 0));
  // Saturating: a resolution near int's limit must not wrap the product to a small size.
  const long double volume = static_cast<long double>(n) * n * n * kBytesPerVoxel;
  e.volume_bytes = volume >= static_cast<long double>(UINT64_MAX) ? UINT64_MAX : static_cast<uint64_t>(volume);
  e.frame_bytes = kFramesInFlight * kBytesPerPixel * (pixels(scan.depth_intrinsics) + pixels(scan.color_intrinsics)) +
                  static_cast<uint64_t>(scan.frames.size()) * kBytesPerFrameRecord;
  e.skeleton_bytes = static_cast<uint64_t>(annotations.nodes.size()) * kBytesPerNode;
  return e;
}

}  // namespace skelseg
