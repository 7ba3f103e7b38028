#include "skelseg/capture/read_calibration.h"

#include <nlohmann/json.hpp>

#include "skelseg/core/json_reader.h"
#include "skelseg/io/read_intrinsics.h"

namespace skelseg {

Calibration read_calibration(const std::filesystem::path& file) {
  const nlohmann::json doc = read_json_file(file);
  const JsonRef j(doc, file.string());
  if (!j.is_object()) j.fail("expected a JSON object (a skelseg-calibration/1 file)");
  j.only_keys({"format", "color_intrinsics", "depth_intrinsics", "depth_to_color"});
  if (j["format"].string() != "skelseg-calibration/1") {
    j["format"].fail("expected \"skelseg-calibration/1\", got " + describe_json(j["format"].value()));
  }
  Calibration c;
  c.color = read_intrinsics(j["color_intrinsics"]);
  if (j.has("depth_intrinsics") != j.has("depth_to_color")) {
    j.fail("give depth_intrinsics and depth_to_color together (unregistered depth), or neither (registered)");
  }
  if (j.has("depth_intrinsics")) {
    c.depth = read_intrinsics(j["depth_intrinsics"]);
    if (c.depth->has_distortion()) j["depth_intrinsics"]["distortion"].fail("depth images are not undistorted: give none");
    c.depth_to_color = j["depth_to_color"].rigid_transform();
  }
  return c;
}

}  // namespace skelseg
