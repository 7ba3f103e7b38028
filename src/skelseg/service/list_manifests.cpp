#include <algorithm>
#include <vector>

#include "skelseg/service/claim_next_job.h"

namespace fs = std::filesystem;

namespace skelseg {

std::vector<fs::path> list_manifests(const fs::path& dir) {
  struct Candidate {
    fs::file_time_type time;
    fs::path path;
  };
  std::vector<Candidate> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || entry.path().extension() != ".json" || name == "owner.json") continue;
    std::error_code entry_ec;
    if (!entry.is_regular_file(entry_ec)) continue;
    const fs::file_time_type time = entry.last_write_time(entry_ec);
    if (entry_ec) continue;  // gone meanwhile (another daemon claimed it)
    found.push_back({time, entry.path()});
  }
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
    return a.time != b.time ? a.time < b.time : a.path < b.path;
  });
  std::vector<fs::path> paths;
  for (const Candidate& c : found) paths.push_back(c.path);
  return paths;
}

}  // namespace skelseg
