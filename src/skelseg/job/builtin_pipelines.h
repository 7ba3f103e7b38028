// Pipelines compiled into the binary (their sources are pipelines/*.json).
#pragma once

namespace skelseg {

// pipelines/scan_to_rig.json, the default of `skelseg run`.
const char* builtin_pipeline_scan_to_rig();

}  // namespace skelseg
