// The real-rig cases (tests/data/rig_cases/cases.json): an artist's rigged model, a pose
// file, a seed and a tilt, scanned by `skelseg synth --model --pose`. Shared by the truth
// tests; bench/run.sh rig reads the same file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "skelseg/core/json_reader.h"
#include "skelseg/synth/synth_scan.h"
#include "testing.h"

namespace skelseg::testing {

struct RigCase {
  std::string name;  // the case's name (cases.json)
  SynthOptions options;
};

inline std::filesystem::path rig_cases_dir() { return repo_dir() / "tests" / "data" / "rig_cases"; }

inline std::vector<RigCase> rig_cases() {
  const auto file = rig_cases_dir() / "cases.json";
  const nlohmann::json doc = read_json_file(file);
  const JsonRef cases = JsonRef(doc, file.string())["cases"];
  std::vector<RigCase> out;
  for (size_t i = 0; i < cases.size(); ++i) {
    RigCase c;
    c.options.pose_file = (rig_cases_dir() / cases[i]["pose"].string()).string();
    c.options.model_file = (shared_dir() / "external" / "models" / cases[i]["model"].string()).string();
    c.options.seed = uint64_t(cases[i]["seed"].integer_in(1, 1 << 30));
    c.options.tilt_deg = cases[i]["tilt_deg"].number();
    c.options.cameras = 24;
    c.options.rings = 2;
    c.name = cases[i]["name"].string();
    out.push_back(c);
  }
  return out;
}

}  // namespace skelseg::testing
