#include "skelseg/texture/pack_rectangles.h"

#include <algorithm>
#include <numeric>

namespace skelseg {

std::optional<std::vector<Eigen::Vector2i>> pack_rectangles(const std::vector<Eigen::Vector2i>& sizes, int atlas) {
  std::vector<size_t> order(sizes.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return sizes[a].y() > sizes[b].y(); });
  std::vector<Eigen::Vector2i> corner(sizes.size(), Eigen::Vector2i::Zero());
  int x = 0, y = 0, shelf = 0;
  for (size_t i : order) {
    const Eigen::Vector2i s = sizes[i];
    if (s.x() > atlas || s.y() > atlas || s.x() < 0 || s.y() < 0) return std::nullopt;
    if (x + s.x() > atlas) {  // the row is full: a new shelf under the tallest of this one
      y += shelf;
      x = 0;
      shelf = 0;
    }
    if (y + s.y() > atlas) return std::nullopt;
    corner[i] = Eigen::Vector2i(x, y);
    x += s.x();
    shelf = std::max(shelf, s.y());
  }
  return corner;
}

}  // namespace skelseg
