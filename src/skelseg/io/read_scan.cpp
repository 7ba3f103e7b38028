#include "skelseg/io/read_scan.h"

#include "skelseg/io/image_size_from_header.h"
#include "skelseg/io/read_intrinsics.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"

namespace skelseg {

namespace fs = std::filesystem;

namespace {

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// The nearest rotation (SVD), so downstream maths sees an exact rigid transform.
Eigen::Isometry3d to_isometry(const Eigen::Matrix4d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.topLeftCorner<3, 3>(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixU() * svd.matrixV().transpose();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

// ---------------------------------------------------------------- skelseg-scan/1

fs::path existing_file(const JsonRef& j, const fs::path& root, const char* what) {
  std::string rel = j.string();
  if (rel.empty()) j.fail(std::string("the ") + what + " image path is empty");
  fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : root / rel;
  p = p.lexically_normal();
  if (!is_file(p)) j.fail(std::string("the ") + what + " image " + p.string() + " does not exist");
  return p;
}

Scan read_skelseg_scan(const fs::path& json_path) {
  nlohmann::json doc = read_json_file(json_path);
  JsonRef j(doc, json_path.string());
  if (!j.is_object()) j.fail("expected a JSON object, got " + describe_json(doc));
  j.only_keys({"format", "name", "depth_scale", "depth_intrinsics", "color_intrinsics",
               "depth_to_color", "frames", "volume"});
  std::string format = j["format"].string();
  if (format != "skelseg-scan/1") {
    j["format"].fail("unknown format \"" + format + "\" (expected \"skelseg-scan/1\")");
  }
  Scan scan;
  scan.format = format;
  scan.description = fs::absolute(json_path).lexically_normal();
  scan.root = scan.description.parent_path();
  scan.name = j.has("name") ? j["name"].string() : scan.root.filename().string();
  if (scan.name.empty()) j["name"].fail("the name is empty");
  scan.depth_scale = j["depth_scale"].positive();
  scan.depth_intrinsics = read_intrinsics(j["depth_intrinsics"]);
  scan.color_intrinsics =
      j.has("color_intrinsics") ? read_intrinsics(j["color_intrinsics"]) : scan.depth_intrinsics;
  if (j.has("depth_to_color")) scan.depth_to_color = j["depth_to_color"].rigid_transform();

  JsonRef frames = j["frames"];
  if (!frames.is_array()) frames.fail("expected an array of frames, got " + describe_json(frames.value()));
  if (frames.size() == 0) frames.fail("the scan has no frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    JsonRef f = frames[i];
    f.only_keys({"depth", "color", "camera_to_world", "time"});
    ScanFrame frame;
    frame.source = f.where();
    frame.depth = existing_file(f["depth"], scan.root, "depth");
    if (f.has("color")) frame.color = existing_file(f["color"], scan.root, "colour");
    frame.camera_to_world = f["camera_to_world"].rigid_transform();
    if (f.has("time")) frame.time = f["time"].number();
    scan.frames.push_back(std::move(frame));
  }

  if (j.has("volume")) {
    JsonRef v = j["volume"];
    v.only_keys({"origin", "size", "resolution"});
    VolumeHint hint;
    hint.origin = v["origin"].vec3();
    hint.size = v["size"].positive();
    hint.resolution = static_cast<int>(v["resolution"].integer_in(8, 2048));
    scan.volume = hint;
  }
  return scan;
}

// ---------------------------------------------------------------- text helpers

struct TextLine {
  int number = 0;  // 1-based
  std::vector<std::string> tokens;
};

// Non-empty, non-comment lines split on whitespace.
std::vector<TextLine> read_text_lines(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", is_file(path) ? "file cannot be read" : "file does not exist");
  std::vector<TextLine> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    TextLine t;
    t.number = number;
    std::istringstream s(line);
    std::string token;
    while (s >> token) t.tokens.push_back(token);
    out.push_back(std::move(t));
  }
  return out;
}

std::string line_field(int number) { return "line " + std::to_string(number); }

// A finite number, or an InputError naming the file and line.
double parse_number(const std::string& token, const fs::path& file, int line) {
  const char* begin = token.c_str();
  char* end = nullptr;
  double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0') {
    throw InputError(file.string(), line_field(line), "expected a number, got \"" + token + "\"");
  }
  if (!std::isfinite(v)) {
    throw InputError(file.string(), line_field(line), "expected a finite number, got \"" + token + "\"");
  }
  return v;
}

// A 3x3 camera matrix K (9 whitespace-separated numbers); fills fx fy cx cy.
void read_k_file(const fs::path& file, Intrinsics* k) {
  std::vector<double> v;
  for (const auto& line : read_text_lines(file))
    for (const auto& token : line.tokens) v.push_back(parse_number(token, file, line.number));
  if (v.size() != 9) {
    throw InputError(file.string(), "", "expected a 3x3 camera matrix (9 numbers), got " +
                                            std::to_string(v.size()) + " numbers");
  }
  const double tol = 1e-6;
  if (std::fabs(v[1]) > tol || std::fabs(v[3]) > tol || std::fabs(v[6]) > tol ||
      std::fabs(v[7]) > tol || std::fabs(v[8] - 1.0) > tol) {
    throw InputError(file.string(), "",
                     "expected a camera matrix [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  if (!(v[0] > 0) || !(v[4] > 0)) {
    throw InputError(file.string(), "", "expected positive focal lengths fx and fy");
  }
  k->fx = v[0];
  k->cx = v[2];
  k->fy = v[4];
  k->cy = v[5];
}

std::optional<fs::path> find_k_file(const fs::path& folder) {
  for (const char* name : {"camera-intrinsics.txt", "intrinsics.K.txt"}) {
    if (is_file(folder / name)) return folder / name;
  }
  return std::nullopt;
}

// Width and height of an image, from its header (not decoded: a header may claim any size);
// InputError naming it when it is not a readable PNG or JPEG.
cv::Size image_size(const fs::path& image, const std::string& why) {
  std::ifstream in(image, std::ios::binary);
  if (!in) throw InputError(image.string(), "", "cannot be read (needed for " + why + ")");
  std::string head(64 * 1024, '\0');  // JPEG's frame header follows its APPn segments
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  try {
    return image_size_from_header(head, image.string(), "");
  } catch (const InputError& e) {
    throw InputError(image.string(), "", e.message() + " (needed for " + why + ")");
  }
}

std::string folder_name(const fs::path& folder) {
  fs::path f = folder;
  if (f.filename().empty()) f = f.parent_path();
  return f.filename().string();
}

// ---------------------------------------------------------------- TUM RGB-D

struct Stamped {
  double time = 0;
  int line = 0;
  std::vector<std::string> tokens;
};

std::vector<Stamped> read_stamped(const fs::path& file, size_t tokens_per_line) {
  std::vector<Stamped> out;
  for (auto& line : read_text_lines(file)) {
    if (line.tokens.size() != tokens_per_line) {
      throw InputError(file.string(), line_field(line.number),
                       "expected " + std::to_string(tokens_per_line) + " fields, got " +
                           std::to_string(line.tokens.size()));
    }
    Stamped s;
    s.time = parse_number(line.tokens[0], file, line.number);
    s.line = line.number;
    s.tokens = std::move(line.tokens);
    out.push_back(std::move(s));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Stamped& a, const Stamped& b) { return a.time < b.time; });
  return out;
}

// Index of the entry nearest in time within max_difference, or -1.
int nearest(const std::vector<Stamped>& sorted, double t, double max_difference) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), t,
                             [](const Stamped& s, double v) { return s.time < v; });
  int best = -1;
  double best_dt = max_difference;
  for (auto c : {it, it == sorted.begin() ? it : it - 1}) {
    if (c == sorted.end()) continue;
    double dt = std::fabs(c->time - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<int>(c - sorted.begin());
    }
  }
  return best;
}

