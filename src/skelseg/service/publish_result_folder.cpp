#include <fcntl.h>
#include <unistd.h>

#include "skelseg/core/error.h"
#include "skelseg/service/finish_job.h"
#include "skelseg/service/move_into_folder.h"

namespace fs = std::filesystem;

namespace skelseg {

std::optional<fs::path> publish_result_folder(const SpoolPaths& spool, const fs::path& result_dir) {
  std::error_code ec;
  if (!fs::exists(result_dir / "job.json", ec)) return std::nullopt;
  const bool succeeded = fs::exists(result_dir / "report.json", ec);
  if (!succeeded && !fs::exists(result_dir / "error.json", ec)) return std::nullopt;
  // ".NAME.result" -> "NAME"
  std::string name = result_dir.filename().string();
  name = name.substr(1, name.size() - 1 - std::string(".result").size());
  const fs::path& target = succeeded ? spool.done : spool.failed;
  std::optional<fs::path> final_dir = move_into_folder(result_dir, target, name);
  if (!final_dir) return std::nullopt;
  int dir = ::open(target.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);  // the rename, durable
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return final_dir;
}

}  // namespace skelseg
