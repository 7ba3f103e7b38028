#include "skelseg/pipeline/make_cache_directory.h"

#include "skelseg/core/error.h"

namespace skelseg {

void make_cache_directory(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) throw InputError(dir.string(), "", "cache path is not a directory");
    return;
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "", "cache directory cannot be created (" + ec.message() + ")");
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "cache path is not a directory");
}

}  // namespace skelseg
