// The scans a regression run reruns (skelseg regress --datasets DIR).
//
// In : DIR. When DIR/datasets.json exists it is the manifest:
//        {"format": "skelseg-regress-datasets/1",
//         "scans": [{"id": "bear", "scan": "bear", "annotations": "bear/annotations.json"}]}
//      paths relative to DIR; "id" is optional (default: the scan path's last component)
//      and names the scan's folder in the baseline. Otherwise every folder under DIR
//      (at any depth) holding scan.json is a scan, with its annotations.json beside it,
//      id = its path relative to DIR ("/"-separated); folders below a scan folder are
//      not searched.
// Out: the scans sorted by id; paths absolute and lexically normal.
// Errors (InputError naming the file or folder, and the JSON pointer): DIR missing, a
//   manifest that does not parse or has unknown keys, a scan folder without
//   annotations.json, an id that is empty, absolute, holds ".." or characters outside
//   [A-Za-z0-9._/-], two scans with one id, no scan at all.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

struct RegressDataset {
  std::string id;                     // unique; a relative folder name in the baseline
  std::filesystem::path scan;         // scan folder (or scan.json)
  std::filesystem::path annotations;  // annotations.json
};

std::vector<RegressDataset> read_regress_datasets(const std::filesystem::path& dir);

// The problem with an id as a baseline folder name, or "" when it is fine.
std::string regress_id_problem(const std::string& id);

}  // namespace skelseg
