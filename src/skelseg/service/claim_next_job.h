// Claims the oldest manifest in incoming/ by renaming it into this daemon's folder.
//
// In : the spool; the owner's folder (register_owner()).
// Out: the claimed manifest's new path (OWNER_DIR/NAME.json), or nullopt when incoming/
//      holds none. Candidates are incoming/*.json regular files not starting with '.',
//      oldest modification first, then by name. rename(2) is the lock: when two daemons
//      race for one manifest exactly one rename succeeds; the loser (ENOENT) tries the
//      next one. A name already taken in OWNER_DIR gets "-2", "-3", ... (move_into_folder).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "skelseg/service/spool_paths.h"

namespace skelseg {

std::optional<std::filesystem::path> claim_next_job(const SpoolPaths& spool,
                                                    const std::filesystem::path& owner_dir);

// The manifests in `dir` in claim order (regular *.json files, not hidden, not owner.json).
std::vector<std::filesystem::path> list_manifests(const std::filesystem::path& dir);

}  // namespace skelseg
