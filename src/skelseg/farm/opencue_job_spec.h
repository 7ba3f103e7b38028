// One scan as an OpenCue job (the XML job spec cuebot accepts, DTD cjsl-1.14) over a
// shared cache, the same three steps as the Slurm DAG (slurm_dag_scripts.h):
//
//   layer "prepare"   1 frame   skelseg run --until <prepare nodes>
//   layer "<fan-out>" B frames  frame k runs bone k: bone-task.sh #IFRAME#
//   layer "finish"    1 frame   skelseg run --out ...
//   <depends>: each layer LAYER_ON_LAYER on the one before.
//
// Out: FarmScripts with "opencue-job.xml" and "bone-task.sh" (bash: bone number ->
//      `skelseg run --until <fan-out> --item <bone>`); submit names the XML. It is
//      launched with pycue (opencue.api.launchSpec(xml text)) or cuesubmit's spec loader.
// Not run here: no cuebot/rqd in CI. The test checks the XML's structure only.
// Errors: InputError when common.cache is unset.
#pragma once

#include <string>

#include "skelseg/farm/farm_files.h"
#include "skelseg/farm/farm_job.h"

namespace skelseg {

struct OpenCueOptions {
  std::string facility = "local";
  std::string show = "skelseg";  // must exist on the cuebot
  std::string shot = "scans";
  std::string user = "skelseg";  // the submitting user
  std::string service = "shell"; // the rqd service the frames ask for
  int cores = 1;                 // cores per frame
  std::string memory = "2g";     // memory per frame
};

FarmScripts opencue_job_spec(const ScanDag& dag, const FarmCommon& common, const OpenCueOptions& cue);

}  // namespace skelseg
