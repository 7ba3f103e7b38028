// Shelf packing of rectangles into a square atlas: sorted by height (tallest first),
// placed left to right in rows ("shelves"), a new shelf when a row is full.
//
// In : sizes (width, height) in texels, the atlas edge in texels.
// Out: the top-left corner of each rectangle (parallel to sizes), or nullopt when they
//      do not fit. Rectangles never overlap and lie inside [0, atlas)^2. Deterministic
//      (ties in height keep the input order).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace skelseg {

std::optional<std::vector<Eigen::Vector2i>> pack_rectangles(const std::vector<Eigen::Vector2i>& sizes, int atlas);

}  // namespace skelseg
