#include "skelseg/farm/farm_files.h"

#include "skelseg/core/error.h"
#include "skelseg/io/write_file_atomically.h"

namespace fs = std::filesystem;

namespace skelseg {

void write_farm_files(const fs::path& dir, const FarmScripts& scripts) {
  std::error_code ec;
  fs::create_directories(dir / "logs", ec);
  if (ec) throw InternalError("cannot make " + (dir / "logs").string() + ": " + ec.message());
  for (const FarmFile& f : scripts.files) {
    const fs::path path = dir / f.name;
    write_file_atomically(path.string(), f.text);
    const fs::perms mode = f.executable ? fs::perms(0755) : fs::perms(0644);
    fs::permissions(path, mode, fs::perm_options::replace, ec);
    if (ec) throw InternalError("cannot set the mode of " + path.string() + ": " + ec.message());
  }
}

}  // namespace skelseg
