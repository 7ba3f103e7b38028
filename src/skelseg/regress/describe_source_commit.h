// Which source produced a baseline, recorded honestly with where the answer came from.
//
// Out: {"skelseg_version": SKELSEG_VERSION, "commit": "<sha>" or null, "commit_from":
//   how it was found, "dirty": true/false/null}. In order:
//   1. the environment variable SKELSEG_BASELINE_COMMIT (CI sets it to the commit it
//      built): commit_from "SKELSEG_BASELINE_COMMIT", dirty null (unknown);
//   2. `git rev-parse HEAD` in the source folder the binary was built from
//      (SKELSEG_SOURCE_DIR), when git and that folder exist: commit_from "git rev-parse
//      HEAD in DIR at update time", dirty = whether `git status --porcelain` lists changes
//      to tracked files (the binary may predate later edits of that tree; this says so);
//   3. neither: commit null, commit_from "unknown (no SKELSEG_BASELINE_COMMIT, no git
//      checkout at DIR)".
// Never throws.
#pragma once

#include <nlohmann/json.hpp>

namespace skelseg {

nlohmann::json describe_source_commit();

}  // namespace skelseg
