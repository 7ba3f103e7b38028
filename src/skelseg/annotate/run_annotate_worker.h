// The annotate server's live runs (issue 25): waits for a run request (the newest
// pending annotations), runs the built-in pipeline on them as `skelseg run` does, with
// the session's cache, and records what happened; until the session stops.
//
// In : the session. Each run writes OUT/run-annotations.json (atomically) and runs the job
//      into OUT/result (replaced as a whole). session.run.last then holds
//      {"ok": true, "run": N, "wall_s", "stages": [{"name", "item", "cache", "wall_s"}],
//       "recomputed": ["stage" or "stage item"...], "report": "/api/result/report.html?run=N",
//       "nodes": {name: {"radius" (m), "radius_from": "given" or "estimated"}}}
//      or {"ok": false, "run": N, "error": {"file", "field", "message", "text"}} (the
//      InputError of the run, in `skelseg run`'s words; an internal error has no field).
// Only one run at a time; a request arriving during a run waits as `pending`, and a newer
// one replaces it.
#pragma once

#include "skelseg/annotate/annotate_session.h"

namespace skelseg {

void run_annotate_worker(AnnotateSession& session);

}  // namespace skelseg
