// The ground truth of a synthetic scan: truth.json ("skelseg-truth/1") plus a
// binary side file of labelled surface samples.
//
// truth.json holds: toy, seed, scan name, world_to_model (16 numbers, row-major),
// ground_plane_world [a,b,c,d] (unit normal pointing up, towards the cameras),
// the skeleton (nodes in template order with parent, position_world,
// position_model, radius), the bones (label b = bones[b], "parent->child", with
// the bone's flat colour), the primitives in the model frame (round cones: a, ra,
// b, rb; a sphere has a == b), the slab box in the model frame, and
// "surface_samples": {"file": "truth_surface.bin", "count": N}.
// truth_surface.bin: N records of 16 bytes, little-endian: float32 x, y, z (world,
// m) then int32 bone label.
// A scan of an artist's rigged character (toy "model", `skelseg synth --model`) has no
// primitives; instead "rig": {"model": file name of the .glb, "pose": the pose's name,
// "natural_contacts": [[node, node], ...] (the node pairs whose surfaces meet in the
// artist's own bind pose, or parent and child), "mesh": {"file": "truth_mesh.bin",
// "vertices": V, "triangles": T, "nodes": N}}. truth_mesh.bin, little-endian: V x float32
// x, y, z (MODEL frame, m), then T x int32 a, b, c, then V x N float32: per vertex the
// artist's weights summed onto the template's nodes (synth/rigged_toy.h), template order,
// then T x uint8: 1 where the triangle is seen from outside (RiggedToy::outer); the
// weights and labels at a point are read on those only.
// The surface samples' labels are then the bones of those weights (RiggedToy::bone_at).
//
// write_truth writes both files (the side file beside truth.json); read_truth
// reads them back, with an InputError naming the file and field on bad input.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "skelseg/synth/toy_model.h"

namespace skelseg {

struct Truth {
  std::string toy;        // "humanoid" or "quadruped"
  uint64_t seed = 0;
  std::string scan_name;  // scan.json's name
  Eigen::Isometry3d world_to_model = Eigen::Isometry3d::Identity();
  Eigen::Vector4d ground_plane_world = Eigen::Vector4d::Zero();  // unit normal, up
  ToyModel model;                            // tree, nodes, radii, primitives, slab: MODEL frame
  std::vector<Eigen::Vector3d> nodes_world;  // parallel to model.tree.names
  std::vector<std::pair<int, int>> bones;    // (parent, child) node indices; label b = bones[b]
  std::vector<std::string> bone_names;       // "parent->child"
  std::vector<Eigen::Vector3d> bone_colors;  // flat RGB 0..1 before pattern and shading
  std::vector<Eigen::Vector3f> surface_points;  // world (m)
  std::vector<int> surface_labels;              // bone index per point
  // A rigged character's truth (model.rigged holds its mesh, node weights and contacts;
  // its colours are not kept): the .glb's file name and the pose's name. Empty otherwise.
  std::string rig_model, rig_pose;
  bool is_rigged() const { return model.rigged != nullptr; }
  // A rigged character: the artist's node weights (template order, summing to 1) at the
  // outer truth surface point closest to p_world (barycentric on its triangle), and the
  // distance to it (m). With facing_world (a direction, world), the closest of the outer
  // triangles whose front faces that way. An InternalError for a procedural toy.
  std::vector<float> weights_at(const Eigen::Vector3d& p_world, double* distance = nullptr,
                                const Eigen::Vector3d* facing_world = nullptr) const;

  // Signed distance (m) from a world point to the toy's surface (slab excluded):
  // exact outside, inside never deeper than the truth.
  double distance_to_surface(const Eigen::Vector3d& p_world) const;
  // Exact signed distance (m) to the ground slab box.
  double distance_to_slab(const Eigen::Vector3d& p_world) const;
  // The bone of the primitive nearest to the point (smallest signed distance); for a
  // rigged character, the bone of the weights at the closest surface point.
  int label_at(const Eigen::Vector3d& p_world) const;
  int node_index(const std::string& name) const { return model.tree.index_of(name); }
};

void write_truth(const Truth& truth, const std::filesystem::path& truth_json);
Truth read_truth(const std::filesystem::path& truth_json);

}  // namespace skelseg
