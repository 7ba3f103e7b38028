#include "skelseg/regress/read_regress_datasets.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {

const char* kDatasetsFormat = "skelseg-regress-datasets/1";

fs::path absolute_under(const std::string& p, const fs::path& base) {
  const fs::path path(p);
  return (path.is_absolute() ? path : base / path).lexically_normal();
}

std::vector<RegressDataset> read_manifest(const fs::path& file, const fs::path& dir) {
  const nlohmann::json doc = read_json_file(file);
  JsonRef root(doc, file.string());
  if (!root.is_object()) root.fail("expected an object with \"scans\"");
  root.only_keys({"format", "scans"});
  if (root.has("format") && root["format"].string() != kDatasetsFormat)
    root["format"].fail(std::string("expected \"") + kDatasetsFormat + "\", got \"" + root["format"].string() + "\"");
  JsonRef scans = root["scans"];
  if (!scans.is_array()) scans.fail("expected an array of scans");
  if (scans.size() == 0) scans.fail("no scans");
  std::vector<RegressDataset> out;
  for (size_t i = 0; i < scans.size(); ++i) {
    JsonRef s = scans[i];
    if (!s.is_object()) s.fail("expected {\"scan\": DIR, \"annotations\": FILE, \"id\": NAME?}");
    s.only_keys({"id", "scan", "annotations"});
    RegressDataset d;
    d.scan = absolute_under(s["scan"].string(), dir);
    d.annotations = absolute_under(s["annotations"].string(), dir);
    fs::path name = d.scan.filename() == "scan.json" ? d.scan.parent_path().filename() : d.scan.filename();
    d.id = s.has("id") ? s["id"].string() : name.string();
    const std::string problem = regress_id_problem(d.id);
    if (!problem.empty()) (s.has("id") ? s["id"] : s["scan"]).fail("scan id \"" + d.id + "\": " + problem);
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<RegressDataset> scan_folders(const fs::path& dir) {
  std::vector<RegressDataset> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    if (!it->is_directory(ec)) continue;
    const fs::path folder = it->path();
    if (!fs::exists(folder / "scan.json")) continue;
    it.disable_recursion_pending();  // a scan's own subfolders (depth/, color/) hold no scans
    const std::string id = folder.lexically_relative(dir).generic_string();
    if (!fs::exists(folder / "annotations.json"))
      throw InputError(folder.string(), "", "a scan folder (scan.json) without annotations.json");
    const std::string problem = regress_id_problem(id);
    if (!problem.empty()) throw InputError(folder.string(), "", "scan id \"" + id + "\": " + problem);
    out.push_back({id, folder, folder / "annotations.json"});
  }
  if (ec) throw InputError(dir.string(), "", "cannot be listed (" + ec.message() + ")");
  if (out.empty())
    throw InputError(dir.string(), "", "no scan: no datasets.json and no folder holding scan.json and annotations.json");
  return out;
}

}  // namespace

std::string regress_id_problem(const std::string& id) {
  if (id.empty()) return "empty";
  if (id.front() == '/' || id.back() == '/') return "must be a relative path without a trailing /";
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '/'))
      return std::string("holds '") + c + "' (only A-Z a-z 0-9 . _ - / are allowed)";
  for (const auto& part : fs::path(id))
    if (part == ".." || part == "." || part.empty()) return "holds a \".\" or \"..\" component";
  if (id.find("//") != std::string::npos) return "holds an empty component";
  return "";
}

std::vector<RegressDataset> read_regress_datasets(const fs::path& dir_in) {
  std::error_code ec;
  if (!fs::is_directory(dir_in, ec)) throw InputError(dir_in.string(), "", "not a folder of scan datasets");
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  const fs::path manifest = dir / "datasets.json";
  std::vector<RegressDataset> out = fs::exists(manifest) ? read_manifest(manifest, dir) : scan_folders(dir);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  for (size_t i = 1; i < out.size(); ++i)
    if (out[i].id == out[i - 1].id)
      throw InputError(fs::exists(manifest) ? manifest.string() : dir.string(), fs::exists(manifest) ? "/scans" : "",
                       "two scans share the id \"" + out[i].id + "\" (give each an \"id\")");
  return out;
}

}  // namespace skelseg
