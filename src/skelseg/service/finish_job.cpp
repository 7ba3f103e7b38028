#include "skelseg/service/finish_job.h"

#include <cerrno>
#include <cstring>

#include "skelseg/core/error.h"
#include "skelseg/job/write_outputs.h"

namespace fs = std::filesystem;

namespace skelseg {

fs::path finish_job(const SpoolPaths& spool, const fs::path& claimed_manifest, const JobOutcome& outcome) {
  const fs::path result_dir =
      claimed_manifest.parent_path() / ("." + claimed_manifest.stem().string() + ".result");
  std::error_code ec;
  fs::remove_all(result_dir, ec);  // a half-made one from a killed earlier attempt
  fs::create_directory(result_dir, ec);
  if (ec) throw InternalError("cannot create " + result_dir.string() + ": " + ec.message());
  if (outcome.succeeded) write_file_synced(result_dir / "report.json", outcome.report.dump(2) + "\n");
  else write_file_synced(result_dir / "error.json", outcome.error.dump(2) + "\n");
  fs::rename(claimed_manifest, result_dir / "job.json", ec);
  if (ec) throw InternalError("cannot move " + claimed_manifest.string() + " into " + result_dir.string() + ": " + ec.message());
  std::optional<fs::path> final_dir = publish_result_folder(spool, result_dir);
  if (!final_dir) throw InternalError("the result folder " + result_dir.string() + " is incomplete");
  return *final_dir;
}

}  // namespace skelseg
