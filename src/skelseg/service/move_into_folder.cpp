#include "skelseg/service/move_into_folder.h"

#include <cerrno>
#include <cstring>

#include "skelseg/core/error.h"
#include "skelseg/service/rename_no_replace.h"

namespace fs = std::filesystem;

namespace skelseg {

std::optional<fs::path> move_into_folder(const fs::path& source, const fs::path& folder, const std::string& name) {
  const fs::path wanted = name.empty() ? source.filename() : fs::path(name);
  const std::string stem = wanted.stem().string(), ext = wanted.extension().string();
  for (int n = 1; n < 100000; ++n) {
    const fs::path target = folder / ((n == 1 ? stem : stem + "-" + std::to_string(n)) + ext);
    if (rename_no_replace(source, target)) return target;
    if (errno == EEXIST || errno == ENOTEMPTY) continue;
    std::error_code ec;
    if (errno == ENOENT && !fs::exists(fs::symlink_status(source, ec))) return std::nullopt;
    throw InternalError("cannot move " + source.string() + " into " + folder.string() + ": " + std::strerror(errno));
  }
  throw InternalError("cannot move " + source.string() + " into " + folder.string() + ": every name is taken");
}

}  // namespace skelseg
