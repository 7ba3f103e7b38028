#include "skelseg/annotate/answer_annotate_request.h"

#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "skelseg/annotate/annotate_web_files.h"
#include "skelseg/cleanup/ground_plane_from_annotations.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/fusion/choose_volume_grid.h"
#include "skelseg/io/encode_jpeg.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/write_file_atomically.h"
#include "skelseg/skeleton/skeleton_template.h"
#include "skelseg/skeleton/triangulate_node.h"

namespace skelseg {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kBody = "request body";
constexpr int kThumbWidth = 160;

HttpReply json_reply(int status, const json& j) { return {status, "application/json", j.dump()}; }

HttpReply error_reply(int status, const std::string& file, const std::string& field, const std::string& message) {
  const std::string text = file.empty() ? message : file + (field.empty() ? "" : ":" + field) + ": " + message;
  return json_reply(status, {{"error", {{"file", file}, {"field", field}, {"message", message}, {"text", text}}}});
}

HttpReply input_error_reply(const InputError& e) { return error_reply(400, e.file(), e.field(), e.message()); }

json vec_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// Clicks in frames of the scan and pixels inside its colour image, as
// check_annotations_against_scan says it of a file.
void check_clicks(const std::vector<Click>& clicks, const Scan& scan) {
  for (const Click& c : clicks) {
    if (size_t(c.frame) >= scan.frames.size())
      throw InputError(kBody, c.source.substr(c.source.find(':') + 1),
                       "frame " + std::to_string(c.frame) + " is not in the scan (it has " +
                           std::to_string(scan.frames.size()) + " frames)");
    if (!scan.color_intrinsics.contains(c.pixel))
      throw InputError(kBody, c.source.substr(c.source.find(':') + 1), "pixel outside the colour image");
  }
}

std::vector<Click> body_clicks(const HttpRequest& request, const Scan& scan, size_t at_least, const char* why) {
  const json body = parse_json_text(request.body, kBody);
  const JsonRef j(body, kBody);
  if (!j.is_object()) j.fail("expected an object {\"clicks\": [...]}");
  j.only_keys({"clicks"});
  std::vector<Click> clicks = read_clicks(j["clicks"], at_least, why);
  check_clicks(clicks, scan);
  return clicks;
}

// Where a world point falls in every colour frame: its pixel and pixels per metre at its
// depth (a node's radius circle), null where it is behind the camera or off the image.
json projections(const Scan& scan, const Eigen::Vector3d& world) {
  json out = json::array();
  for (size_t f = 0; f < scan.frames.size(); ++f) {
    const Eigen::Vector3d cam = scan.color_camera_to_world(f).inverse() * world;
    Eigen::Vector2d pixel;
    if (cam.z() <= 1e-6 || !scan.color_intrinsics.project(cam, &pixel)) {
      out.push_back(nullptr);
      continue;
    }
    out.push_back({{"pixel", {pixel.x(), pixel.y()}}, {"px_per_m", scan.color_intrinsics.fx / cam.z()},
                   {"inside", scan.color_intrinsics.contains(pixel)}});
  }
  return out;
}

HttpReply node_reply(const AnnotateSession& session, const HttpRequest& request) {
  NodeAnnotation node;
  node.clicks = body_clicks(request, session.scan, 2, "a node is triangulated from two or more frames");
  node.source = std::string(kBody) + ":/clicks";
  const TriangulatedNode t = triangulate_node(node, session.scan);
  json flagged = json::array();
  for (size_t i = 0; i < t.reprojection_px.size(); ++i)
    if (t.reprojection_px[i] > session.settings.max_reprojection_px) flagged.push_back(i);
  return json_reply(200, {{"position", vec_json(t.position)},
                          {"reprojection_px", t.reprojection_px},
                          {"max_reprojection_px", session.settings.max_reprojection_px},
                          {"flagged", flagged},
                          {"frames", projections(session.scan, t.position)}});
}

// A square grid on the plane around the point the cameras look at, drawn per frame as
// polylines of pixels (a line's points behind the camera or off the image split it).
json ground_grid(const Scan& scan, const GroundPlane& plane) {
  std::vector<Eigen::Isometry3d> poses;
  for (size_t f = 0; f < scan.frames.size(); ++f) poses.push_back(scan.color_camera_to_world(f));
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  try {
    centre = closest_point_to_optical_axes(poses);
  } catch (const InputError&) {
    for (const auto& p : poses) centre += p.translation() / double(poses.size());
  }
  centre -= plane.signed_distance(centre) * plane.normal;
  const double half = scan.volume ? scan.volume->size / 2 : 0.15;
  const Eigen::Vector3d u = plane.normal.unitOrthogonal(), v = plane.normal.cross(u);
  constexpr int kLines = 9, kSamples = 24;
  json frames = json::array();
  for (size_t f = 0; f < scan.frames.size(); ++f) {
    const Eigen::Isometry3d world_to_camera = poses[f].inverse();
    json lines = json::array();
    for (int axis = 0; axis < 2; ++axis)
      for (int k = 0; k < kLines; ++k) {
        const double across = -half + 2 * half * k / (kLines - 1);
        json line = json::array();
        for (int s = 0; s <= kSamples; ++s) {
          const double along = -half + 2 * half * s / kSamples;
          const Eigen::Vector3d p = centre + (axis == 0 ? across * u + along * v : along * u + across * v);
          const Eigen::Vector3d cam = world_to_camera * p;
          Eigen::Vector2d pixel;
          if (cam.z() > 1e-6 && scan.color_intrinsics.project(cam, &pixel)) {
            line.push_back({std::round(pixel.x() * 10) / 10, std::round(pixel.y() * 10) / 10});
          } else if (!line.empty()) {
            lines.push_back(line);
            line = json::array();
          }
        }
        if (line.size() > 1) lines.push_back(line);
      }
    frames.push_back(lines);
  }
  return frames;
}

HttpReply ground_reply(const AnnotateSession& session, const HttpRequest& request) {
  Annotations a;
  a.file = kBody;
  a.ground.clicks = body_clicks(request, session.scan, 3, "a plane needs 3 points");
  const GroundPlane plane = ground_plane_from_annotations(a, session.scan);
  return json_reply(200, {{"plane", {plane.normal.x(), plane.normal.y(), plane.normal.z(), plane.offset}},
                          {"rms_m", plane.rms},
                          {"inliers", plane.inliers},
                          {"rejected", plane.rejected},
                          {"grid", ground_grid(session.scan, plane)}});
}

// The body checked as `skelseg run` checks an annotations file (read_annotations, then
// against the scan), errors naming the target file "(not saved)". Returns the text to save.
std::string checked_annotations_text(const AnnotateSession& session, const HttpRequest& request,
                                     const fs::path& target) {
  const json body = parse_json_text(request.body, kBody);
  check_annotations_against_scan(read_annotations(body, target.string() + " (not saved)"), session.scan);
  return body.dump(2) + "\n";
}

HttpReply save_reply(AnnotateSession& session, const HttpRequest& request) {
  const fs::path& target = session.settings.annotations;
  const std::string text = checked_annotations_text(session, request, target);
  write_file_atomically(target.string(), text);
  return json_reply(200, {{"saved", target.string()}, {"bytes", text.size()}});
}

HttpReply run_reply(AnnotateSession& session, const HttpRequest& request) {
  // Only the JSON is checked here; the run itself checks the rest, as `skelseg run` does,
  // and its error comes back in /api/status.
  const json body = parse_json_text(request.body, kBody);
  if (!body.is_object()) throw InputError(kBody, "", "expected an annotations object");
  std::lock_guard<std::mutex> lock(session.mutex);
  if (session.run.stopping) return error_reply(503, "", "", "the server is stopping");
  session.run.pending = body.dump(2) + "\n";
  if (session.run.state != "running") session.run.state = "queued";
  session.wake.notify_all();
  return json_reply(202, {{"state", session.run.state}, {"started", session.run.started}});
}

HttpReply status_reply(AnnotateSession& session) {
  std::lock_guard<std::mutex> lock(session.mutex);
  return json_reply(200, {{"state", session.run.state},
                          {"pending", session.run.pending.has_value()},
                          {"started", session.run.started},
                          {"finished", session.run.finished},
                          {"last", session.run.last}});
}

json tree_json(const SkeletonTree& tree) {
  json nodes = json::array();
  for (int n = 0; n < tree.size(); ++n)
    nodes.push_back({tree.names[size_t(n)], tree.parent[size_t(n)] < 0 ? json(nullptr) : json(tree.names[size_t(tree.parent[size_t(n)])])});
  return nodes;
}

HttpReply scan_reply(const AnnotateSession& session) {
  const Scan& scan = session.scan;
  json templates = json::object();
  for (const std::string& name : skeleton_template_names()) templates[name] = tree_json(skeleton_template(name));
  json saved = nullptr;
  std::error_code ec;
  if (fs::exists(session.settings.annotations, ec)) saved = read_json_file(session.settings.annotations);
  int with_color = 0;
  for (const ScanFrame& f : scan.frames) with_color += !f.color.empty();
  return json_reply(200, {{"name", scan.name},
                          {"frames", scan.frames.size()},
                          {"frames_with_color", with_color},
                          {"color", {{"width", scan.color_intrinsics.width},
                                     {"height", scan.color_intrinsics.height},
                                     {"fx", scan.color_intrinsics.fx},
                                     {"fy", scan.color_intrinsics.fy}}},
                          {"thumb_width", kThumbWidth},
                          {"templates", templates},
                          {"max_reprojection_px", session.settings.max_reprojection_px},
                          {"annotations_file", session.settings.annotations.string()},
                          {"annotations", saved}});
}

// "/api/frame/12" -> 12 when the rest is a frame index of the scan, else -1.
long frame_index(const std::string& rest, size_t frames) {
  if (rest.empty() || rest.size() > 9 || rest.find_first_not_of("0123456789") != std::string::npos) return -1;
  const long n = std::stol(rest);
  return size_t(n) < frames ? n : -1;
}

HttpReply image_reply(AnnotateSession& session, const std::string& kind, long frame) {
  const std::string key = kind + "/" + std::to_string(frame);
  {
    std::lock_guard<std::mutex> lock(session.mutex);
    if (auto it = session.image_cache.find(key); it != session.image_cache.end()) return {200, "image/jpeg", it->second};
  }
  cv::Mat rgb = load_color(session.scan, size_t(frame));
  if (rgb.empty()) return error_reply(404, "", "", "frame " + std::to_string(frame) + " has no colour image");
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (kind == "thumb" && bgr.cols > kThumbWidth) {
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(), double(kThumbWidth) / bgr.cols, double(kThumbWidth) / bgr.cols, cv::INTER_AREA);
    bgr = small;
  }
  JpegEncodeOptions o;
  o.quality = kind == "thumb" ? 80 : 92;
  std::string bytes = encode_jpeg(bgr, o);
  std::lock_guard<std::mutex> lock(session.mutex);
  session.image_cache[key] = bytes;
  return {200, "image/jpeg", std::move(bytes)};
}

