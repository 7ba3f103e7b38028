// An artist's rigged character posed, scaled to toy size and stood on the ground, with
// its artist weights carried onto a skeleton template's nodes: the surface and the truth
// of a synthetic scan made from a real rig (`skelseg synth --model FILE.glb --pose P.json`).
//
// In : the character (read_rigged_model.h) and a pose file (read_model_pose.h).
// Out: in the model frame (+Y up, origin on the ground under the toy, metres):
//   - the posed triangles (linear blend skinning with the artist's own weights);
//   - per vertex, the artist's weights summed onto the template's nodes (a node's weight
//     is what its joint moves), dense, each row summing to 1;
//   - the node positions a person would click, on the limb's centre, not on the joint
//     (artists place joints off the limb's axis): a joint's node at the deepest point of
//     the character in the plane through the joint across its bone, an end node at the
//     deepest point near the centre of its joints' surface; both among points whose nearest
//     surface belongs to the node, its parent or its children, drawn a little towards the
//     joint (or centre). The radius is that depth: the limb's thickness there;
//   - the pairs of nodes whose surfaces touch in the artist's bind pose (or are parent and
//     child, or share an artist triangle): where a triangle across two nodes is the character's own, not a contact
//     made by the pose (score_rig.h counts the others as cross-part triangles).
// Placement: the posed character is scaled so its longest side is size_m, centred over
// the origin in x and z, and lowered so its lowest point is kGroundSink below the ground
// (a toy's weight presses it onto the ground a little).
// Errors: InputError(pose file, JSON pointer, ...) for a joint the model lacks, a joint
// with weight that no listed joint covers, a node whose place finds no surface.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "skelseg/core/skeleton.h"
#include "skelseg/synth/read_model_pose.h"
#include "skelseg/synth/read_rigged_model.h"
#include "skelseg/synth/triangle_bvh.h"

namespace skelseg {

constexpr double kGroundSink = 0.0005;  // m

struct RiggedToy {
  SkeletonTree tree;
  std::vector<std::pair<int, int>> bones;  // tree.bones()
  std::vector<Eigen::Vector3d> positions;  // model frame, m
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<float> node_weights;         // positions.size() x tree.size(), row-major
  std::vector<Eigen::Vector3d> nodes;      // model frame, m
  std::vector<double> node_radii;          // m
  std::vector<std::pair<int, int>> natural_contacts;  // (a < b) node pairs
  // Colour: linear RGB base colour per vertex, and an optional texture per vertex (index
  // into *textures, -1 none) sampled at the interpolated UV.
  std::vector<Eigen::Vector3d> base_color;
  std::vector<int> texture;
  std::vector<Eigen::Vector2d> uv;
  std::shared_ptr<const std::vector<RiggedTexture>> textures;
  TriangleBvh bvh;  // over positions/triangles
  // Per triangle, 1 when some of it is seen from outside (one of 26 directions from one of
  // four points on it escapes the character), 0 for a face hidden inside another part
  // (artists' meshes interpenetrate, and more so posed into contact). The truth at a point
  // is read on this outer surface only: a hidden forearm under the chest's skin is not the
  // chest's truth.
  std::vector<uint8_t> outer;
  TriangleBvh outer_bvh;                // over the outer triangles
  std::vector<int32_t> outer_triangles;  // outer_bvh's triangle -> index into triangles

  int node_count() const { return tree.size(); }
  // A point on a triangle: its barycentric weights of the corners.
  struct SurfacePoint {
    int triangle = -1;
    Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  };
  // `count` points uniform by area, drawn from the stream `key` (synth_random.h).
  std::vector<SurfacePoint> draw_surface_points(int count, uint64_t key) const;
  Eigen::Vector3d position_of(const SurfacePoint& s) const;
  // Whether the point p of `triangle` is seen from outside: one of 26 directions (the
  // axes, face and corner diagonals), cast from just off the face, leaves the character.
  bool seen_from_outside(const Eigen::Vector3d& p, int triangle) const;
  // The closest point of the outer surface (triangle: index into triangles, -1 none);
  // with `facing`, of the outer triangles whose front faces that way only.
  ClosestPoint closest_outer_point(const Eigen::Vector3d& p, const Eigen::Vector3d* facing = nullptr) const;
  // Builds outer_bvh and outer_triangles from positions, triangles and outer.
  void index_outer_surface();
  // The node weights at a point of a triangle (barycentric weights of its corners).
  std::vector<float> weights_at(int triangle, const Eigen::Vector3d& barycentric) const;
  // The bone a point belongs to, given its weights: among the bones leaving the heaviest
  // node (whose joint moves them), the one whose segment is nearest to the point.
  int bone_at(const Eigen::Vector3d& point, const std::vector<float>& weights) const;
  // The albedo (linear RGB 0..1) at a point of a triangle.
  Eigen::Vector3d albedo_at(int triangle, const Eigen::Vector3d& barycentric) const;
};

RiggedToy make_rigged_toy(const RiggedModel& model, const ModelPose& pose);

}  // namespace skelseg
