// A stage cache's folder, made when it is not there yet (as ccache and Bazel's disk cache
// make theirs): `--cache DIR` of skelseg run, skelsegd and skelseg regress.
//
// In : the path (relative or absolute).
// Out: nothing; afterwards the path is a directory (made with its parents if missing).
// Errors (InputError naming the path): it exists and is not a directory ("cache path is
//   not a directory"); it cannot be made ("cache directory cannot be created (REASON)",
//   the system's reason: permission denied, read-only file system, a parent that is a
//   file, ...).
#pragma once

#include <filesystem>

namespace skelseg {

void make_cache_directory(const std::filesystem::path& dir);

}  // namespace skelseg
