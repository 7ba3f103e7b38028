// Farm scripts as data, and writing them into the farm folder.
//
// write_farm_files(dir, files): creates dir and dir/logs/ (the schedulers' log folder:
//   sbatch fails a job whose --output folder is missing), writes each file atomically
//   (a temp file beside it, then rename), mode 0755 for executables, 0644 otherwise.
//   Errors: InternalError with the OS reason.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

struct FarmFile {
  std::string name;  // relative to the farm folder, e.g. "1-prepare.sbatch"
  std::string text;
  bool executable = false;
};

struct FarmScripts {
  std::vector<FarmFile> files;
  std::string submit;  // the file to run to submit everything (e.g. "submit.sh")
};

void write_farm_files(const std::filesystem::path& dir, const FarmScripts& scripts);

}  // namespace skelseg
