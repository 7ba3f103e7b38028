#include <system_error>

#include "skelseg/core/error.h"
#include "skelseg/service/spool_paths.h"

namespace fs = std::filesystem;

namespace skelseg {

SpoolPaths open_spool(const fs::path& root) {
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_directory(root, ec))
    throw InputError(root.string(), "", "the spool exists and is not a folder");
  SpoolPaths spool;
  spool.root = fs::absolute(root, ec).lexically_normal();
  spool.incoming = spool.root / "incoming";
  spool.running = spool.root / "running";
  spool.done = spool.root / "done";
  spool.failed = spool.root / "failed";
  for (const fs::path* dir : {&spool.incoming, &spool.running, &spool.done, &spool.failed}) {
    fs::create_directories(*dir, ec);
    if (ec) throw InputError(dir->string(), "", "cannot create the spool folder: " + ec.message());
  }
  return spool;
}

}  // namespace skelseg
