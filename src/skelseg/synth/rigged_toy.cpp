#include "skelseg/synth/rigged_toy.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "skelseg/core/error.h"
#include "skelseg/synth/synth_random.h"

namespace skelseg {

namespace {

using V3 = Eigen::Vector3d;

constexpr int kPlacementSamples = 60000;  // area-uniform points for placing nodes and finding contacts
constexpr double kContactReach = 0.0015;  // m: surfaces this close in the bind pose touch

struct Sample {
  int triangle;
  V3 barycentric;
  V3 posed, bind;
  int node;         // heaviest template node
  int artist_node;  // heaviest artist joint (RiggedModel node index)
};

int64_t cell_key(const V3& p, double cell) {
  const Eigen::Vector3i c = (p / cell).array().floor().cast<int>();
  return (int64_t(c.x() + 1000000) * 2000003 + (c.y() + 1000000)) * 2000003 + (c.z() + 1000000);
}

}  // namespace

std::vector<RiggedToy::SurfacePoint> RiggedToy::draw_surface_points(int count, uint64_t key) const {
  std::vector<double> cumulative;
  double area = 0;
  for (const auto& t : triangles) {
    area += 0.5 * (positions[size_t(t[1])] - positions[size_t(t[0])]).cross(positions[size_t(t[2])] - positions[size_t(t[0])]).norm();
    cumulative.push_back(area);
  }
  SynthRng rng(key);
  std::vector<SurfacePoint> out(size_t(std::max(0, count)));
  for (SurfacePoint& s : out) {
    const double pick = rng.uniform() * area;
    s.triangle = int(std::min(cumulative.size() - 1,
                              size_t(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin())));
    double a = rng.uniform(), b = rng.uniform();
    if (a + b > 1) a = 1 - a, b = 1 - b;
    s.barycentric = V3(1 - a - b, a, b);
  }
  return out;
}

Eigen::Vector3d RiggedToy::position_of(const SurfacePoint& s) const {
  const auto& tri = triangles[size_t(s.triangle)];
  V3 p = V3::Zero();
  for (int c = 0; c < 3; ++c) p += s.barycentric[c] * positions[size_t(tri[size_t(c)])];
  return p;
}

bool RiggedToy::seen_from_outside(const Eigen::Vector3d& p, int triangle) const {
  static const std::vector<V3> directions = [] {
    std::vector<V3> d;
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x)
          if (x || y || z) d.push_back(V3(x, y, z).normalized());
    return d;
  }();
  const V3 n = bvh.face_normal(triangle);
  for (const V3& d : directions)
    // From just off the face on the side the ray leaves by.
    if (!bvh.intersect(p + 1e-5 * (n.dot(d) >= 0 ? n : V3(-n)), d, 0.0, 1.0, nullptr)) return true;
  return false;
}

ClosestPoint RiggedToy::closest_outer_point(const Eigen::Vector3d& p, const Eigen::Vector3d* facing) const {
  ClosestPoint c = facing ? outer_bvh.closest_facing_point(p, *facing) : outer_bvh.closest_point(p);
  if (c.triangle >= 0) c.triangle = outer_triangles[size_t(c.triangle)];
  return c;
}

void RiggedToy::index_outer_surface() {
  outer_triangles.clear();
  std::vector<std::array<int32_t, 3>> kept;
  for (size_t t = 0; t < triangles.size(); ++t)
    if (outer[t]) outer_triangles.push_back(int32_t(t)), kept.push_back(triangles[t]);
  outer_bvh = TriangleBvh(positions, kept);
}

std::vector<float> RiggedToy::weights_at(int t, const Eigen::Vector3d& b) const {
  const int n = node_count();
  std::vector<float> w(size_t(n), 0.0f);
  for (int c = 0; c < 3; ++c) {
    const float* row = node_weights.data() + size_t(triangles[size_t(t)][size_t(c)]) * size_t(n);
    for (int k = 0; k < n; ++k) w[size_t(k)] += float(b[c]) * row[k];
  }
  return w;
}

int RiggedToy::bone_at(const Eigen::Vector3d& p, const std::vector<float>& w) const {
  const int node = int(std::max_element(w.begin(), w.end()) - w.begin());
  int best = -1;
  double best_d = 0;
  for (size_t b = 0; b < bones.size(); ++b) {
    if (bones[b].first != node) continue;
    const V3 a = nodes[size_t(bones[b].first)], e = nodes[size_t(bones[b].second)];
    const double t = std::clamp((p - a).dot(e - a) / std::max(1e-12, (e - a).squaredNorm()), 0.0, 1.0);
    const double d = (p - (a + t * (e - a))).norm();
    if (best < 0 || d < best_d) best = int(b), best_d = d;
  }
  return best;
}

