#include "skelseg/distance/fast_marching.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skelseg {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The front: an untidy priority queue (Yatziv, Bartesaghi and Sapiro, "O(N)
// implementation of the fast marching algorithm", J. Comput. Phys. 2006). Tentative
// distances are sorted into buckets kBucketsPerStep to a grid step h, and the voxels of
// the lowest non-empty bucket are finalised in any (deterministic: last in, first out)
// order. A voxel may so be finalised before one up to h / kBucketsPerStep nearer, which
// errs by about that much: measured at most 0.0016 voxel (mean 3e-5) against the exact
// order on the 266k-voxel humanoid, and the tests hold it to a hundredth of a voxel. Every
// operation is O(1): no heap sift, and no log factor when the grid grows.
// The buckets are a ring: every key lies within one step h of the voxel just finalised
// (an upwind solution exceeds its smallest neighbour by at most h), so 4 x
// kBucketsPerStep buckets never wrap onto live keys.
// Each solid voxel has one 20-byte record: its slot in its bucket (kFar before the front
// reaches it, kFinal after), its smallest final neighbour along each axis (what the upwind
// update needs, gathered as neighbours finalise instead of re-read through the neighbour
// table) and its tentative distance. Its bucket is not stored: while the voxel is queued,
// the lowest bucket cannot pass it, so bucket_of(tentative) finds it again.
// History (bench_fast_marching): a 4-ary heap with decrease-key, exact order, took 20-30%
// longer at 128^3; at 256^3, where the fields are memory-bound, the two are within noise
// (session 11, bench/README.md); without decrease-key it popped three times as
// often; a radix heap with lazy deletion was 1.7x slower; exact order within 1/1000-step
// buckets (a linear scan for the least key) grew slower with the front, 1.7x at 256^3.
constexpr int32_t kFar = -1;
constexpr int32_t kFinal = -2;

struct VoxelState {
  int32_t slot;
  std::array<float, 3> minima;
  float tentative;
};

class FrontBuckets {
 public:
  static constexpr uint64_t kBucketsPerStep = 64;

  FrontBuckets(VoxelState* state, float h)
      : state_(state), buckets_per_metre_(double(kBucketsPerStep) / double(h)) {}
  bool empty() const { return size_ == 0; }

  // Queues voxel id (kFar) at distance d.
  void push(int32_t id, float d) {
    VoxelState& s = state_[id];
    s.tentative = d;
    append(id, s, bucket_of(d));
    ++size_;
  }
  // Lowers the queued voxel id's distance to d.
  void decrease(int32_t id, float d) {
    VoxelState& s = state_[id];
    const uint32_t from = bucket_of(s.tentative), to = bucket_of(d);
    s.tentative = d;
    if (from == to) return;
    std::vector<int32_t>& old = ring_[from];
    const int32_t moved = old.back();
    old[size_t(s.slot)] = moved;
    state_[moved].slot = s.slot;
    old.pop_back();
    append(id, s, to);
  }
  // Removes and returns a voxel of the lowest non-empty bucket (the front must not be empty).
  int32_t pop() {
    while (ring_[lowest_ & kMask].empty()) ++lowest_;
    std::vector<int32_t>& b = ring_[lowest_ & kMask];
    const int32_t id = b.back();
    b.pop_back();
    --size_;
    return id;
  }

 private:
  static constexpr uint64_t kRing = 4 * kBucketsPerStep;
  static constexpr uint64_t kMask = kRing - 1;

  // A key below the lowest bucket (rounding in the upwind solve) joins the lowest.
  uint32_t bucket_of(float d) const {
    return uint32_t(std::max<uint64_t>(lowest_, uint64_t(double(d) * buckets_per_metre_)) & kMask);
  }
  void append(int32_t id, VoxelState& s, uint32_t bucket) {
    std::vector<int32_t>& to = ring_[bucket];
    s.slot = int32_t(to.size());
    to.push_back(id);
  }

  VoxelState* state_;
  double buckets_per_metre_;
  std::array<std::vector<int32_t>, kRing> ring_;
  uint64_t lowest_ = 0;  // absolute index of the lowest bucket that may hold voxels
  size_t size_ = 0;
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
  std::vector<VoxelState> states(static_cast<size_t>(n), VoxelState{kFar, {kInf, kInf, kInf}, kInf});
  VoxelState* state = states.data();
  float* out = distance.data();
  FrontBuckets front(state, h);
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
      const float t = solve_eikonal(su.minima[0], su.minima[1], su.minima[2], h);
      if (su.slot == kFar) {
        front.push(u, t);
      } else if (t < su.tentative) {
        front.decrease(u, t);
      }
    }
  };

  // The seeds (distance 0) are finalised first, in id order, without going through the
  // front (a bone's seeds can be 40% of the solid). Marking them all final first only
  // skips the updates of seeds not yet finalised, which could never lower them below 0.
  std::vector<int32_t> order(seeds);
  std::sort(order.begin(), order.end());
  order.erase(std::unique(order.begin(), order.end()), order.end());
  for (const int32_t s : order) state[s].slot = kFinal;
  for (const int32_t s : order) finalise(s, 0.0f);

  while (!front.empty()) {
    const int32_t v = front.pop();
    const float dv = state[v].tentative;
    if (dv > options.max_distance) {
      // Not finalised and never updated again: it stays +infinity. The rest of the front
      // drains without spreading (its voxels are beyond the limit too, or within one
      // bucket of it).
      state[v].slot = kFinal;
      continue;
    }
    finalise(v, dv);
  }
}

}  // namespace skelseg
