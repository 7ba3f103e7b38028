#include "skelseg/capture/read_calibration.h"

#include <nlohmann/json.hpp>

#include "skelseg/core/json_reader.h"

namespace skelseg {

namespace {

// The intrinsics object of skelseg-scan/1 (FORMATS.md section 1).
Intrinsics intrinsics_of(const JsonRef& j) {
  j.only_keys({"width", "height", "fx", "fy", "cx", "cy", "distortion"});
  Intrinsics k;
  k.width = static_cast<int>(j["width"].integer_in(1, 1 << 16));
  k.height = static_cast<int>(j["height"].integer_in(1, 1 << 16));
  k.fx = j["fx"].positive();
  k.fy = j["fy"].positive();
  k.cx = j["cx"].number();
  k.cy = j["cy"].number();
  if (j.has("distortion")) {
    const JsonRef d = j["distortion"];
    if (!d.is_array() || d.size() != 5) d.fail("expected 5 numbers k1 k2 p1 p2 k3, got " + describe_json(d.value()));
    k.distortion = d.numbers(5);
  }
  return k;
}

}  // namespace

Calibration read_calibration(const std::filesystem::path& file) {
  const nlohmann::json doc = read_json_file(file);
  const JsonRef j(doc, file.string());
  if (!j.is_object()) j.fail("expected a JSON object (a skelseg-calibration/1 file)");
  j.only_keys({"format", "color_intrinsics", "depth_intrinsics", "depth_to_color"});
  if (j["format"].string() != "skelseg-calibration/1") {
    j["format"].fail("expected \"skelseg-calibration/1\", got " + describe_json(j["format"].value()));
  }
  Calibration c;
  c.color = intrinsics_of(j["color_intrinsics"]);
  if (j.has("depth_intrinsics") != j.has("depth_to_color")) {
    j.fail("give depth_intrinsics and depth_to_color together (unregistered depth), or neither (registered)");
  }
  if (j.has("depth_intrinsics")) {
    c.depth = intrinsics_of(j["depth_intrinsics"]);
    if (c.depth->has_distortion()) j["depth_intrinsics"]["distortion"].fail("depth images are not undistorted: give none");
    c.depth_to_color = j["depth_to_color"].rigid_transform();
  }
  return c;
}

}  // namespace skelseg
