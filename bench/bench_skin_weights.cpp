// Skinning and preview rendering on the synthetic humanoid (17 bones): voxelised from
// its signed distance over the paper's 0.25 m cube at 128^3 (as tests/test_segment_truth),
// seeded from the true nodes, fields by fast marching, voxels assigned to bones. The mesh
// is the solid's voxel boundary (each boundary face split into four triangles about its
// centre, so ~50k vertices), each vertex taking its bone and solid voxel from an adjacent
// solid voxel. Times (best of `repeats`): skin_weights, pose_rig of the named poses, and
// render_mesh of the front/side/top views plus each pose at 480x480, and PNG encoding; and
// the harmonic weights (skin.method "harmonic", the default): the bones' cores, the depth
// conductance, the solve, the radius prior, the skinning that reads them, and their sum
// over the 17 distance fields' time (the fields are the step the harmonic weights sit
// beside in the DAG); the solve also started from 0 (HarmonicOptions::coarse_start off)
// with its iterations and the largest weight difference between the two.
// Prints one JSON line. With an output folder it writes the renders as PNG files.
// Usage: bench_skin_weights [resolution=128] [threads=2] [repeats=5] [out_dir]
// (128^3 gives ~44k vertices, 136^3 ~50k.)
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/render/bone_palette.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_mesh.h"
#include "skelseg/render/voxel_boundary_mesh.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/skin/named_poses.h"
#include "skelseg/skin/pose_rig.h"
#include "skelseg/distance/bone_core_seeds.h"
#include "skelseg/skin/depth_conductance.h"
#include "skelseg/skin/harmonic_bone_weights.h"
#include "skelseg/skin/skin_weights.h"
#include "skelseg/skin/weigh_by_bone_radius.h"
#include "skelseg/synth/toy_model.h"

