// Checks that a Rig is whole and consistent before a writer turns it into a file, so a
// bad rig is a clear error rather than a file the readers reject.
//
// In: the rig and the name of the file being written (errors name it).
// Checks: a non-empty mesh (vertices and triangles); normals, colours and skin arrays
// parallel to positions; finite positions; finite, non-zero normals; triangle indices
// in range; at least one joint, names non-empty and unique, parents before children,
// exactly one root (a skin needs a common root); skin joints in range, weights finite,
// >= 0, summing to 1 within 1e-3; with a texture, one UV triple per triangle, each in
// [0, 1], and a non-empty atlas.
// Errors: InputError(file, field, message), field naming the element, e.g.
// "skin/weights/12" or "joints/3/parent".
#pragma once

#include <string>

#include "skelseg/core/rig.h"

namespace skelseg {

void check_rig_for_export(const Rig& rig, const std::string& file);

}  // namespace skelseg