Eigen::Vector3d RiggedToy::albedo_at(int t, const Eigen::Vector3d& b) const {
  const auto& tri = triangles[size_t(t)];
  V3 factor = V3::Zero();
  Eigen::Vector2d uv_at = Eigen::Vector2d::Zero();
  for (int c = 0; c < 3; ++c) {
    factor += b[c] * base_color[size_t(tri[size_t(c)])];
    uv_at += b[c] * uv[size_t(tri[size_t(c)])];
  }
  const int tex = texture[size_t(tri[0])];
  if (tex < 0 || !textures || (*textures)[size_t(tex)].rgb.empty()) return factor;
  const RiggedTexture& image = (*textures)[size_t(tex)];
  // Repeat wrapping (glTF's default), nearest texel.
  const double u = uv_at.x() - std::floor(uv_at.x()), v = uv_at.y() - std::floor(uv_at.y());
  const int x = std::min(image.width - 1, int(u * image.width)), y = std::min(image.height - 1, int(v * image.height));
  const auto& px = image.rgb[size_t(y) * size_t(image.width) + size_t(x)];
  V3 linear;
  for (int k = 0; k < 3; ++k) {
    const double s = px[size_t(k)] / 255.0;
    linear[k] = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  }
  return linear.cwiseProduct(factor);
}