namespace {

using namespace skelseg;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

template <class F>
double best_ms(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, ms_since(t0));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int res = argc > 1 ? std::atoi(argv[1]) : 128;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const std::string out_dir = argc > 4 ? argv[4] : "";
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(std::max(1, threads)));

  const ToyModel model = make_toy_model("humanoid", 7);
  VolumeGrid grid;  // the model frame is the world here
  grid.dims = Eigen::Vector3i(res, res, res);
  grid.voxel_size = 0.25 / res;
  grid.grid_to_world = Eigen::Translation3d(-0.125, 0.0, -0.125);
  std::vector<uint8_t> solid(grid.count(), 0);
  for (int k = 0; k < res; ++k)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) solid[grid.index(i, j, k)] = toy_sdf(model, grid.voxel_center_world(i, j, k)) < 0;
  const SolidIndex index = make_solid_index(grid, solid);
  const auto bones = model.tree.bones();
  std::vector<std::vector<int32_t>> seeds;
  std::vector<BoneShape> shapes;
  for (const auto& [p, c] : bones) {
    shapes.emplace_back(model.nodes[p], model.node_radii[p], model.nodes[c], model.node_radii[c]);
    seeds.push_back(bone_seeds(index, shapes.back()).voxels);
  }
  auto t0 = Clock::now();
  const std::vector<std::vector<float>> fields = bone_distances(index, seeds);
  const double fields_ms = ms_since(t0);
  const BoneAssignment assignment = assign_bones(fields, &index, &shapes);
  std::vector<const std::vector<float>*> field_ptrs;
  for (const auto& f : fields) field_ptrs.push_back(&f);

  Rig rig;
  rig.name = "bench_humanoid";
  for (int i = 0; i < model.tree.size(); ++i)
    rig.joints.push_back({model.tree.names[i], model.tree.parent[i], model.nodes[i]});
  const Eigen::Isometry3d world_to_model = Eigen::Isometry3d::Identity();
  auto t_mesh = Clock::now();
  rig.mesh = voxel_boundary_mesh(index, world_to_model, &assignment.bone);
  const double mesh_ms = ms_since(t_mesh);

  const double skin_ms = best_ms(repeats, [&] {
    rig.skin = skin_weights(rig.mesh, index, field_ptrs, model.tree, world_to_model);
  });
  SkinOptions one_task;
  one_task.grain = 1 << 30;
  const double skin_1task_ms = best_ms(repeats, [&] {
    skin_weights(rig.mesh, index, field_ptrs, model.tree, world_to_model, one_task);
  });

  // The harmonic weights (the default skin.method), split into their steps, and the
  // skinning that reads them.
  std::vector<int> children(size_t(model.tree.size()), 0);
  for (int p : model.tree.parent)
    if (p >= 0) ++children[size_t(p)];
  std::vector<std::vector<int32_t>> cores;
  const double cores_ms = best_ms(repeats, [&] {
    cores.clear();
    for (size_t b = 0; b < bones.size(); ++b)
      cores.push_back(bone_core_seeds(index, shapes[b], children[size_t(bones[b].second)] == 0).voxels);
  });
  std::vector<float> conductance;
  const double conductance_ms = best_ms(repeats, [&] { conductance = depth_conductance(index, kDefaultDepthExponent); });
  HarmonicWeights harmonic;
  const double solve_ms = best_ms(repeats, [&] { harmonic = harmonic_bone_weights(index, cores, conductance); });
  // The same solve started from 0 (no coarse start), and how far its weights lie from
  // the default's.
  HarmonicOptions from_zero;
  from_zero.coarse_start = false;
  HarmonicWeights flat;
  const double solve_from_zero_ms =
      best_ms(repeats, [&] { flat = harmonic_bone_weights(index, cores, conductance, {}, from_zero); });
  double start_difference = 0;
  for (size_t b = 0; b < flat.weight.size(); ++b)
    for (size_t v = 0; v < flat.weight[b].size(); ++v)
      start_difference = std::max(start_difference, double(std::abs(flat.weight[b][v] - harmonic.weight[b][v])));
  const int iterations_from_zero = *std::max_element(flat.iterations.begin(), flat.iterations.end());
  const int coarse_iterations =
      harmonic.coarse_iterations.empty() ? 0 : *std::max_element(harmonic.coarse_iterations.begin(), harmonic.coarse_iterations.end());
  std::vector<BoneShape> judged;
  for (const BoneShape& sh : shapes) judged.push_back(judged_bone_shape(sh));
  std::vector<std::vector<float>> weighed;
  const double prior_ms = best_ms(repeats, [&] {
    weighed = harmonic.weight;
    weigh_by_bone_radius(weighed, index, judged, kDefaultRadiusFalloff);
  });
  const int iterations = *std::max_element(harmonic.iterations.begin(), harmonic.iterations.end());
  const double skin_harmonic_ms = best_ms(repeats, [&] {
    skin_weights_from_bone_weights(rig.mesh, index, weighed, model.tree, CutEdgesOptions{}.threshold);
  });

  const std::vector<RigPose> poses = named_poses(rig.joints);
  std::vector<PosedMesh> posed(poses.size());
  const double pose_ms = best_ms(repeats, [&] {
    for (size_t p = 0; p < poses.size(); ++p) posed[p] = pose_rig(rig, poses[p]);
  }) / std::max<size_t>(1, poses.size());

  const std::vector<std::array<uint8_t, 3>> colors = bone_colors(rig.mesh);
  std::map<std::string, MeshRender> renders;
  const std::pair<const char*, RenderView> views[] = {{"front", front_view()}, {"side", side_view()}, {"top", top_view()}};
  const double render_ms = best_ms(repeats, [&] {
    for (const auto& [name, view] : views)
      renders[name] = render_mesh(rig.mesh.positions, rig.mesh.triangles, colors, {}, view);
  }) / 3.0;
  RenderOptions shared;
  Eigen::AlignedBox3d box;
  for (const auto& p : rig.mesh.positions) box.extend(p.cast<double>());
  for (const auto& pm : posed)
    for (const auto& p : pm.positions) box.extend(p.cast<double>());
  shared.fit_box = box;
  for (size_t p = 0; p < poses.size(); ++p)
    renders["pose_" + poses[p].name] = render_mesh(posed[p].positions, rig.mesh.triangles, colors, {}, front_view(), shared);
  std::map<std::string, std::string> pngs;
  const double png_ms = best_ms(repeats, [&] {
    for (const auto& [name, r] : renders) pngs[name] = encode_png(r.image);
  }) / double(renders.size());
  if (!out_dir.empty())
    for (const auto& [name, bytes] : pngs) std::ofstream(out_dir + "/" + name + ".png", std::ios::binary) << bytes;

  size_t png_bytes = 0;
  for (const auto& [name, bytes] : pngs) png_bytes += bytes.size();
  std::printf("{\"case\": \"skin_weights\", \"resolution\": %d, \"threads\": %d, \"solid_voxels\": %d, \"bones\": %zu, "
              "\"vertices\": %zu, \"triangles\": %zu, \"fields_ms\": %.1f, \"boundary_mesh_ms\": %.1f, \"skin_ms\": %.2f, "
              "\"skin_one_task_ms\": %.2f, \"pose_ms\": %.2f, \"poses\": %zu, \"render_ms_per_view\": %.2f, "
              "\"png_ms_per_image\": %.2f, \"png_bytes_total\": %zu, \"harmonic\": {\"cores_ms\": %.1f, "
              "\"conductance_ms\": %.1f, \"solve_ms\": %.1f, \"iterations\": %d, \"coarse_iterations\": %d, "
              "\"solve_from_zero_ms\": %.1f, \"iterations_from_zero\": %d, \"max_weight_difference\": %.2g, "
              "\"radius_prior_ms\": %.1f, "
              "\"skin_ms\": %.2f, \"total_over_fields\": %.2f}}\n",
              res, threads, index.size(), bones.size(), rig.mesh.vertex_count(), rig.mesh.triangles.size(),
              fields_ms, mesh_ms, skin_ms, skin_1task_ms, pose_ms, poses.size(), render_ms, png_ms, png_bytes, cores_ms,
              conductance_ms, solve_ms, iterations, coarse_iterations, solve_from_zero_ms, iterations_from_zero,
              start_difference, prior_ms, skin_harmonic_ms,
              (cores_ms + conductance_ms + solve_ms + prior_ms) / fields_ms);
  return 0;
}