// A file of the last live run's result folder by its bare name (the report's links:
// report.html, NAME.glb, NAME.fbx, report.json): no folders, no hidden names, regular
// files only (a symlink is not followed).
}  // namespace

void cache_thumbnail(AnnotateSession& session, size_t frame) {
  if (!session.scan.frames.at(frame).color.empty()) image_reply(session, "thumb", long(frame));
}

namespace {

HttpReply result_reply(const AnnotateSession& session, const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name.find('\\') != std::string::npos || name[0] == '.')
    return error_reply(404, "", "", "no such result file: " + name);
  const fs::path file = session.settings.out / "result" / name;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(file, ec)))
    return error_reply(404, "", "", name == "report.html" ? "no live run has finished yet" : "no such result file: " + name);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string ext = file.extension().string();
  const std::string type = ext == ".html" ? "text/html; charset=utf-8"
                           : ext == ".json" ? "application/json"
                           : ext == ".glb" ? "model/gltf-binary"
                                           : "application/octet-stream";
  return {200, type, bytes.str()};
}

}  // namespace

HttpReply answer_annotate_request(AnnotateSession& session, const HttpRequest& request) {
  const std::string& path = request.path;
  const bool get = request.method == "GET", post = request.method == "POST";
  auto wrong_method = [&](const char* allowed) {
    return error_reply(405, "", "", request.method + " " + path + ": only " + allowed);
  };
  // Another site's page in the same browser must not drive this one: a Host other than a
  // loopback name (DNS rebinding) is refused, and so is a POST that is not JSON (a form
  // or a "simple" cross-site request cannot send application/json without a preflight,
  // which this server never answers).
  if (!session.settings.allow_remote) {
    auto it = request.headers.find("host");
    if (it != request.headers.end()) {
      const std::string host = it->second.substr(0, it->second.rfind(':') == std::string::npos || it->second.back() == ']'
                                                         ? std::string::npos
                                                         : it->second.rfind(':'));
      if (host != "localhost" && host.rfind("127.", 0) != 0 && host != "[::1]")
        return error_reply(403, "", "", "Host \"" + it->second + "\" is not this machine (pass --allow-remote to serve it)");
    }
  }
  if (post) {
    auto it = request.headers.find("content-type");
    const std::string type = it == request.headers.end() ? "" : it->second.substr(0, it->second.find(';'));
    if (type != "application/json")
      return error_reply(415, "", "", "POST " + path + ": expected Content-Type: application/json, got \"" + type + "\"");
  }
  try {
    if (path == "/" || path == "/index.html" || path == "/annotate.js" || path == "/annotate.css") {
      if (!get) return wrong_method("GET");
      const WebFile file = annotate_web_file(path == "/" ? "/index.html" : path);
      return {200, file.content_type, file.bytes};
    }
    if (path == "/api/scan") return get ? scan_reply(session) : wrong_method("GET");
    if (path == "/api/status") return get ? status_reply(session) : wrong_method("GET");
    if (path.compare(0, 12, "/api/result/") == 0) return get ? result_reply(session, path.substr(12)) : wrong_method("GET");
    for (const char* kind : {"frame", "thumb"}) {
      const std::string prefix = std::string("/api/") + kind + "/";
      if (path.compare(0, prefix.size(), prefix) != 0) continue;
      const long frame = frame_index(path.substr(prefix.size()), session.scan.frames.size());
      if (frame < 0) return error_reply(404, "", "", "no such frame: " + path);
      return get ? image_reply(session, kind, frame) : wrong_method("GET");
    }
    if (path == "/api/node") return post ? node_reply(session, request) : wrong_method("POST");
    if (path == "/api/ground") return post ? ground_reply(session, request) : wrong_method("POST");
    if (path == "/api/save") return post ? save_reply(session, request) : wrong_method("POST");
    if (path == "/api/run") return post ? run_reply(session, request) : wrong_method("POST");
    return error_reply(404, "", "", "no such page or API: " + path);
  } catch (const InputError& e) {
    return input_error_reply(e);
  }
}

}  // namespace skelseg
