// The intrinsics object of skelseg-scan/1 (FORMATS.md section 1), as scan.json and the
// capture's calibration files (skelseg-calibration/1) hold it.
//
// In : the object: width, height (px, 1..65536), fx, fy (px, > 0), cx, cy (px), and
//      optionally distortion: 5 numbers k1 k2 p1 p2 k3, or 4 (k3 = 0).
// Out: Intrinsics. Any other key, a missing field or a bad value is an InputError naming
//      the file and the field (JSON pointer).
#pragma once

#include "skelseg/core/camera.h"
#include "skelseg/core/json_reader.h"

namespace skelseg {

Intrinsics read_intrinsics(const JsonRef& j);

}  // namespace skelseg
