// Moves a file or folder into `folder` under `name` (default: its own name), or the
// first free "STEM-2.EXT", "STEM-3.EXT", ... when that is taken; never replaces anything.
//
// Out: the new path, or nullopt when the source is gone (another process moved it first).
// Errors: InternalError with the OS reason for any other failure.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace skelseg {

std::optional<std::filesystem::path> move_into_folder(const std::filesystem::path& source,
                                                      const std::filesystem::path& folder,
                                                      const std::string& name = "");

}  // namespace skelseg
