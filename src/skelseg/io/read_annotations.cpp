#include "skelseg/io/read_annotations.h"

#include <algorithm>
#include <climits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "skelseg/core/edit_distance.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/skeleton/skeleton_template.h"

namespace skelseg {

namespace {

// " (did you mean \"x\"?)" for the closest candidate that is plausibly a typo, else "".
std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    size_t d = edit_distance(name, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best.empty() ? "" : " (did you mean \"" + best + "\"?)";
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "\"" : ", \"") + n + "\"";
  return out;
}

GroundAnnotation read_ground(const JsonRef& j) {
  j.only_keys({"clicks", "points", "plane"});
  std::vector<std::string> given;
  for (const char* key : {"clicks", "points", "plane"})
    if (j.has(key)) given.emplace_back(key);
  if (given.empty()) j.fail("expected one of \"clicks\", \"points\" or \"plane\"");
  if (given.size() > 1) {
    j.fail("give only one of \"clicks\", \"points\" or \"plane\", got " + quoted_list(given));
  }
  GroundAnnotation g;
  if (j.has("clicks")) {
    g.clicks = read_clicks(j["clicks"], 3, "a plane needs 3 points");
  } else if (j.has("points")) {
    JsonRef points = j["points"];
    if (!points.is_array()) points.fail("expected an array of [x, y, z], got " + describe_json(points.value()));
    if (points.size() < 3) {
      points.fail("expected 3 or more points (a plane needs 3), got " + std::to_string(points.size()));
    }
    for (size_t i = 0; i < points.size(); ++i) g.points.push_back(points[i].vec3());
  } else {
    JsonRef plane = j["plane"];
    Eigen::Vector4d p = plane.vec4();
    double n = p.head<3>().norm();
    if (!(n > 1e-12)) plane.fail("the plane's normal (a, b, c) is zero");
    g.plane = p / n;
  }
  return g;
}

NodeAnnotation read_node(const JsonRef& j) {
  NodeAnnotation node;
  node.source = j.where();
  if (!j.is_object()) j.fail("expected an object, got " + describe_json(j.value()));
  j.only_keys({"clicks", "position", "radius"});
  if (!j.has("clicks") && !j.has("position")) {
    j.fail("a node needs \"clicks\" (in two or more frames) or a \"position\"");
  }
  if (j.has("clicks")) {
    JsonRef clicks = j["clicks"];
    node.clicks = read_clicks(clicks, 2, "a node is triangulated from two or more frames");
    std::set<int> frames;
    for (const auto& c : node.clicks) frames.insert(c.frame);
    if (frames.size() < 2) {
      clicks.fail("all clicks are in frame " + std::to_string(*frames.begin()) +
                  ": a node needs clicks in at least 2 different frames to be triangulated");
    }
  }
  if (j.has("position")) node.position = j["position"].vec3();
  if (j.has("radius")) node.radius = j["radius"].positive();
  return node;
}

SkeletonTree read_inline_tree(const JsonRef& j) {
  if (!j.is_array()) j.fail("expected an array of [name, parent or null], got " + describe_json(j.value()));
  if (j.size() == 0) j.fail("the tree has no nodes");
  SkeletonTree tree;
  std::vector<std::string> parent_names;
  std::vector<std::string> parent_pointers;
  for (size_t i = 0; i < j.size(); ++i) {
    JsonRef entry = j[i];
    if (!entry.is_array() || entry.size() != 2) {
      entry.fail("expected [name, parent] (parent null for the root), got " +
                 describe_json(entry.value()));
    }
    std::string name = entry[0].string();
    if (name.empty()) entry[0].fail("a node name is empty");
    if (tree.index_of(name) >= 0) entry[0].fail("node \"" + name + "\" is declared twice");
    tree.names.push_back(name);
    parent_names.push_back(entry[1].is_null() ? "" : entry[1].string());
    if (!entry[1].is_null() && parent_names.back().empty()) {
      entry[1].fail("a parent name is empty (use null for the root)");
    }
  }
  for (size_t i = 0; i < parent_names.size(); ++i) {
    if (parent_names[i].empty()) {
      tree.parent.push_back(-1);
      continue;
    }
    int p = tree.index_of(parent_names[i]);
    if (p < 0) {
      j[i][1].fail("unknown parent \"" + parent_names[i] + "\": no node of the tree has that name" +
                   suggestion(parent_names[i], tree.names));
    }
    tree.parent.push_back(p);
  }
  std::string problem = check_tree(tree);
  if (!problem.empty()) j.fail(problem);
  return tree;
}

}  // namespace

namespace {

Click read_click(const JsonRef& j) {
  j.only_keys({"frame", "pixel"});
  Click c;
  c.frame = static_cast<int>(j["frame"].integer_in(0, INT_MAX));
  c.pixel = j["pixel"].vec2();
  c.source = j.where();
  return c;
}

}  // namespace

