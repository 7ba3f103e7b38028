#include "skelseg/io/read_intrinsics.h"

namespace skelseg {

Intrinsics read_intrinsics(const JsonRef& j) {
  j.only_keys({"width", "height", "fx", "fy", "cx", "cy", "distortion"});
  Intrinsics k;
  k.width = static_cast<int>(j["width"].integer_in(1, 1 << 16));
  k.height = static_cast<int>(j["height"].integer_in(1, 1 << 16));
  k.fx = j["fx"].positive();
  k.fy = j["fy"].positive();
  k.cx = j["cx"].number();
  k.cy = j["cy"].number();
  if (j.has("distortion")) {
    JsonRef d = j["distortion"];
    if (!d.is_array() || (d.size() != 4 && d.size() != 5)) {
      d.fail("expected 5 numbers k1 k2 p1 p2 k3 (or 4, k3 = 0), got " + describe_json(d.value()));
    }
    k.distortion = d.numbers();
    if (k.distortion.size() == 4) k.distortion.push_back(0.0);
  }
  return k;
}

}  // namespace skelseg
