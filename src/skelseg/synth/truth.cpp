#include "skelseg/synth/truth.h"

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"

namespace skelseg {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json matrix_json(const Eigen::Matrix4d& m) {
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(m(r, c));
  return a;
}

void put_u32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}
uint32_t get_u32(const char* p) {
  uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(static_cast<unsigned char>(p[k])) << (8 * k);
  return v;
}
uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
float bits_float(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

constexpr const char* kSideFile = "truth_surface.bin";

}  // namespace

double Truth::distance_to_surface(const Eigen::Vector3d& p_world) const {
  return toy_sdf(model, world_to_model * p_world);
}

double Truth::distance_to_slab(const Eigen::Vector3d& p_world) const {
  return slab_sdf(model, world_to_model * p_world);
}

int Truth::label_at(const Eigen::Vector3d& p_world) const {
  int nearest = -1;
  toy_sdf(model, world_to_model * p_world, &nearest);
  return nearest < 0 ? -1 : model.primitives[nearest].bone;
}

void write_truth(const Truth& t, const std::filesystem::path& truth_json) {
  json j;
  j["format"] = "skelseg-truth/1";
  j["toy"] = t.toy;
  j["seed"] = t.seed;
  j["scan_name"] = t.scan_name;
  j["world_to_model"] = matrix_json(t.world_to_model.matrix());
  j["ground_plane_world"] = json::array({t.ground_plane_world[0], t.ground_plane_world[1],
                                         t.ground_plane_world[2], t.ground_plane_world[3]});
  j["template"] = t.model.kind;
  json nodes = json::array();
  for (int i = 0; i < t.model.tree.size(); ++i) {
    const int parent = t.model.tree.parent[i];
    nodes.push_back({{"name", t.model.tree.names[i]},
                     {"parent", parent < 0 ? json(nullptr) : json(t.model.tree.names[parent])},
                     {"position_world", vec(t.nodes_world[i])},
                     {"position_model", vec(t.model.nodes[i])},
                     {"radius", t.model.node_radii[i]}});
  }
  j["nodes"] = nodes;
  json bones = json::array();
  for (size_t b = 0; b < t.bones.size(); ++b) {
    bones.push_back({{"name", t.bone_names[b]},
                     {"parent", t.model.tree.names[t.bones[b].first]},
                     {"child", t.model.tree.names[t.bones[b].second]},
                     {"color_rgb", vec(t.bone_colors[b])}});
  }
  j["bones"] = bones;
  json prims = json::array();
  for (const auto& p : t.model.primitives) {
    prims.push_back({{"name", p.name}, {"bone", p.bone}, {"a", vec(p.a)}, {"ra", p.ra},
                     {"b", vec(p.b)}, {"rb", p.rb}});
  }
  j["primitives"] = prims;
  j["slab_model"] = {{"min", vec(t.model.slab_min)}, {"max", vec(t.model.slab_max)}};
  j["surface_samples"] = {{"file", kSideFile},
                          {"count", t.surface_points.size()},
                          {"record", "little-endian float32 x, y, z (world, m), int32 bone label"}};

  std::ofstream out(truth_json, std::ios::binary);
  out << j.dump(1) << "\n";
  if (!out) throw InternalError("cannot write " + truth_json.string());

  std::string bin;
  bin.reserve(t.surface_points.size() * 16);
  for (size_t i = 0; i < t.surface_points.size(); ++i) {
    for (int k = 0; k < 3; ++k) put_u32(bin, float_bits(t.surface_points[i][k]));
    put_u32(bin, static_cast<uint32_t>(t.surface_labels[i]));
  }
  const auto bin_path = truth_json.parent_path() / kSideFile;
  std::ofstream bout(bin_path, std::ios::binary);
  bout.write(bin.data(), static_cast<std::streamsize>(bin.size()));
  if (!bout) throw InternalError("cannot write " + bin_path.string());
}

Truth read_truth(const std::filesystem::path& truth_json) {
  const json doc = read_json_file(truth_json);
  const std::string file = truth_json.string();
  JsonRef root(doc, file);
  if (root["format"].string() != "skelseg-truth/1") root["format"].fail("expected \"skelseg-truth/1\"");
  Truth t;
  t.toy = root["toy"].string();
  if (!root["seed"].value().is_number_unsigned()) root["seed"].fail("expected an unsigned integer");
  t.seed = root["seed"].value().get<uint64_t>();
  t.scan_name = root["scan_name"].string();
  t.world_to_model = root["world_to_model"].rigid_transform(1e-9);
  t.ground_plane_world = root["ground_plane_world"].vec4();

  t.model.kind = root["template"].string();
  t.model.tree = toy_skeleton(t.model.kind);
  const JsonRef nodes = root["nodes"];
  if (nodes.size() != static_cast<size_t>(t.model.tree.size()))
    nodes.fail("expected " + std::to_string(t.model.tree.size()) + " nodes");
  for (size_t i = 0; i < nodes.size(); ++i) {
    const JsonRef n = nodes[i];
    if (n["name"].string() != t.model.tree.names[i])
      n["name"].fail("expected node " + t.model.tree.names[i]);
    t.nodes_world.push_back(n["position_world"].vec3());
    t.model.nodes.push_back(n["position_model"].vec3());
    t.model.node_radii.push_back(n["radius"].positive());
  }
  t.bones = t.model.tree.bones();
  const JsonRef bones = root["bones"];
  if (bones.size() != t.bones.size()) bones.fail("expected " + std::to_string(t.bones.size()) + " bones");
  for (size_t b = 0; b < bones.size(); ++b) {
    t.bone_names.push_back(bones[b]["name"].string());
    if (t.bone_names.back() != t.model.tree.bone_name(t.bones[b]))
      bones[b]["name"].fail("expected " + t.model.tree.bone_name(t.bones[b]));
    t.bone_colors.push_back(bones[b]["color_rgb"].vec3());
  }
  const JsonRef prims = root["primitives"];
  for (size_t i = 0; i < prims.size(); ++i) {
    const JsonRef p = prims[i];
    Primitive q = make_round_cone(p["name"].string(),
                                  static_cast<int>(p["bone"].integer_in(0, bones.size() - 1)),
                                  p["a"].vec3(), p["ra"].positive(), p["b"].vec3(), p["rb"].positive());
    t.model.primitives.push_back(q);
  }
  t.model.slab_min = root["slab_model"]["min"].vec3();
  t.model.slab_max = root["slab_model"]["max"].vec3();

  const JsonRef samples = root["surface_samples"];
  const auto bin_path = truth_json.parent_path() / samples["file"].string();
  const size_t count = static_cast<size_t>(samples["count"].integer_in(0, 1LL << 32));
  std::ifstream in(bin_path, std::ios::binary);
  if (!in) throw InputError(bin_path.string(), "", "file cannot be read");
  std::string bin((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bin.size() != count * 16) {
    throw InputError(bin_path.string(), "", "expected " + std::to_string(count * 16) +
                                                " bytes (surface_samples/count records of 16), got " +
                                                std::to_string(bin.size()));
  }
  t.surface_points.reserve(count);
  t.surface_labels.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const char* r = bin.data() + 16 * i;
    t.surface_points.emplace_back(bits_float(get_u32(r)), bits_float(get_u32(r + 4)),
                                  bits_float(get_u32(r + 8)));
    const int label = static_cast<int>(get_u32(r + 12));
    if (label < 0 || label >= static_cast<int>(t.bones.size()))
      throw InputError(bin_path.string(), "record " + std::to_string(i), "bone label out of range");
    t.surface_labels.push_back(label);
  }
  return t;
}

}  // namespace skelseg