std::vector<Click> read_clicks(const JsonRef& j, size_t at_least, const char* why) {
  if (!j.is_array()) j.fail("expected an array of clicks, got " + describe_json(j.value()));
  if (j.size() < at_least) {
    j.fail("expected " + std::to_string(at_least) + " or more clicks (" + why + "), got " +
           std::to_string(j.size()));
  }
  std::vector<Click> clicks;
  for (size_t i = 0; i < j.size(); ++i) clicks.push_back(read_click(j[i]));
  return clicks;
}


Annotations read_annotations(const std::filesystem::path& file) { return read_annotations(read_json_file(file), file); }

Annotations read_annotations(const nlohmann::json& doc, const std::filesystem::path& file) {
  JsonRef j(doc, file.string());
  if (!j.is_object()) j.fail("expected a JSON object, got " + describe_json(doc));
  j.only_keys({"format", "ground", "skeleton"});
  std::string format = j["format"].string();
  if (format != "skelseg-annotations/1") {
    j["format"].fail("unknown format \"" + format + "\" (expected \"skelseg-annotations/1\")");
  }
  Annotations a;
  a.file = file;
  a.ground = read_ground(j["ground"]);

  JsonRef skeleton = j["skeleton"];
  skeleton.only_keys({"template", "tree", "nodes"});
  const bool has_template = skeleton.has("template"), has_tree = skeleton.has("tree");
  if (has_template == has_tree) {
    skeleton.fail(has_template ? "give either \"template\" or \"tree\", not both"
                               : "expected \"template\" (humanoid or quadruped) or an inline \"tree\"");
  }
  std::string origin;  // for messages: "the humanoid template" or "the tree"
  if (has_template) {
    JsonRef t = skeleton["template"];
    a.skeleton_template = t.string();
    try {
      a.tree = skeleton_template(a.skeleton_template);
    } catch (const std::invalid_argument&) {
      t.fail("unknown skeleton template \"" + a.skeleton_template + "\" (expected one of " +
             quoted_list(skeleton_template_names()) + ")" +
             suggestion(a.skeleton_template, skeleton_template_names()));
    }
    origin = "the " + a.skeleton_template + " template";
  } else {
    a.tree = read_inline_tree(skeleton["tree"]);
    origin = "the tree (/skeleton/tree)";
  }

  JsonRef nodes = skeleton["nodes"];
  if (!nodes.is_object()) nodes.fail("expected an object of nodes, got " + describe_json(nodes.value()));
  std::vector<std::string> given = nodes.keys();
  std::vector<std::string> missing;
  for (const auto& name : a.tree.names)
    if (std::find(given.begin(), given.end(), name) == given.end()) missing.push_back(name);
  // Unknown names first: a misspelling then gets the suggestion of the name it stands for.
  for (const auto& name : given) {
    if (a.tree.index_of(name) < 0) {
      nodes[name].fail("unknown node \"" + name + "\": not a node of " + origin +
                       suggestion(name, missing));
    }
  }
  if (!missing.empty()) {
    nodes.fail("node \"" + missing.front() + "\" of " + origin + " is missing" +
               (missing.size() > 1 ? " (missing: " + quoted_list(missing) + ")" : std::string()) +
               "; every node needs clicks or a position");
  }
  for (const auto& name : a.tree.names) a.nodes.push_back(read_node(nodes[name]));
  return a;
}

void check_annotations_against_scan(const Annotations& annotations, const Scan& scan) {
  const std::string file = annotations.file.string();
  const std::string prefix = file + ":";
  auto check = [&](const Click& c) {
    std::string field = c.source.compare(0, prefix.size(), prefix) == 0
                            ? c.source.substr(prefix.size())
                            : c.source;
    if (c.frame < 0 || static_cast<size_t>(c.frame) >= scan.frames.size()) {
      throw InputError(file, field,
                       "frame " + std::to_string(c.frame) + " is not in the scan " +
                           scan.description.string() + ", which has " +
                           std::to_string(scan.frames.size()) + " frames (0 to " +
                           std::to_string(static_cast<long>(scan.frames.size()) - 1) + ")");
    }
    const Intrinsics& k = scan.color_intrinsics;
    if (!k.contains(c.pixel)) {
      std::ostringstream s;
      s << "pixel (" << c.pixel.x() << ", " << c.pixel.y() << ") lies outside the " << k.width
        << "x" << k.height << " colour image of frame " << c.frame;
      throw InputError(file, field, s.str());
    }
  };
  for (const auto& c : annotations.ground.clicks) check(c);
  for (const auto& node : annotations.nodes)
    for (const auto& c : node.clicks) check(c);
}

}  // namespace skelseg
