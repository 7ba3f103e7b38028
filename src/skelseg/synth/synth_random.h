// Counter-based random numbers for the synthetic scans.
//
// In : a 64-bit key (seed mixed with stream ids: frame, pixel, ...).
// Out: uniform doubles in [0,1), standard normals, integers.
// Why our own: std:: distributions differ between standard libraries, and a
// counter-based stream lets every pixel draw its own numbers, so results are
// byte-identical whatever the thread count.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace skelseg {

// SplitMix64's finaliser: a good 64-bit mixing function.
inline uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A key for one stream: the seed and any number of stream ids.
inline uint64_t stream_key(uint64_t seed, std::initializer_list<uint64_t> ids) {
  uint64_t k = mix64(seed);
  for (uint64_t id : ids) k = mix64(k ^ mix64(id + 0x632BE59BD9B4E019ull));
  return k;
}

class SynthRng {
 public:
  explicit SynthRng(uint64_t key) : key_(key) {}
  uint64_t next() { return mix64(key_ + 0xD1B54A32D192ED03ull * ++counter_); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0,1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // 1 + amount * u, u uniform in [-1,1): a relative jitter.
  double jitter(double amount) { return 1.0 + amount * (2.0 * uniform() - 1.0); }
  // Standard normal by Box-Muller (one of the pair; simple and deterministic).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0,1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // A normal truncated at +-limit standard deviations (redrawn, not clamped).
  double normal_truncated(double limit) {
    for (;;) {
      const double x = normal();
      if (std::abs(x) <= limit) return x;
    }
  }
  uint64_t below(uint64_t n) { return n == 0 ? 0 : next() % n; }

 private:
  uint64_t key_;
  uint64_t counter_ = 0;
};

}  // namespace skelseg
