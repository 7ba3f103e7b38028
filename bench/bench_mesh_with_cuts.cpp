// Meshing with cuts on the synthetic humanoid (voxelised from its signed distance over
// the paper's 0.25 m cube, model frame; seeds from the true nodes and radii, so the cuts
// are the real ones: paws on the belly, legs touching), against OpenVDB's own mesher
// (tools::volumeToMesh, marching cubes with no cuts, adaptivity 0) on the same signed
// distance in the same run. Prints one JSON line: solid voxels, cut pairs, our time with
// `threads` threads and with one, the peer's with `threads`, the ratio, and the split of
// our time (mesh_with_cuts itself, normals, parts) and the output sizes; before it, a line
// timing the triangle budget (simplify_mesh.h) beside meshoptimizer alone on the whole mesh.
// girth > 1 makes the humanoid chubby (toy_model.h): 1.55 is the paper's Bear_white2 size
// (about 265k solid voxels at 128^3), as in bench_fast_marching.
// Usage: bench_mesh_with_cuts [resolution=128] [threads=2] [repeats=5] [girth=1]
#include <meshoptimizer.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/mesh/connected_parts.h"
#include "skelseg/mesh/mesh_with_cuts.h"
#include "skelseg/mesh/simplify_mesh.h"
#include "skelseg/mesh/vertex_normals.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/synth/toy_model.h"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class F>
double best_of(int repeats, F&& f) {
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skelseg;
  const int res = argc > 1 ? std::atoi(argv[1]) : 128;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const double girth = argc > 4 ? std::atof(argv[4]) : 1.0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));

  const ToyModel model = make_toy_model("humanoid", 7, girth);
  CleanVolume clean;
  VolumeGrid& grid = clean.grid;
  grid.dims = Eigen::Vector3i(res, res, res);
  grid.voxel_size = 0.25 / res;
  grid.grid_to_world = Eigen::Translation3d(-0.125, 0.0, -0.125);
  clean.truncation = float(4 * grid.voxel_size);
  clean.sdf.resize(grid.count());
  clean.solid.resize(grid.count());
  for (int k = 0; k < res; ++k)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        double d = toy_sdf(model, grid.voxel_center_world(i, j, k));
        d = std::clamp(d, -double(clean.truncation), double(clean.truncation));
        if (std::abs(d) < 0.05 * grid.voxel_size) d = d < 0 ? -0.05 * grid.voxel_size : 0.05 * grid.voxel_size;
        clean.sdf[grid.index(i, j, k)] = float(d);
        clean.solid[grid.index(i, j, k)] = d < 0;
      }
  const SolidIndex index = make_solid_index(grid, clean.solid);
  const auto bones = model.tree.bones();
  std::vector<std::vector<int32_t>> seeds;
  std::vector<BoneShape> shapes;
  for (const auto& [p, c] : bones) {
    shapes.emplace_back(model.nodes[p], model.node_radii[p], model.nodes[c], model.node_radii[c]);
    seeds.push_back(bone_seeds(index, shapes.back()).voxels);
  }
  const BoneAssignment assignment = assign_bones(bone_distances(index, seeds), &index, &shapes);
  const auto graph = bone_graph_distances(model.tree);
  const CutEdges cuts = cut_edges(index, assignment.bone, graph);

  Mesh mesh;
  MeshCutCounts counts;
  auto ours = [&] {
    mesh = mesh_with_cuts(clean, index, assignment.bone, graph, Eigen::Isometry3d::Identity(), {}, &counts);
  };
  const double mesh_s = best_of(repeats, ours);
  double one_thread_s = 0;
  tbb::task_arena(1).execute([&] { one_thread_s = best_of(repeats, ours); });
  const double normals_s = best_of(repeats, [&] { vertex_normals(mesh); });
  int parts = 0;
  const double parts_s = best_of(repeats, [&] { parts = connected_parts(mesh); });

  // The peer: OpenVDB's marching cubes on the same field, no cuts.
  openvdb::initialize();
  openvdb::FloatGrid::Ptr vdb = openvdb::FloatGrid::create(clean.truncation);
  {
    openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(
        openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1)));
    for (int k = 0; k < res; ++k)
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) dense.setValue(i, j, k, clean.sdf[grid.index(i, j, k)]);
    openvdb::tools::copyFromDense(dense, *vdb, 0.9f * clean.truncation);
  }
  vdb->setGridClass(openvdb::GRID_LEVEL_SET);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  const double peer_s = best_of(repeats, [&] {
    points.clear();
    triangles.clear();
    quads.clear();
    openvdb::tools::volumeToMesh(*vdb, points, triangles, quads, 0.0, 0.0);
  });

  // The triangle budget (simplify_mesh.h, the default 60000) against meshoptimizer alone on
  // the whole mesh (no parts, no edge checks, no locked slits): what our care costs.
  SimplifiedMesh simplified;
  const double simplify_s = best_of(repeats, [&] { simplified = simplify_mesh(mesh, grid.voxel_size, {}); });
  std::vector<unsigned> flat, out;
  for (const auto& t : mesh.triangles) flat.insert(flat.end(), {unsigned(t[0]), unsigned(t[1]), unsigned(t[2])});
  out.resize(flat.size());
  size_t plain_indices = 0;
  const float plain_error = float(grid.voxel_size / meshopt_simplifyScale(mesh.positions[0].data(), mesh.positions.size(), 12));
  const double plain_s = best_of(repeats, [&] {
    plain_indices = meshopt_simplify(out.data(), flat.data(), flat.size(), mesh.positions[0].data(), mesh.positions.size(),
                                     12, size_t(SimplifyMeshOptions{}.target_triangles) * 3, plain_error, 0, nullptr);
  });
  std::printf(
      "{\"simplified_triangles\": %zu, \"simplify_s\": %.4f, \"meshopt_whole_mesh_s\": %.4f, "
      "\"meshopt_whole_mesh_triangles\": %zu, \"simplify_over_meshopt\": %.2f}\n",
      simplified.mesh.triangles.size(), simplify_s, plain_s, plain_indices / 3, simplify_s / plain_s);
  std::printf(
      "{\"bench\": \"mesh_with_cuts\", \"resolution\": %d, \"girth\": %.2f, \"threads\": %d, \"solid_voxels\": %d, "
      "\"cut_pairs\": %lld, \"vertices\": %zu, \"triangles\": %zu, \"cut_triangles\": %lld, \"parts\": %d, "
      "\"mesh_s\": %.4f, \"mesh_1thread_s\": %.4f, \"normals_s\": %.4f, \"parts_s\": %.4f, "
      "\"openvdb_volume_to_mesh_s\": %.4f, \"openvdb_points\": %zu, \"openvdb_quads\": %zu, "
      "\"ours_over_openvdb\": %.2f}\n",
      res, girth, threads, index.size(), (long long)cuts.cut_pairs, mesh.positions.size(), mesh.triangles.size(),
      (long long)counts.cut_triangles, parts, mesh_s, one_thread_s, normals_s, parts_s, peer_s, points.size(),
      quads.size(), mesh_s / peer_s);
  return 0;
}
