// The spool folder's layout, shared by every daemon working on it.
//
//   incoming/  manifests dropped by users (*.json; hidden names are ignored, so write
//              ".x.json" and rename it to "x.json")
//   running/   one folder per daemon process (HOST.PID.START, with owner.json), holding
//              the manifests it claimed
//   done/      one folder per finished job: job.json (the manifest) and report.json
//   failed/    one folder per failed job: job.json and error.json
//
// open_spool(root): makes the four folders (and root); InputError naming root when it
// is not a folder or cannot be written.
#pragma once

#include <filesystem>

namespace skelseg {

struct SpoolPaths {
  std::filesystem::path root, incoming, running, done, failed;
};

SpoolPaths open_spool(const std::filesystem::path& root);

}  // namespace skelseg
