// Fast marching on the synthetic humanoid's solid (voxelised from its signed distance
// over the paper's 0.25 m cube, model frame) at a given resolution, seeded from the
// true nodes and radii. Prints one JSON line: solid voxels, one bone's FMM throughput on
// one thread (reached voxels / s, best of `repeats`), all bones' fields with `threads`
// threads, the least-cost assignment's time, the default labelling's (graph cut:
// costs, cores, depth and expansion moves) and the cut faces', the fields' memory and the process
// peak RSS. segment_ms = seeds + fields + graph cut + cut faces.
// With an output folder it also writes solid.u8 (dense mask, x fastest), seeds.u8 (the
// timed bone's seeds, dense) and fmm.f32 (its distance, dense, +inf outside) for
// bench/skfmm_peer.py.
// girth > 1 makes the humanoid chubby (toy_model.h) and cube is the grid's side (m): the
// paper's Bear_white2 size (about 265k solid voxels, 17 bones at 128^3) is girth 1.55 over
// the 0.25 m cube.
// Usage: bench_fast_marching [resolution=128] [threads=2] [repeats=3] [out_dir|-] [girth=1]
//        [cube=0.25] [band_voxels=the default]
// band_voxels is segment.cut_band_voxels (the graph cut's reach per move; -1 = anywhere).
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include "skelseg/distance/bone_core_seeds.h"
#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/distance/solid_depth.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/segment/label_bones_by_graph_cut.h"
#include "skelseg/segment/relative_bone_costs.h"
#include "skelseg/synth/toy_model.h"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class T>
void write_raw(const std::string& path, const std::vector<T>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skelseg;
  const int res = argc > 1 ? std::atoi(argv[1]) : 128;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 3;
  const std::string out_dir = argc > 4 && std::string(argv[4]) != "-" ? argv[4] : "";
  const double girth = argc > 5 ? std::atof(argv[5]) : 1.0;
  const double cube = argc > 6 ? std::atof(argv[6]) : 0.25;
  GraphCutLabelOptions graph_cut_options;
  if (argc > 7) graph_cut_options.band_voxels = std::atoi(argv[7]);

  const ToyModel model = make_toy_model("humanoid", 7, girth);
  VolumeGrid grid;
  grid.dims = Eigen::Vector3i(res, res, res);
  grid.voxel_size = cube / res;
  grid.grid_to_world = Eigen::Translation3d(-cube / 2, 0.0, -cube / 2);
  std::vector<uint8_t> solid(grid.count(), 0);
  for (int k = 0; k < res; ++k)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i)
        solid[grid.index(i, j, k)] = toy_sdf(model, grid.voxel_center_world(i, j, k)) < 0;

  // Solid voxels on the grid's sides or top: the toy must fit (its feet stand on y = 0).
  int64_t clipped = 0;
  for (int k = 0; k < res; ++k)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i)
        clipped += solid[grid.index(i, j, k)] &&
                   (i == 0 || k == 0 || i == res - 1 || k == res - 1 || j == res - 1);
  if (clipped > 0) {
    std::fprintf(stderr, "the toy does not fit the grid: %lld solid voxels on its sides\n", (long long)clipped);
    return 2;
  }

  auto t0 = std::chrono::steady_clock::now();
  const SolidIndex index = make_solid_index(grid, solid);
  const double index_s = seconds_since(t0);
  const auto bones = model.tree.bones();
  std::vector<std::vector<int32_t>> seeds;
  std::vector<BoneShape> shapes;
  t0 = std::chrono::steady_clock::now();
  for (const auto& [p, c] : bones) {
    shapes.emplace_back(model.nodes[p], model.node_radii[p], model.nodes[c], model.node_radii[c]);
    seeds.push_back(bone_seeds(index, shapes.back()).voxels);
  }
  const double seeds_s = seconds_since(t0);

  // One bone, one thread: the belly bone (pelvis->spine, bone 0) reaches the whole toy.
  std::vector<float> field;
  double best_one = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    t0 = std::chrono::steady_clock::now();
    fast_marching(index, grid.voxel_size, seeds[0], field);
    best_one = std::min(best_one, seconds_since(t0));
  }
  int64_t reached = 0;
  for (float d : field) reached += d < std::numeric_limits<float>::infinity();

  rusage before{};
  getrusage(RUSAGE_SELF, &before);  // peak so far: grid, index, one field and its scratch
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  double best_all = std::numeric_limits<double>::infinity(), best_assign = best_all,
         best_cut = best_all, best_graph_cut = best_all;
  int64_t cut_pairs = 0, free_voxels = 0;
  const auto graph = bone_graph_distances(model.tree);
  std::vector<int> children(size_t(model.tree.size()), 0);
  for (int p : model.tree.parent)
    if (p >= 0) ++children[size_t(p)];
  for (int r = 0; r < repeats; ++r) {
    t0 = std::chrono::steady_clock::now();
    const auto fields = bone_distances(index, seeds);
    best_all = std::min(best_all, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    BoneAssignment a = assign_bones(fields, &index, &shapes);
    best_assign = std::min(best_assign, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();  // the default labelling: costs, cores, depth, cuts
    std::vector<std::vector<int32_t>> cores;
    for (size_t b = 0; b < bones.size(); ++b)
      cores.push_back(bone_core_seeds(index, shapes[b], children[size_t(bones[b].second)] == 0).voxels);
    GraphCutLabels labels = label_bones_by_graph_cut(index, relative_bone_costs(fields, index, shapes, kDefaultRelativeSofteningM),
                                                      model.tree, CutEdgesOptions{}.threshold, cores, solid_depth(index),
                                                      graph_cut_options);
    free_voxels = labels.free_voxels;
    a.bone = std::move(labels.bone);
    best_graph_cut = std::min(best_graph_cut, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    cut_pairs = cut_edges(index, a.bone, graph).cut_pairs;
    best_cut = std::min(best_cut, seconds_since(t0));
  }

  if (!out_dir.empty()) {
    std::vector<uint8_t> seed_mask(grid.count(), 0);
    for (int32_t s : seeds[0]) seed_mask[index.dense[s]] = 1;
    std::vector<float> dense(grid.count(), std::numeric_limits<float>::infinity());
    for (int32_t s = 0; s < index.size(); ++s) dense[index.dense[s]] = field[s];
    write_raw(out_dir + "/solid.u8", solid);
    write_raw(out_dir + "/seeds.u8", seed_mask);
    write_raw(out_dir + "/fmm.f32", dense);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf(
      "{\"tool\": \"skelseg\", \"resolution\": %d, \"girth\": %.3g, \"voxel_size\": %.9g, \"solid_voxels\": %d, "
      "\"bones\": %zu, \"index_ms\": %.2f, \"seeds_ms\": %.2f, \"one_bone_ms_1thread\": %.2f, "
      "\"one_bone_reached\": %lld, \"voxels_per_s_1thread\": %.4g, \"threads\": %d, "
      "\"all_fields_ms\": %.2f, \"assign_ms\": %.2f, \"graph_cut_ms\": %.2f, \"graph_cut_free_voxels\": %lld, \"cut_ms\": %.2f, \"cut_pairs\": %lld, "
      "\"segment_ms\": %.2f, \"fields_mb\": %.2f, \"peak_rss_before_fields_mb\": %.1f, "
      "\"peak_rss_mb\": %.1f}\n",
      res, girth, grid.voxel_size, index.size(), bones.size(), index_s * 1e3, seeds_s * 1e3,
      best_one * 1e3, (long long)reached, reached / best_one, threads, best_all * 1e3,
      best_assign * 1e3, best_graph_cut * 1e3, (long long)free_voxels, best_cut * 1e3, (long long)cut_pairs,
      (seeds_s + best_all + best_graph_cut + best_cut) * 1e3,
      double(index.size()) * bones.size() * sizeof(float) / 1048576.0, before.ru_maxrss / 1024.0,
      usage.ru_maxrss / 1024.0);
  return 0;
}
