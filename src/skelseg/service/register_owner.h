// Makes this daemon's folder under running/: "HOST.PID.START" holding owner.json.
//
// In : the spool, the owner (this_process_owner()).
// Out: the folder's path. It appears whole: made as a hidden sibling with owner.json
//      fsynced inside, then renamed, so every non-hidden folder in running/ names its owner.
// Errors: InternalError with the OS reason.
#pragma once

#include <filesystem>

#include "skelseg/service/spool_owner.h"
#include "skelseg/service/spool_paths.h"

namespace skelseg {

std::filesystem::path register_owner(const SpoolPaths& spool, const SpoolOwner& owner);

}  // namespace skelseg
