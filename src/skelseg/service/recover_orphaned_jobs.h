// Takes back the jobs of daemons on this host that died (kill -9, a crash, a reboot).
//
// In : the spool; this daemon (its owner and folder).
// Out: the manifests moved into OWNER_DIR (to be run again), in claim order.
// For each folder in running/ other than OWNER_DIR whose owner.json names a dead owner
// (owner_is_alive): results it had finished writing (.NAME.result with job.json) are
// published into done/ or failed/; half-made ones are dropped (their manifest is still
// there); every manifest is moved into OWNER_DIR, rename being the lock when two
// daemons recover at once; the emptied folder is removed. Folders of live owners and of
// other hosts are left alone; so are hidden entries of running/ (folders being made).
// Each manifest's count of takings-back travels with it (NAME.recovered, a number,
// beside the manifest), so a job that keeps killing its daemon can be given up on.
#pragma once

#include <filesystem>
#include <vector>

#include "skelseg/service/spool_owner.h"
#include "skelseg/service/spool_paths.h"

namespace skelseg {

struct RecoveredJob {
  std::filesystem::path manifest;  // in OWNER_DIR
  std::string previous_owner;      // the dead owner's folder name
  int times_recovered = 1;         // this taking-back included
};

// The file holding a claimed manifest's count of takings-back: NAME.recovered beside it.
std::filesystem::path recovered_count_path(const std::filesystem::path& claimed_manifest);

std::vector<RecoveredJob> recover_orphaned_jobs(const SpoolPaths& spool, const std::filesystem::path& owner_dir);

}  // namespace skelseg
