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
#pragma once

#include <filesystem>
#include <vector>

#include "skelseg/service/spool_owner.h"
#include "skelseg/service/spool_paths.h"

namespace skelseg {

struct RecoveredJob {
  std::filesystem::path manifest;  // in OWNER_DIR
  std::string previous_owner;      // the dead owner's folder name
};

std::vector<RecoveredJob> recover_orphaned_jobs(const SpoolPaths& spool, const std::filesystem::path& owner_dir);

}  // namespace skelseg
