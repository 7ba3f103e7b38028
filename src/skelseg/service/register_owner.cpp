#include "skelseg/service/register_owner.h"

#include <cstdio>

#include "skelseg/core/error.h"
#include "skelseg/job/write_outputs.h"

namespace fs = std::filesystem;

namespace skelseg {

fs::path register_owner(const SpoolPaths& spool, const SpoolOwner& owner) {
  const fs::path dir = spool.running / owner.folder_name();
  std::error_code ec;
  if (fs::is_directory(dir / "", ec) && fs::exists(dir / "owner.json", ec)) return dir;  // already made
  const fs::path temp = spool.running / ("." + owner.folder_name() + ".new");
  fs::remove_all(temp, ec);
  fs::create_directory(temp, ec);
  if (ec) throw InternalError("cannot create " + temp.string() + ": " + ec.message());
  write_file_synced(temp / "owner.json", owner_json(owner).dump(2) + "\n");
  if (std::rename(temp.c_str(), dir.c_str()) != 0)
    throw InternalError("cannot create " + dir.string() + ": rename failed");
  return dir;
}

}  // namespace skelseg
