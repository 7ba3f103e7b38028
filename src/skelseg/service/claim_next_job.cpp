#include "skelseg/service/claim_next_job.h"

#include <cerrno>
#include <cstring>

#include "skelseg/core/error.h"
#include "skelseg/service/move_into_folder.h"

namespace fs = std::filesystem;

namespace skelseg {

std::optional<fs::path> claim_next_job(const SpoolPaths& spool, const fs::path& owner_dir) {
  for (const fs::path& candidate : list_manifests(spool.incoming)) {
    std::optional<fs::path> claimed = move_into_folder(candidate, owner_dir);
    if (claimed) return claimed;  // else another daemon claimed it first: try the next
  }
  return std::nullopt;
}

}  // namespace skelseg
