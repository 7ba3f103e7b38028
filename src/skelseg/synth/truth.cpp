#include "skelseg/synth/truth.h"

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/synth/rigged_toy.h"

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
constexpr const char* kMeshFile = "truth_mesh.bin";

}  // namespace

double Truth::distance_to_surface(const Eigen::Vector3d& p_world) const {
  return toy_sdf(model, world_to_model * p_world);
}

double Truth::distance_to_slab(const Eigen::Vector3d& p_world) const {
  return slab_sdf(model, world_to_model * p_world);
}

std::vector<float> Truth::weights_at(const Eigen::Vector3d& p_world, double* distance,
                                     const Eigen::Vector3d* facing_world) const {
  if (!model.rigged) throw InternalError("Truth::weights_at: the truth of a procedural toy has no weights");
  const Eigen::Vector3d facing = facing_world ? Eigen::Vector3d(world_to_model.linear() * *facing_world)
                                              : Eigen::Vector3d::Zero();
  const ClosestPoint c = model.rigged->closest_outer_point(world_to_model * p_world, facing_world ? &facing : nullptr);
  if (distance) *distance = c.distance;
  return model.rigged->weights_at(c.triangle, c.barycentric);
}

int Truth::label_at(const Eigen::Vector3d& p_world) const {
  if (model.rigged) {
    const Eigen::Vector3d p = world_to_model * p_world;
    const ClosestPoint c = model.rigged->closest_outer_point(p);
    return model.rigged->bone_at(p, model.rigged->weights_at(c.triangle, c.barycentric));
  }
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
  if (t.model.rigged) {
    const RiggedToy& toy = *t.model.rigged;
    json contacts = json::array();
    for (const auto& [a, b] : toy.natural_contacts)
      contacts.push_back({t.model.tree.names[size_t(a)], t.model.tree.names[size_t(b)]});
    j["rig"] = {{"model", t.rig_model},
                {"pose", t.rig_pose},
                {"natural_contacts", contacts},
                {"mesh",
                 {{"file", kMeshFile},
                  {"vertices", toy.positions.size()},
                  {"triangles", toy.triangles.size()},
                  {"nodes", toy.node_count()},
                  {"record", "little-endian: vertices x float32 x, y, z (model frame, m); triangles x int32 a, b, c; "
                             "vertices x nodes float32 node weights; triangles x uint8 outer (1: seen from outside)"}}}};
    std::string mesh;
    for (const auto& p : toy.positions)
      for (int k = 0; k < 3; ++k) put_u32(mesh, float_bits(float(p[k])));
    for (const auto& tri : toy.triangles)
      for (int k = 0; k < 3; ++k) put_u32(mesh, static_cast<uint32_t>(tri[size_t(k)]));
    for (float w : toy.node_weights) put_u32(mesh, float_bits(w));
    for (uint8_t o : toy.outer) mesh.push_back(static_cast<char>(o));
    const auto mesh_path = truth_json.parent_path() / kMeshFile;
    std::ofstream mout(mesh_path, std::ios::binary);
    mout.write(mesh.data(), static_cast<std::streamsize>(mesh.size()));
    if (!mout) throw InternalError("cannot write " + mesh_path.string());
  }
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
  if (t.toy == "model") {
    if (prims.size() != 0) prims.fail("a rigged character's truth has no primitives");
    const JsonRef rig = root["rig"];
    t.rig_model = rig["model"].string();
    t.rig_pose = rig["pose"].string();
    auto toy = std::make_shared<RiggedToy>();
    toy->tree = t.model.tree;
    toy->bones = t.bones;
    toy->nodes = t.model.nodes;
    toy->node_radii = t.model.node_radii;
    const JsonRef contacts = rig["natural_contacts"];
    for (size_t i = 0; i < contacts.size(); ++i) {
      const int a = t.model.tree.index_of(contacts[i][0].string()), b = t.model.tree.index_of(contacts[i][1].string());
      if (a < 0 || b < 0) contacts[i].fail("expected two node names of the template");
      toy->natural_contacts.emplace_back(a, b);
    }
    const JsonRef mesh = rig["mesh"];
    const size_t nv = size_t(mesh["vertices"].integer_in(1, 1 << 26)), nt = size_t(mesh["triangles"].integer_in(1, 1 << 26));
    const size_t nn = size_t(mesh["nodes"].integer_in(t.model.tree.size(), t.model.tree.size()));
    const auto mesh_path = truth_json.parent_path() / mesh["file"].string();
    std::ifstream min(mesh_path, std::ios::binary);
    if (!min) throw InputError(mesh_path.string(), "", "file cannot be read");
    const std::string bytes((std::istreambuf_iterator<char>(min)), std::istreambuf_iterator<char>());
    const size_t want = 4 * (3 * nv + 3 * nt + nv * nn) + nt;
    if (bytes.size() != want)
      throw InputError(mesh_path.string(), "", "expected " + std::to_string(want) + " bytes (rig/mesh's counts), got " +
                                                   std::to_string(bytes.size()));
    const char* p = bytes.data();
    for (size_t v = 0; v < nv; ++v, p += 12)
      toy->positions.emplace_back(bits_float(get_u32(p)), bits_float(get_u32(p + 4)), bits_float(get_u32(p + 8)));
    for (size_t i = 0; i < nt; ++i, p += 12) {
      std::array<int32_t, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        tri[size_t(k)] = static_cast<int32_t>(get_u32(p + 4 * k));
        if (tri[size_t(k)] < 0 || size_t(tri[size_t(k)]) >= nv)
          throw InputError(mesh_path.string(), "triangle " + std::to_string(i), "vertex index out of range");
      }
      toy->triangles.push_back(tri);
    }
    for (size_t i = 0; i < nv * nn; ++i, p += 4) toy->node_weights.push_back(bits_float(get_u32(p)));
    for (size_t i = 0; i < nt; ++i, ++p) {
      if (*p != 0 && *p != 1) throw InputError(mesh_path.string(), "triangle " + std::to_string(i), "outer flag not 0 or 1");
      toy->outer.push_back(static_cast<uint8_t>(*p));
    }
    toy->base_color.assign(nv, Eigen::Vector3d::Constant(0.8));
    toy->texture.assign(nv, -1);
    toy->uv.assign(nv, Eigen::Vector2d::Zero());
    toy->bvh = TriangleBvh(toy->positions, toy->triangles);
    toy->index_outer_surface();
    t.model.rigged = toy;
  }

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