Scan read_tum(const fs::path& folder, const ReadScanOptions& options) {
  Scan scan;
  scan.format = "tum-rgbd";
  scan.root = fs::absolute(folder).lexically_normal();
  scan.description = scan.root;
  scan.name = folder_name(scan.root);
  scan.depth_scale = 5000.0;

  const fs::path depth_txt = scan.root / "depth.txt";
  const fs::path rgb_txt = scan.root / "rgb.txt";
  const fs::path gt_txt = scan.root / "groundtruth.txt";
  if (!is_file(gt_txt)) {
    throw InputError(gt_txt.string(), "", "file does not exist (a TUM RGB-D scan needs camera poses)");
  }
  std::vector<Stamped> depth = read_stamped(depth_txt, 2);
  std::vector<Stamped> rgb = is_file(rgb_txt) ? read_stamped(rgb_txt, 2) : std::vector<Stamped>{};
  std::vector<Stamped> poses = read_stamped(gt_txt, 8);
  if (depth.empty()) throw InputError(depth_txt.string(), "", "lists no depth frames");

  std::vector<Eigen::Isometry3d> pose_values;
  for (const auto& p : poses) {
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = parse_number(p.tokens[i + 1], gt_txt, p.line);
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // file order qx qy qz qw
    double norm = q.norm();
    if (std::fabs(norm - 1.0) > options.pose_tolerance) {
      std::ostringstream s;
      s << "the quaternion qx qy qz qw is not unit-norm (|q| = " << norm << ", tolerance "
        << options.pose_tolerance << ")";
      throw InputError(gt_txt.string(), line_field(p.line), s.str());
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = q.normalized().toRotationMatrix();
    t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    pose_values.push_back(t);
  }

  for (const auto& d : depth) {
    int pose = nearest(poses, d.time, options.tum_max_time_difference);
    if (pose < 0) continue;  // no pose close enough: the frame cannot be fused
    ScanFrame frame;
    frame.time = d.time;
    frame.camera_to_world = pose_values[pose];
    frame.source = depth_txt.string() + ":" + line_field(d.line);
    frame.depth = (scan.root / d.tokens[1]).lexically_normal();
    if (!is_file(frame.depth)) {
      throw InputError(depth_txt.string(), line_field(d.line),
                       "the depth image " + frame.depth.string() + " does not exist");
    }
    int color = nearest(rgb, d.time, options.tum_max_time_difference);
    if (color >= 0) {
      frame.color = (scan.root / rgb[color].tokens[1]).lexically_normal();
      if (!is_file(frame.color)) {
        throw InputError(rgb_txt.string(), line_field(rgb[color].line),
                         "the colour image " + frame.color.string() + " does not exist");
      }
    }
    scan.frames.push_back(std::move(frame));
  }
  if (scan.frames.empty()) {
    std::ostringstream s;
    s << "none of the " << depth.size() << " depth frames has a pose in "
      << gt_txt.filename().string() << " within " << options.tum_max_time_difference << " s";
    throw InputError(depth_txt.string(), "", s.str());
  }

  cv::Size size = image_size(scan.frames[0].depth, "the image size");
  scan.depth_intrinsics.width = size.width;
  scan.depth_intrinsics.height = size.height;
  if (auto k_file = find_k_file(scan.root)) {
    read_k_file(*k_file, &scan.depth_intrinsics);
  } else {
    if (size.width != 640 || size.height != 480) {
      throw InputError(scan.frames[0].depth.string(), "",
                       "TUM's default intrinsics are for 640x480 images, this one is " +
                           std::to_string(size.width) + "x" + std::to_string(size.height) +
                           ": give intrinsics.K.txt (a 3x3 camera matrix) in the scan folder");
    }
    // TUM's published default for its Kinect recordings (the ROS default calibration).
    scan.depth_intrinsics.fx = 525.0;
    scan.depth_intrinsics.fy = 525.0;
    scan.depth_intrinsics.cx = 319.5;
    scan.depth_intrinsics.cy = 239.5;
  }
  scan.color_intrinsics = scan.depth_intrinsics;
  return scan;
}

// ---------------------------------------------------------------- 7-Scenes / 3DMatch

Eigen::Isometry3d read_pose_file(const fs::path& file, double tolerance) {
  std::vector<double> v;
  for (const auto& line : read_text_lines(file))
    for (const auto& token : line.tokens) v.push_back(parse_number(token, file, line.number));
  if (v.size() != 16) {
    throw InputError(file.string(), "", "expected a 4x4 camera-to-world matrix (16 numbers), got " +
                                            std::to_string(v.size()) + " numbers");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
  std::string problem = rigid_transform_problem(m, tolerance);
  if (!problem.empty()) throw InputError(file.string(), "", problem);
  return to_isometry(m);
}

// The frame number of "frame-<digits>.depth.png", or nullopt for any other name. Matched by
// hand, not std::regex: a folder lists thousands of frames, and a number too long for
// long long is a clear error here instead of std::stoll's out_of_range.
std::optional<long long> seven_scenes_frame_number(const fs::path& file) {
  const std::string name = file.filename().string();
  static const std::string prefix = "frame-", suffix = ".depth.png";
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return std::nullopt;
  const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return std::nullopt;
  const size_t first = std::min(digits.find_first_not_of('0'), digits.size() - 1);  // zero padding is fine
  if (digits.size() - first > 18) throw InputError(file.string(), "", "the frame number has more than 18 digits");
  return std::stoll(digits.substr(first));
}

std::map<long long, fs::path> seven_scenes_depth_files(const fs::path& folder) {
  std::map<long long, fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::optional<long long> number = seven_scenes_frame_number(entry.path());
    if (!number) continue;
    const auto [it, added] = out.emplace(*number, entry.path());
    if (!added)
      throw InputError(entry.path().string(), "",
                       "frame number " + std::to_string(*number) + " is also " + it->second.filename().string());
  }
  return out;
}

Scan read_seven_scenes(const fs::path& folder, const ReadScanOptions& options) {
  Scan scan;
  scan.format = "7scenes";
  scan.root = fs::absolute(folder).lexically_normal();
  scan.description = scan.root;
  scan.name = folder_name(scan.root);
  scan.depth_scale = 1000.0;

  auto depth_files = seven_scenes_depth_files(scan.root);
  for (const auto& [number, depth] : depth_files) {
    std::string stem = depth.filename().string();
    stem = stem.substr(0, stem.size() - std::string(".depth.png").size());
    fs::path pose = scan.root / (stem + ".pose.txt");
    if (!is_file(pose)) {
      throw InputError(pose.string(), "", "file does not exist (every depth frame needs its pose)");
    }
    ScanFrame frame;
    frame.depth = depth;
    frame.source = pose.string();
    frame.camera_to_world = read_pose_file(pose, options.pose_tolerance);
    fs::path color = scan.root / (stem + ".color.png");
    if (is_file(color)) frame.color = color;
    scan.frames.push_back(std::move(frame));
  }

  auto k_file = find_k_file(scan.root);
  if (!k_file) {
    throw InputError(scan.root.string(), "",
                     "a 7-Scenes/3DMatch folder needs camera-intrinsics.txt or intrinsics.K.txt "
                     "(a 3x3 camera matrix)");
  }
  cv::Size size = image_size(scan.frames[0].depth, "the image size");
  scan.depth_intrinsics.width = size.width;
  scan.depth_intrinsics.height = size.height;
  read_k_file(*k_file, &scan.depth_intrinsics);
  scan.color_intrinsics = scan.depth_intrinsics;
  return scan;
}

}  // namespace

Scan read_scan(const fs::path& path, const ReadScanOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "", "the scan does not exist");
  if (!fs::is_directory(path, ec)) return read_skelseg_scan(path);
  if (is_file(path / "scan.json")) return read_skelseg_scan(path / "scan.json");
  if (is_file(path / "depth.txt") || is_file(path / "rgb.txt")) {
    if (!is_file(path / "depth.txt")) {
      throw InputError((path / "depth.txt").string(), "", "file does not exist (TUM RGB-D layout)");
    }
    return read_tum(path, options);
  }
  if (!seven_scenes_depth_files(path).empty()) return read_seven_scenes(path, options);
  throw InputError(path.string(), "",
                   "not a scan folder: expected scan.json (skelseg-scan/1), rgb.txt + depth.txt + "
                   "groundtruth.txt (TUM RGB-D), or frame-XXXXXX.depth.png + .pose.txt files "
                   "(7-Scenes/3DMatch)");
}

}  // namespace skelseg
