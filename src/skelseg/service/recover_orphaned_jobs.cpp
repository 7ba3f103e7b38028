#include "skelseg/service/recover_orphaned_jobs.h"

#include <fstream>

#include "skelseg/core/log.h"
#include "skelseg/service/claim_next_job.h"
#include "skelseg/service/finish_job.h"
#include "skelseg/service/move_into_folder.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {
std::optional<SpoolOwner> read_owner(const fs::path& folder) {
  std::ifstream in(folder / "owner.json");
  if (!in) return std::nullopt;
  nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
  return owner_from_json(json);
}

const std::string kResultSuffix = ".result";
bool is_result_folder(const std::string& name) {
  return name.size() > 1 + kResultSuffix.size() && name[0] == '.' &&
         name.compare(name.size() - kResultSuffix.size(), kResultSuffix.size(), kResultSuffix) == 0;
}
int read_count(const fs::path& path) {
  std::ifstream in(path);
  int n = 0;
  return (in >> n) && n > 0 ? n : 0;
}
}  // namespace

fs::path recovered_count_path(const fs::path& claimed_manifest) {
  fs::path p = claimed_manifest;
  return p.replace_extension(".recovered");
}

std::vector<RecoveredJob> recover_orphaned_jobs(const SpoolPaths& spool, const fs::path& owner_dir) {
  std::vector<RecoveredJob> recovered;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(spool.running, ec)) {
    const fs::path folder = entry.path();
    const std::string name = folder.filename().string();
    if (name.empty() || name[0] == '.' || folder == owner_dir || !entry.is_directory(ec)) continue;
    std::optional<SpoolOwner> owner = read_owner(folder);
    if (!owner || owner_is_alive(*owner)) continue;

    for (const auto& item : fs::directory_iterator(folder, ec)) {
      const std::string item_name = item.path().filename().string();
      if (!is_result_folder(item_name)) continue;
      std::optional<fs::path> published = publish_result_folder(spool, item.path());
      if (published) {
        log_info("job_result_recovered", "published the finished result of a dead daemon's job",
                 {{"job", published->filename().string()}, {"previous_owner", name}, {"to", published->string()}});
      } else {
        std::error_code rm;
        fs::remove_all(item.path(), rm);  // half-made: its manifest is still in the folder
      }
    }
    for (const fs::path& manifest : list_manifests(folder)) {
      const fs::path old_count = recovered_count_path(manifest);
      const int times = read_count(old_count) + 1;
      std::optional<fs::path> moved = move_into_folder(manifest, owner_dir);
      std::error_code rm;
      if (!moved) continue;  // another daemon took it first
      {
        std::ofstream count(recovered_count_path(*moved), std::ios::trunc);
        count << times << "\n";
      }
      fs::remove(old_count, rm);
      recovered.push_back({*moved, name, times});
    }
    // Emptied: owner.json goes last, so a folder with jobs always names its owner.
    std::error_code rm;
    bool empty = true;
    for (const auto& left : fs::directory_iterator(folder, rm)) {
      if (left.path().extension() == ".recovered") {  // of a manifest that is gone
        std::error_code stale;
        fs::remove(left.path(), stale);
        continue;
      }
      if (left.path().filename() != "owner.json") empty = false;
    }
    if (empty) {
      fs::remove(folder / "owner.json", rm);
      fs::remove(folder, rm);
    }
  }
  return recovered;
}

}  // namespace skelseg
