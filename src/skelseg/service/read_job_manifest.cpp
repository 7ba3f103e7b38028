#include "skelseg/service/read_job_manifest.h"

#include <fstream>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {
const char* kJobFormat = "skelseg-job/1";

fs::path path_field(const JsonRef& ref, const fs::path& relative_to) {
  const std::string text = ref.string();
  if (text.empty()) ref.fail("expected a path, got an empty string");
  const fs::path p(text);
  return p.is_absolute() ? p : (relative_to / p).lexically_normal();
}
}  // namespace

JobSpec read_job_manifest(const fs::path& file, const std::string& display_name, const fs::path& relative_to,
                          std::optional<CaptureOptions>* capture) {
  // Read under the display name: the claimed file has moved, the user knows the dropped one.
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(display_name, "", "cannot read the job manifest");
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json json = parse_json_text(text.str(), display_name);
  JsonRef root(json, display_name);
  if (!root.is_object()) root.fail("expected a job manifest object (skelseg-job/1)");
  root.only_keys({"format", "scan", "capture", "annotations", "out", "config", "pipeline"});
  if (root["format"].string() != kJobFormat)
    root["format"].fail(std::string("expected \"") + kJobFormat + "\", got \"" + root["format"].string() + "\"");

  JobSpec spec;
  if (root.has("capture")) {
    const JsonRef c = root["capture"];
    if (root.has("scan")) c.fail("give \"scan\" (a recorded scan) or \"capture\" (record one first), not both");
    if (!capture) c.fail("a capture source is not accepted here");
    if (!c.is_object()) c.fail("expected an object: {\"device\", \"board\", \"out\", ...}");
    c.only_keys({"device", "board", "out", "calibration", "frames", "min_frames"});
    CaptureOptions o;
    if (c.has("device")) {
      const std::string device = c["device"].string();
      // A .oni recording is a file: relative to the manifest like every path.
      o.device = device.size() > 4 && device.compare(device.size() - 4, 4, ".oni") == 0
                     ? path_field(c["device"], relative_to).string()
                     : device;
    }
    o.board = path_field(c["board"], relative_to);
    o.out = path_field(c["out"], relative_to);
    if (c.has("calibration")) o.calibration = path_field(c["calibration"], relative_to);
    if (c.has("frames")) o.max_frames = int(c["frames"].integer_in(1, 100000));
    if (c.has("min_frames")) o.min_frames = int(c["min_frames"].integer_in(1, 100000));
    o.overwrite = true;  // a rerun of the job records afresh into its own folder
    spec.scan = o.out;
    *capture = o;
  } else {
    spec.scan = path_field(root["scan"], relative_to);
  }
  spec.annotations = path_field(root["annotations"], relative_to);
  spec.out = path_field(root["out"], relative_to);
  if (root.has("config")) spec.config = path_field(root["config"], relative_to);
  if (root.has("pipeline")) spec.pipeline = path_field(root["pipeline"], relative_to);
  return spec;
}

}  // namespace skelseg
