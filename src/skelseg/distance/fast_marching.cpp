#include "skelseg/distance/fast_marching.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skelseg {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A binary min-heap of (distance, id) with an id -> heap slot map for decrease-key.
class FrontHeap {
 public:
  explicit FrontHeap(int32_t n) : slot_(n, -1) { items_.reserve(1024); }
  bool empty() const { return items_.empty(); }
  bool contains(int32_t id) const { return slot_[id] >= 0; }

  // Inserts id or lowers its key (never raises it).
  void push_or_decrease(int32_t id, float d) {
    int32_t pos = slot_[id];
    if (pos < 0) {
      pos = static_cast<int32_t>(items_.size());
      items_.push_back({d, id});
    } else {
      if (!(d < items_[pos].d)) return;
      items_[pos].d = d;
    }
    sift_up(pos, items_[pos]);
  }

  // Removes and returns the smallest item.
  void pop(int32_t& id, float& d) {
    const Item top = items_[0];
    id = top.id;
    d = top.d;
    slot_[id] = -1;
    const Item last = items_.back();
    items_.pop_back();
    if (!items_.empty()) sift_down(0, last);
  }

 private:
  struct Item {
    float d;
    int32_t id;
  };
  static bool less(const Item& x, const Item& y) {
    return x.d < y.d || (x.d == y.d && x.id < y.id);
  }
  void place(int32_t pos, const Item& it) {
    items_[pos] = it;
    slot_[it.id] = pos;
  }
  void sift_up(int32_t pos, const Item it) {
    while (pos > 0) {
      const int32_t parent = (pos - 1) >> 1;
      if (!less(it, items_[parent])) break;
      place(pos, items_[parent]);
      pos = parent;
    }
    place(pos, it);
  }
  void sift_down(int32_t pos, const Item it) {
    const int32_t n = static_cast<int32_t>(items_.size());
    for (;;) {
      int32_t child = 2 * pos + 1;
      if (child >= n) break;
      if (child + 1 < n && less(items_[child + 1], items_[child])) ++child;
      if (!less(items_[child], it)) break;
      place(pos, items_[child]);
      pos = child;
    }
    place(pos, it);
  }

  std::vector<Item> items_;
  std::vector<int32_t> slot_;
};

// The upwind solution at a voxel from its three axis minima (any order), grid step h.
inline float solve_eikonal(float a, float b, float c, float h) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  float t = a + h;
  if (t <= b) return t;
  const float ab = a - b;
  t = 0.5f * (a + b + std::sqrt(2.0f * h * h - ab * ab));  // b - a < h here: disc > 0
  if (t <= c) return t;
  const float s = a + b + c;
  const float disc = s * s - 3.0f * (a * a + b * b + c * c - h * h);
  if (disc < 0) return t;  // rounding only: keep the 2D value
  return (s + std::sqrt(disc)) * (1.0f / 3.0f);
}

}  // namespace

void fast_marching(const SolidIndex& index, double voxel_size, const std::vector<int32_t>& seeds,
                   std::vector<float>& distance, const FastMarchingOptions& options) {
  const int32_t n = index.size();
  for (const int32_t s : seeds)
    if (s < 0 || s >= n)
      throw std::invalid_argument("fast_marching: seed " + std::to_string(s) +
                                  " is not a solid voxel id (solid has " + std::to_string(n) + ")");
  const float h = static_cast<float>(voxel_size);

  // known[s] holds finalised distances only (+inf otherwise); slot n is a sentinel for
  // "no neighbour", so the update reads six values without testing for obstacles.
  std::vector<float> known(size_t(n) + 1, kInf);
  FrontHeap heap(n);
  for (const int32_t s : seeds) heap.push_or_decrease(s, 0.0f);

  const auto* nbs = index.neighbours.data();
  float* kd = known.data();
  auto at = [&](int32_t id) { return kd[id < 0 ? n : id]; };
  while (!heap.empty()) {
    int32_t v;
    float dv;
    heap.pop(v, dv);
    if (dv > options.max_distance) break;
    kd[v] = dv;
    const auto& nv = nbs[v];
    for (int dir = 0; dir < 6; ++dir) {
      const int32_t u = nv[dir];
      if (u < 0 || kd[u] != kInf) continue;
      const auto& nu = nbs[u];
      const float a = std::min(at(nu[0]), at(nu[1]));
      const float b = std::min(at(nu[2]), at(nu[3]));
      const float c = std::min(at(nu[4]), at(nu[5]));
      heap.push_or_decrease(u, solve_eikonal(a, b, c, h));
    }
  }
  distance.assign(known.begin(), known.end() - 1);
}

}  // namespace skelseg
