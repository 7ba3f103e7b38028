// rename(2) that never replaces an existing target (file or folder).
//
// In : source and target paths on one file system.
// Out: true on success; false with errno set otherwise: EEXIST when the target exists,
//      ENOENT when the source is gone (e.g. another daemon renamed it first).
// Uses renameat2(RENAME_NOREPLACE); on a file system without it, checks then renames
// (only safe where a single process writes the target's folder, which is how the spool
// uses it: each daemon has its own folder, and done/ and failed/ names are retried).
#pragma once

#include <filesystem>

namespace skelseg {

bool rename_no_replace(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace skelseg