RiggedToy make_rigged_toy(const RiggedModel& model, const ModelPose& pose) {
  const std::string& file = pose.file;
  auto joint_in = [&](const std::string& where, const std::string& name, const std::string& field) {
    const int i = model.node_index(name);
    if (i < 0) throw InputError(where, field, "the model " + model.file + " has no node \"" + name + "\"");
    return i;
  };
  auto joint_index = [&](const std::string& name, const std::string& field) { return joint_in(file, name, field); };
  const std::string& sfile = pose.skeleton_file;
  auto skeleton_joint = [&](const std::string& name, const std::string& field) {
    return joint_in(sfile, name, pose.skeleton_pointer + field);
  };
  RiggedToy toy;
  toy.tree = pose.tree;
  toy.bones = toy.tree.bones();
  const int n_nodes = toy.tree.size();

  // Artist node -> template node: listed, or as its nearest listed ancestor.
  std::vector<int> to_template(model.nodes.size(), -1);
  for (const auto& [joint, node] : pose.weights) skeleton_joint(joint, "/weights/" + joint);
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    auto it = pose.weights.find(model.nodes[i].name);
    if (it != pose.weights.end()) to_template[i] = toy.tree.index_of(it->second);
    else if (model.nodes[i].parent >= 0) to_template[i] = to_template[size_t(model.nodes[i].parent)];
  }

  // Pose: rotations in order, each turning a joint's subtree about the joint.
  std::vector<Eigen::Affine3d> local;
  for (const auto& n : model.nodes) local.push_back(n.local);
  const std::vector<Eigen::Affine3d> rest = model.world_matrices(local);
  std::vector<Eigen::Affine3d> posed = rest;
  for (size_t r = 0; r < pose.rotations.size(); ++r) {
    const ModelPoseRotation& rot = pose.rotations[r];
    const int j = joint_index(rot.joint, "/rotations/" + std::to_string(r) + "/joint");
    const int pivot = rot.about.empty() ? j : joint_index(rot.about, "/rotations/" + std::to_string(r) + "/about");
    const V3 p = posed[size_t(pivot)].translation();
    const Eigen::Affine3d turn = Eigen::Translation3d(p) *
                                 Eigen::AngleAxisd(rot.degrees * M_PI / 180.0, rot.axis) * Eigen::Translation3d(-p);
    std::vector<bool> below(model.nodes.size(), false);
    for (size_t k = size_t(j); k < model.nodes.size(); ++k) {
      below[k] = int(k) == j || (model.nodes[k].parent >= 0 && below[size_t(model.nodes[k].parent)]);
      if (below[k]) posed[k] = turn * posed[k];
    }
  }
  const size_t nv = model.positions.size();
  std::vector<V3> posed_positions(nv);
  toy.node_weights.assign(nv * size_t(n_nodes), 0.0f);
  std::vector<int> artist_dominant(nv, -1);
  for (size_t v = 0; v < nv; ++v) {
    V3 x = V3::Zero();
    for (const RiggedInfluence& inf : model.influences[v]) {
      if (inf.node < 0) continue;
      x += inf.weight * (posed[size_t(inf.node)] * inf.rest_local);
      const int t = to_template[size_t(inf.node)];
      if (t < 0)
        throw InputError(sfile, pose.skeleton_pointer + "/weights",
                         "joint \"" + model.nodes[size_t(inf.node)].name +
                             "\" carries weight, but neither it nor any joint above it is listed");
      toy.node_weights[v * size_t(n_nodes) + size_t(t)] += float(inf.weight);
    }
    artist_dominant[v] = model.influences[v][0].node;
    posed_positions[v] = x;
  }

  // Scale to size_m, centre in x and z, stand on the ground.
  V3 lo = V3::Constant(1e300), hi = V3::Constant(-1e300);
  for (const V3& x : posed_positions) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0)) throw InputError(model.file, "/meshes", "the posed character has no extent");
  const double scale = pose.size_m / extent;
  const V3 anchor(0.5 * (lo.x() + hi.x()), lo.y(), 0.5 * (lo.z() + hi.z()));
  auto to_model = [&](const V3& x) { return V3(scale * (x - anchor) - V3(0, kGroundSink, 0)); };
  for (const V3& x : posed_positions) toy.positions.push_back(to_model(x));
  toy.triangles = model.triangles;
  toy.base_color = model.base_color;
  toy.texture = model.texture;
  toy.uv = model.uv;
  toy.textures = std::make_shared<const std::vector<RiggedTexture>>(model.textures);
  toy.bvh = TriangleBvh(toy.positions, toy.triangles);

  // The outer surface: triangles some point of which is seen from outside.
  toy.outer.assign(toy.triangles.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, toy.triangles.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t < r.end(); ++t)
      for (const V3& w : {V3(1.0 / 3, 1.0 / 3, 1.0 / 3), V3(0.6, 0.2, 0.2), V3(0.2, 0.6, 0.2), V3(0.2, 0.2, 0.6)})
        if (toy.seen_from_outside(toy.position_of({int(t), w}), int(t))) {
          toy.outer[t] = 1;
          break;
        }
  });
  toy.index_outer_surface();

  // Area-uniform samples of the posed surface (and the same points in the bind pose).
  std::vector<Sample> samples;
  for (const RiggedToy::SurfacePoint& at : toy.draw_surface_points(kPlacementSamples, stream_key(0x52494747, {0x504C4143}))) {
    const int t = at.triangle;
    const V3 bary = at.barycentric;
    Sample smp{t, bary, V3::Zero(), V3::Zero(), -1, -1};
    const auto& tri = toy.triangles[size_t(t)];
    int corner = 0;
    for (int c = 0; c < 3; ++c) {
      smp.posed += bary[c] * toy.positions[size_t(tri[size_t(c)])];
      smp.bind += bary[c] * scale * model.positions[size_t(tri[size_t(c)])];
      if (bary[c] > bary[corner]) corner = c;
    }
    const std::vector<float> w = toy.weights_at(t, bary);
    smp.node = int(std::max_element(w.begin(), w.end()) - w.begin());
    smp.artist_node = artist_dominant[size_t(tri[size_t(corner)])];
    samples.push_back(smp);
  }

  // Node places. First where the file puts them (joints; ends at their surface's centre),
  // then joint nodes moved onto the limb's centre.
  std::vector<V3> raw(static_cast<size_t>(n_nodes));
  std::vector<std::vector<const Sample*>> end_samples(static_cast<size_t>(n_nodes));
  for (int n = 0; n < n_nodes; ++n) {
    const ModelPoseNode& place = pose.nodes[size_t(n)];
    const std::string field = "/nodes/" + toy.tree.names[size_t(n)];
    if (!place.joint.empty()) {
      raw[size_t(n)] = to_model(posed[size_t(skeleton_joint(place.joint, field + "/joint"))].translation());
      continue;
    }
    std::unordered_set<int> joints;
    for (size_t k = 0; k < place.end_of.size(); ++k) joints.insert(skeleton_joint(place.end_of[k], field + "/end_of/" + std::to_string(k)));
    V3 sum = V3::Zero();
    for (const Sample& s : samples)
      if (joints.count(s.artist_node)) end_samples[size_t(n)].push_back(&s), sum += s.posed;
    if (end_samples[size_t(n)].empty())
      throw InputError(sfile, pose.skeleton_pointer + field + "/end_of", "these joints dominate no surface");
    raw[size_t(n)] = sum / double(end_samples[size_t(n)].size());
  }
  toy.nodes = raw;
  toy.node_radii.assign(size_t(n_nodes), 0.0);
  // How deep a point lies in the character (m; negative outside, by the nearest face)
  // and which node the nearest surface belongs to.
  auto depth_at = [&](const V3& x, int* owner) {
    const ClosestPoint c = toy.bvh.closest_point(x);
    const std::vector<float> w = toy.weights_at(c.triangle, c.barycentric);
    *owner = int(std::max_element(w.begin(), w.end()) - w.begin());
    return (x - c.point).dot(toy.bvh.face_normal(c.triangle)) < 0 ? c.distance : -c.distance;
  };
  // The deepest point among `points` whose nearest surface belongs to `owners`, a little
  // drawn towards `near` (a person clicks the limb's middle next to where the joint is).
  auto deepest = [&](const std::vector<V3>& points, const std::vector<int>& owners, const V3& near, V3* best,
                     double* best_depth) {
    double best_score = -1e300;
    bool found = false;
    for (const V3& x : points) {
      int owner = -1;
      const double depth = depth_at(x, &owner);
      if (depth <= 0 || std::find(owners.begin(), owners.end(), owner) == owners.end()) continue;
      const double score = depth - 0.3 * (x - near).norm();
      if (score > best_score) best_score = score, *best = x, *best_depth = depth, found = true;
    }
    return found;
  };
  const double reach = 0.06 * pose.size_m, step = reach / 30;
  for (int n = 0; n < n_nodes; ++n) {
    const int parent = toy.tree.parent[size_t(n)];
    std::vector<int> owners{n};
    if (parent >= 0) owners.push_back(parent);
    std::vector<int> children;
    for (int c = 0; c < n_nodes; ++c)
      if (toy.tree.parent[size_t(c)] == n) children.push_back(c), owners.push_back(c);
    std::vector<V3> points;
    const V3 p0 = raw[size_t(n)];
    if (!end_samples[size_t(n)].empty()) {
      // An end: the deepest point of its part near the centre of its surface.
      const double r = 0.5 * reach;
      for (double z = -r; z <= r; z += step)
        for (double y = -r; y <= r; y += step)
          for (double x = -r; x <= r; x += step) points.push_back(p0 + V3(x, y, z));
    } else {
      // A joint: the deepest point in the plane through the joint across its bone (into
      // its only child, else from its parent).
      V3 d = children.size() == 1 ? raw[size_t(children[0])] - p0
                                  : (parent >= 0 ? p0 - raw[size_t(parent)] : raw[size_t(children[0])] - p0);
      d.normalize();
      const V3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
      for (double v = -reach; v <= reach; v += 0.5 * step)
        for (double u = -reach; u <= reach; u += 0.5 * step) points.push_back(p0 + u * e1 + v * e2);
    }
    V3 best = p0;
    double depth = 0;
    if (deepest(points, owners, p0, &best, &depth)) {
      toy.nodes[size_t(n)] = best;
      toy.node_radii[size_t(n)] = std::max(0.001, depth);
    } else {  // nothing of the part around it: keep the place, radius to the surface
      toy.node_radii[size_t(n)] = std::max(0.001, toy.bvh.closest_point(p0).distance);
    }
  }

  // Natural contacts: parent and child, the corners of one artist triangle, and surfaces
  // that touch in the bind pose.
  std::unordered_set<int64_t> pairs;
  auto add_pair = [&](int a, int b) {
    if (a == b) return;
    if (a > b) std::swap(a, b);
    pairs.insert(int64_t(a) * 65536 + b);
  };
  for (int n = 0; n < n_nodes; ++n)
    if (toy.tree.parent[size_t(n)] >= 0) add_pair(n, toy.tree.parent[size_t(n)]);
  std::vector<int> vertex_node(nv);
  for (size_t v = 0; v < nv; ++v) {
    const float* row = toy.node_weights.data() + v * size_t(n_nodes);
    vertex_node[v] = int(std::max_element(row, row + n_nodes) - row);
  }
  for (const auto& t : toy.triangles)
    for (int k = 0; k < 3; ++k) add_pair(vertex_node[size_t(t[size_t(k)])], vertex_node[size_t(t[size_t((k + 1) % 3)])]);
  std::unordered_map<int64_t, std::vector<int>> grid;
  for (size_t i = 0; i < samples.size(); ++i) grid[cell_key(samples[i].bind, kContactReach)].push_back(int(i));
  for (const Sample& s : samples) {
    const Eigen::Vector3i c = (s.bind / kContactReach).array().floor().cast<int>();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = grid.find(cell_key((c + Eigen::Vector3i(dx, dy, dz)).cast<double>() * kContactReach +
                                           V3::Constant(0.5 * kContactReach),
                                       kContactReach));
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (samples[size_t(j)].node != s.node && (samples[size_t(j)].bind - s.bind).norm() <= kContactReach)
              add_pair(s.node, samples[size_t(j)].node);
        }
  }
  for (int64_t p : pairs) toy.natural_contacts.emplace_back(int(p / 65536), int(p % 65536));
  std::sort(toy.natural_contacts.begin(), toy.natural_contacts.end());
  return toy;
}

}  // namespace skelseg
