// Times synth_scan at full size (36 frames of 640x480) for both toys.
// Usage: bench_synth_scan [out_dir]
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "skelseg/synth/synth_scan.h"

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "bench_synth_out";
  for (const char* toy : {"humanoid", "quadruped"}) {
    skelseg::SynthOptions o;
    o.toy = toy;
    const auto t0 = std::chrono::steady_clock::now();
    skelseg::synth_scan(o, out / toy);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-10s 36 x 640x480: %.2f s\n", toy, s);
  }
  return 0;
}
