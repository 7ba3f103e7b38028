// Splits one scan's job into farm steps over a shared cache (ScanDag, farm_job.h).
//
// In : the job (its annotations are read for the skeleton's bones; its pipeline, or the
//      built-in scan_to_rig, for the per-item stage).
// Out: the pipeline's one per-item ("for_each": "bone") node, its inputs that are
//      pipeline nodes (the prepare step's --until list) and its items: the skeleton's
//      bones "parent->child" in tree order, which is the order the stage lists them.
// Errors (InputError): bad annotations or pipeline (named as when run), a pipeline with
//      no per-bone node or with more than one.
#pragma once

#include "skelseg/farm/farm_job.h"

namespace skelseg {

ScanDag plan_scan_dag(const FarmJob& job);

}  // namespace skelseg
