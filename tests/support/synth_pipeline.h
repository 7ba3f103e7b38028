// Helpers for the tests that judge whole pipeline runs against the generator's truth:
// the built-in pipeline run in process on a synth scan (so a test can read every node's
// artifact), and the nearest labelled truth surface sample of a point.
#pragma once

#include <Eigen/Core>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <unordered_map>
#include <vector>

#include "skelseg/io/artifact_types.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/job/builtin_pipelines.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/run_pipeline.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"

namespace skelseg::testing {

struct SynthPipelineRun {
  Scan scan;
  Annotations annotations;
  PipelineResult result;  // every node's output by id
};

// The built-in scan_to_rig pipeline with default options, no cache. Diagnosis knob:
// SKELSEG_TEST_CONFIG='{"format": "skelseg-config/1", ...}' (a config document, as --config
// takes) runs it with those options instead, e.g. a finer volume.
// `config` (a config document) replaces both when given.
inline SynthPipelineRun run_builtin_pipeline(const SynthResult& s, const nlohmann::json* config = nullptr) {
  SynthPipelineRun run;
  run.scan = read_scan(s.scan_dir);
  run.annotations = read_annotations(s.annotations);
  StageRegistry registry;
  register_builtin_stages(registry);
  const Pipeline pipeline = parse_pipeline(nlohmann::json::parse(builtin_pipeline_scan_to_rig()), "scan_to_rig",
                                           registry, {{"scan", artifact_type<Scan>()},
                                                      {"annotations", artifact_type<Annotations>()}});
  run.result = run_pipeline(pipeline,
                            {{"scan", make_artifact(run.scan)}, {"annotations", make_artifact(run.annotations)}},
                            config ? resolve_stage_options(registry, *config, "test config")
                            : std::getenv("SKELSEG_TEST_CONFIG")
                                ? resolve_stage_options(registry, nlohmann::json::parse(std::getenv("SKELSEG_TEST_CONFIG")),
                                                        "SKELSEG_TEST_CONFIG")
                                : resolve_stage_options(registry, nullptr, "config"));
  return run;
}

// Nearest truth surface sample (index, -1 when none within 16 mm) by a hash grid of 4 mm
// cells.
class NearestSurfaceSample {
 public:
  explicit NearestSurfaceSample(const Truth& truth) : truth_(truth) {
    for (size_t i = 0; i < truth.surface_points.size(); ++i)
      cells_[key(cell(truth.surface_points[i].cast<double>()))].push_back(int(i));
  }
  int operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = cell(p);
    int best = -1;
    double best_d = 0;
    for (int r = 1; r <= 4 && best < 0; ++r)
      for (int dz = -r; dz <= r; ++dz)
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
            if (it == cells_.end()) continue;
            for (int i : it->second) {
              const double d = (truth_.surface_points[size_t(i)].cast<double>() - p).squaredNorm();
              if (best < 0 || d < best_d) best = i, best_d = d;
            }
          }
    return best;
  }

 private:
  static constexpr double kCell = 0.004;
  static Eigen::Vector3i cell(const Eigen::Vector3d& p) { return (p / kCell).array().floor().cast<int>(); }
  static int64_t key(const Eigen::Vector3i& c) {
    return (int64_t(c.x() + 100000) * 200000 + (c.y() + 100000)) * 200000 + (c.z() + 100000);
  }
  const Truth& truth_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

}  // namespace skelseg::testing
