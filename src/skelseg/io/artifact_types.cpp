#include "skelseg/io/artifact_types.h"

#include <nlohmann/json.hpp>

#include "skelseg/core/digest.h"
#include "skelseg/core/error.h"

namespace skelseg {

namespace {
void feed_intrinsics(Digest& d, const Intrinsics& k) {
  d.u64(static_cast<uint64_t>(k.width)).u64(static_cast<uint64_t>(k.height));
  d.f64(k.fx).f64(k.fy).f64(k.cx).f64(k.cy).u64(k.distortion.size());
  for (double c : k.distortion) d.f64(c);
}
void feed_pose(Digest& d, const Eigen::Isometry3d& t) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) d.f64(t.matrix()(r, c));
}
}  // namespace

std::string ArtifactTraits<Scan>::serialize(const Scan& scan) {
  nlohmann::json j = {{"format", scan.format}, {"name", scan.name}, {"root", scan.root.string()},
                      {"frames", scan.frames.size()}};
  return j.dump();
}

Scan ArtifactTraits<Scan>::deserialize(const std::string&) {
  throw InternalError("a scan is a job input and is never read back from the cache");
}

std::string ArtifactTraits<Scan>::digest(const Scan& scan) {
  Digest d;
  d.text("scan").text(scan.format).text(scan.name).f64(scan.depth_scale);
  feed_intrinsics(d, scan.depth_intrinsics);
  feed_intrinsics(d, scan.color_intrinsics);
  feed_pose(d, scan.depth_to_color);
  d.u64(scan.volume ? 1 : 0);
  if (scan.volume) {
    d.f64(scan.volume->origin.x()).f64(scan.volume->origin.y()).f64(scan.volume->origin.z());
    d.f64(scan.volume->size).u64(static_cast<uint64_t>(scan.volume->resolution));
  }
  d.u64(scan.frames.size());
  for (const ScanFrame& f : scan.frames) {
    feed_pose(d, f.camera_to_world);
    d.f64(f.time);
    d.file(f.depth);
    d.u64(f.color.empty() ? 0 : 1);
    if (!f.color.empty()) d.file(f.color);
  }
  return d.hex();
}

std::string ArtifactTraits<Annotations>::serialize(const Annotations& a) {
  nlohmann::json j = {{"file", a.file.string()}, {"template", a.skeleton_template},
                      {"nodes", a.tree.names}};
  return j.dump();
}

Annotations ArtifactTraits<Annotations>::deserialize(const std::string&) {
  throw InternalError("annotations are a job input and are never read back from the cache");
}

std::string ArtifactTraits<Annotations>::digest(const Annotations& a) {
  Digest d;
  d.text("annotations").file(a.file);
  return d.hex();
}

std::string ArtifactTraits<Annotations>::digest_for(const Annotations& a, const std::string& slice) {
  if (slice == "clicks") {
    // The report's node frames read the nodes' clicks only (not positions or radii given
    // in the file: those reach it through the skeleton).
    Digest d;
    d.text("annotations clicks").u64(a.nodes.size());
    for (const NodeAnnotation& n : a.nodes) {
      d.u64(n.clicks.size());
      for (const Click& c : n.clicks) d.u64(uint64_t(int64_t(c.frame))).f64(c.pixel.x()).f64(c.pixel.y());
    }
    return d.hex();
  }
  if (slice != "ground") return digest(a);  // the fan-out of bones never reads annotations
  Digest d;
  d.text("annotations ground");
  const GroundAnnotation& g = a.ground;
  d.u64(g.clicks.size());
  for (const Click& c : g.clicks) d.u64(uint64_t(int64_t(c.frame))).f64(c.pixel.x()).f64(c.pixel.y());
  d.u64(g.points.size());
  for (const Eigen::Vector3d& p : g.points) d.f64(p.x()).f64(p.y()).f64(p.z());
  d.u64(g.plane ? 1 : 0);
  if (g.plane) d.f64((*g.plane)[0]).f64((*g.plane)[1]).f64((*g.plane)[2]).f64((*g.plane)[3]);
  return d.hex();
}

}  // namespace skelseg
