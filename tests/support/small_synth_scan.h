// The small synthetic scan the job-level tests share (runs, daemon, killed runs, presets):
// the default humanoid seen by 24 cameras on 2 rings at 160x120, so synthesis and each
// job stay around a second; the code paths are the full-size ones.
#pragma once

#include <filesystem>

#include "skelseg/synth/synth_scan.h"

namespace skelseg::testing {

inline SynthResult small_synth_scan(const std::filesystem::path& out_dir) {
  SynthOptions o;
  o.cameras = 24;
  o.rings = 2;
  o.width = 160;
  o.height = 120;
  return synth_scan(o, out_dir);
}

}  // namespace skelseg::testing
