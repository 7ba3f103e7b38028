// The state of one `skelseg annotate` server: one scan, the annotations file it saves,
// the folder of its live runs, and the live run's queue and status (issue 25).
//
// The HTTP loop (run_annotate_server.h) answers requests on one thread
// (answer_annotate_request.h); the live runs happen on a second thread
// (run_annotate_worker.h). They share `run` under its mutex: a run request stores its
// annotations as `pending` (replacing an older pending one: only the newest matters) and
// wakes the worker, which takes it, runs the pipeline, and stores what happened.
#pragma once

#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "skelseg/core/scan.h"

namespace skelseg {

struct AnnotateSettings {
  std::filesystem::path scan;         // the scan folder (or scan.json), as given
  std::filesystem::path annotations;  // the file saved and resumed (default: SCAN/annotations.json)
  std::filesystem::path out;          // live runs: OUT/run-annotations.json in, OUT/result/ out
  std::optional<std::filesystem::path> cache;   // default OUT/cache
  std::optional<std::filesystem::path> config;  // options for the live runs, as `skelseg run --config`
  // Merged over the config for the live runs (JobSpec::config_patch): a preview of the rig,
  // `skelseg run` on the saved file makes the asset. No texture bake, the report's texture
  // section from one frame, and the harmonic weights to 1e-3 unless the config sets them:
  // from the coarse start as close to a tight solve as 1e-4 from 0 was (257k voxels: mean
  // error 5.0e-4 against 5.9e-4), in 16 iterations instead of 28 (bench/README.md, "The
  // harmonic weights' coarse start").
  nlohmann::json preview_patch = {{"texture", {{"enabled", false}}},
                                  {"report", {{"texture_frames", 1}}},
                                  {"skin", {{"harmonic_tolerance", 1e-3}}}};
  double max_reprojection_px = 5.0;             // a click farther from its node is flagged (skeleton option)
  bool allow_remote = false;  // serve any Host header (else only 127.x.x.x and localhost: no DNS rebinding)
};

struct AnnotateRun {
  std::optional<std::string> pending;  // the newest run request's annotations (JSON text)
  std::string state = "idle";          // idle, queued, running, done, failed
  int started = 0, finished = 0;       // runs so far
  nlohmann::json last = nullptr;       // the last finished run: error or wall_s, stages recomputed
  bool stopping = false;
};

struct AnnotateSession {
  AnnotateSettings settings;
  Scan scan;
  std::mutex mutex;  // guards run and the frame images below
  std::condition_variable wake;
  AnnotateRun run;
  std::map<std::string, std::string> image_cache;  // "frame/N", "thumb/N" -> JPEG bytes
};

}  // namespace skelseg
