// `skelseg regress`: reruns stored scan datasets and compares the results with a stored
// baseline, for CI (argument wiring only; the work is src/skelseg/regress/run_regress.h).
// Included once, by skelseg.cpp.
//
//   skelseg regress --datasets DIR --baseline DIR [--out DIR] [--update] [--jobs N]
//                   [--config FILE] [--thresholds FILE] [--cache DIR]
// Prints the paths of junit.xml, summary.json and summary.html. Exit codes: 0 nothing
// regressed, 1 something did, 2 bad input, 3 internal failure.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <memory>

#include "skelseg/core/error.h"
#include "skelseg/regress/run_regress.h"

namespace skelseg {

// `guarded` turns a body's errors into exit codes (skelseg.cpp's).
inline void add_regress_command(CLI::App& app, int* result,
                                const std::function<int(const std::function<int()>&)>& guarded) {
  auto opts = std::make_shared<RegressOptions>();
  auto datasets = std::make_shared<std::string>(), baseline = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("skelseg-regress");
  auto cache = std::make_shared<std::string>(), config = std::make_shared<std::string>();
  auto thresholds = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "regress",
      "Rerun stored scan datasets (every folder under --datasets holding scan.json and annotations.json, or "
      "DIR/datasets.json) and compare each result with the stored baseline: surface distance, dominant joints, "
      "joint positions, solid voxels per bone, counts, validity. Writes OUT/junit.xml, OUT/summary.json and "
      "OUT/summary.html. Exit 0: nothing regressed; 1: something did; 2: bad input; 3: internal failure. "
      "See docs/regress.md.");
  sub->add_option("--datasets", *datasets, "Folder of scan datasets (or holding datasets.json)")->required();
  sub->add_option("--baseline", *baseline, "Baseline folder (baseline.json and one folder per scan)")->required();
  sub->add_option("--out", *out, "Where the runs, the cache and the reports go")->capture_default_str();
  sub->add_flag("--update", opts->update,
                "Rewrite the baseline from this run's outputs (all at once; only when every scan ran and is valid)");
  sub->add_option("--jobs", opts->jobs, "Scans run at once (0 = as many as cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--config", *config, "Options JSON for every job (see configs/)");
  sub->add_option("--thresholds", *thresholds,
                  "Thresholds JSON (default: the built-in ones, as configs/regress/thresholds.json)");
  sub->add_option("--cache", *cache,
                  "Stage cache to use (made if missing) instead of a fresh OUT/cache; a cache kept across code changes "
                  "can hide a regression");
  sub->callback([=] {
    *result = guarded([=] {
      opts->datasets = *datasets;
      opts->baseline = *baseline;
      opts->out = *out;
      if (!cache->empty()) opts->cache = std::filesystem::path(*cache);
      if (!config->empty()) opts->config = std::filesystem::path(*config);
      if (!thresholds->empty()) opts->thresholds = std::filesystem::path(*thresholds);
      const RegressSummary summary = run_regress(*opts);
      for (const char* file : {"junit.xml", "summary.json", "summary.html"})
        std::cout << (summary.out / file).string() << "\n";
      return summary.exit_code();
    });
  });
}

}  // namespace skelseg
