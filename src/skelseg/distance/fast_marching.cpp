#include "skelseg/distance/fast_marching.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace skelseg {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A heap entry packs (distance, solid id) into one integer whose order is the
// lexicographic order of the pair: the bits of a non-negative float order like the float
// itself, so one unsigned compare replaces the float compare plus the id tie-break.
inline uint64_t key_of(float d, int32_t id) {
  uint32_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  return (uint64_t(bits) << 32) | uint32_t(id);
}
inline int32_t id_of(uint64_t key) { return int32_t(uint32_t(key)); }
inline float distance_of(uint64_t key) {
  const uint32_t bits = uint32_t(key >> 32);
  float d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// The front's voxels: a 4-ary min-heap of keys with decrease-key. Each solid voxel has a
// 16-byte record: its heap slot (kFar before the front reaches it, kFinal after) and its
// smallest final neighbour along each axis, what the upwind update needs, gathered as
// neighbours finalise instead of re-read through the neighbour table (a cache miss per
// neighbour). Slot and minima are read together when a neighbour finalises; the heap
// itself moves only 8-byte keys. (Session 11: the minima had lived beside the keys in the
// heap, moved with them on every sift; this layout is about 5% faster at 128^3.)
// Four children per level halve the depth of a binary heap and sit side by side.
// Tried and dropped (bench_fast_marching, same run): a heap without decrease-key, pushing
// a lowered voxel again, popped three times as often (a voxel is lowered about three
// times as its neighbours finalise); a radix heap the same way, 1.7x slower; a bucket
// ring 1/1000 voxel wide (every key lies within one voxel step h of the last popped),
// even at 128^3 and 1.7x slower at 256^3 (a bucket's linear scan grows with the front).
constexpr int32_t kFar = -1;
constexpr int32_t kFinal = -2;
using AxisMinima = std::array<float, 3>;
struct VoxelState {
  int32_t slot;
  AxisMinima minima;
};

class FrontHeap {
 public:
  explicit FrontHeap(VoxelState* state) : state_(state) { keys_.reserve(4096); }
  bool empty() const { return keys_.empty(); }
  uint64_t key_at(int32_t slot) const { return keys_[size_t(slot)]; }

  void push(uint64_t key) {
    keys_.push_back(key);
    sift_up(keys_.size() - 1, key);
  }
  // Lowers the key at `slot` (the new key must be smaller).
  void decrease(int32_t slot, uint64_t key) { sift_up(size_t(slot), key); }

  uint64_t pop(int32_t& next) {
    const uint64_t top = keys_[0];
    const uint64_t last = keys_.back();
    keys_.pop_back();
    const size_t n = keys_.size();
    next = -1;
    if (n == 0) return top;
    const uint64_t* a = keys_.data();
    size_t pos = 0;
    for (;;) {
      const size_t first = 4 * pos + 1;
      if (first >= n) break;
      size_t best = first;
      if (first + 3 < n) {  // all four children: branch-free selection
        best = a[first + 1] < a[best] ? first + 1 : best;
        best = a[first + 2] < a[best] ? first + 2 : best;
        best = a[first + 3] < a[best] ? first + 3 : best;
      } else {
        for (size_t c = first + 1; c < n; ++c) best = a[c] < a[best] ? c : best;
      }
      if (last <= a[best]) break;
      place(pos, a[best]);
      pos = best;
    }
    place(pos, last);
    next = id_of(keys_[0]);
    return top;
  }

 private:
  void place(size_t pos, uint64_t key) {
    keys_[pos] = key;
    state_[id_of(key)].slot = int32_t(pos);
  }
  void sift_up(size_t pos, uint64_t key) {
    while (pos > 0) {
      const size_t parent = (pos - 1) >> 2;
      if (keys_[parent] <= key) break;
      place(pos, keys_[parent]);
      pos = parent;
    }
    place(pos, key);
  }

  std::vector<uint64_t> keys_;
  VoxelState* state_;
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

  distance.assign(size_t(n), kInf);
  if (0.0f > options.max_distance) return;  // even the seeds lie beyond it
  std::vector<VoxelState> states(static_cast<size_t>(n), VoxelState{kFar, {kInf, kInf, kInf}});
  VoxelState* state = states.data();
  float* out = distance.data();
  FrontHeap heap(state);
  const auto* nbs = index.neighbours.data();
  // Finalises v at distance dv and updates its neighbours on the front.
  auto finalise = [&](int32_t v, float dv) {
    state[v].slot = kFinal;
    out[v] = dv;
    const auto& nv = nbs[v];
    for (int dir = 0; dir < 6; ++dir) {
      const int32_t u = nv[dir];
      if (u < 0) continue;
      VoxelState& su = state[u];
      if (su.slot == kFinal) continue;
      float& along = su.minima[size_t(dir >> 1)];
      if (dv >= along) continue;  // u's other neighbour on this axis is nearer: no change
      along = dv;
      const uint64_t k = key_of(solve_eikonal(su.minima[0], su.minima[1], su.minima[2], h), u);
      if (su.slot == kFar) {
        heap.push(k);
      } else if (k < heap.key_at(su.slot)) {
        heap.decrease(su.slot, k);
      }
    }
  };

  // The seeds (key (0, id)) would pop first, by increasing id, before any positive
  // distance: finalise them so, without sifting them through the heap (a bone's seeds
  // can be 40% of the solid). Marking them all final first only skips the updates of
  // seeds not yet popped, which could never lower them below 0.
  std::vector<int32_t> order(seeds);
  std::sort(order.begin(), order.end());
  order.erase(std::unique(order.begin(), order.end()), order.end());
  for (const int32_t s : order) state[s].slot = kFinal;
  for (const int32_t s : order) finalise(s, 0.0f);

  while (!heap.empty()) {
    int32_t next;
    const uint64_t key = heap.pop(next);
    if (next >= 0) __builtin_prefetch(&nbs[next]);
    const float dv = distance_of(key);
    if (dv > options.max_distance) break;
    finalise(id_of(key), dv);
  }
}

}  // namespace skelseg
