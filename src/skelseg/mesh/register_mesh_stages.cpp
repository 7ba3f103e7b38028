#include "skelseg/mesh/register_mesh_stages.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>

#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/mesh/check_mesh_edges.h"
#include "skelseg/mesh/simplify_mesh.h"
#include "skelseg/regress/distances_to_surface.h"
#include "skelseg/mesh/mesh_with_cuts.h"
#include "skelseg/mesh/relabel_by_bone_shapes.h"
#include "skelseg/mesh/sample_fused_colors.h"
#include "skelseg/mesh/vertex_normals.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/skeleton/bone_shape_of.h"
#include "skelseg/skeleton/register_skeleton_stages.h"

namespace skelseg {

std::string ArtifactTraits<Mesh>::serialize(const Mesh& m) {
  ByteWriter w("SKMESH01");
  w.reserve(4096 + m.positions.size() * (sizeof(Eigen::Vector3f) * 2 + 3 + 3 * sizeof(int32_t)) +
            m.triangles.size() * sizeof(std::array<int32_t, 3>));
  w.json({{"vertices", m.positions.size()}, {"triangles", m.triangles.size()}});
  w.array(m.positions);
  w.array(m.normals);
  w.array(m.colors);
  w.array(m.bone);
  w.array(m.solid_voxel);
  w.array(m.part);
  w.array(m.triangles);
  return w.take();
}

Mesh ArtifactTraits<Mesh>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKMESH01", "cache");
  nlohmann::json h = r.json();
  const size_t n = int_of<size_t>(h.at("vertices")), t = int_of<size_t>(h.at("triangles"));
  Mesh m;
  m.positions = r.array<Eigen::Vector3f>(n);
  m.normals = r.array<Eigen::Vector3f>(n);
  m.colors = r.array<std::array<uint8_t, 3>>(n);
  m.bone = r.array<int32_t>(n);
  m.solid_voxel = r.array<int32_t>(n);
  m.part = r.array<int32_t>(n);
  m.triangles = r.array<std::array<int32_t, 3>>(t);
  r.finish();
  return m;
}

void register_mesh_stages(StageRegistry& registry) {
  registry.add_type<Mesh>();
  Stage s;
  s.name = "mesh_with_cuts";
  s.version = 4;  // 2: unreached voxels are left out; 3: vertex bones re-judged by the bone shapes;
                  // 4: colours from surface_colors, not the whole TSDF (same values)
  s.options_section = "mesh";
  s.default_options = {{"cut_gap_voxels", MeshWithCutsOptions{}.cut_gap_voxels},
                       {"min_part_voxels", MeshWithCutsOptions{}.min_part_voxels},
                       {"bone_by_shape", true},
                       {"bone_by_shape_margin_voxels", 2.0}};
  s.inputs = {{"clean", artifact_type<CleanVolume>()},       {"colors", artifact_type<SurfaceColors>()},
              {"index", artifact_type<SolidIndex>()},        {"segment", artifact_type<Segmentation>()},
              {"skeleton", artifact_type<Skeleton3d>()},     {"frame", artifact_type<ModelFrame>()}};
  s.output_type = artifact_type<Mesh>();
  s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
    MeshWithCutsOptions options;
    JsonRef j(o, "config", "/mesh");
    options.cut_gap_voxels = j["cut_gap_voxels"].number();
    options.min_part_voxels = j["min_part_voxels"].number();
    const bool bone_by_shape = j["bone_by_shape"].boolean();
    const double margin_voxels = j["bone_by_shape_margin_voxels"].number();
    if (!(margin_voxels >= 0)) throw InputError("config", "/mesh/bone_by_shape_margin_voxels", "must be at least 0");
    const CleanVolume& clean = in.value<CleanVolume>("clean");

    const Segmentation& segmentation = in.value<Segmentation>("segment");
    options.cut_threshold = segmentation.cut_threshold;
    const ModelFrame& frame = in.value<ModelFrame>("frame");
    try {
      options.check();
    } catch (const InputError& e) {
      throw InputError("config", "/mesh/" + e.field(), e.message());
    }
    MeshCutCounts cut_counts;
    Mesh mesh = mesh_with_cuts(clean, in.value<SolidIndex>("index"), segmentation.bone,
                               bone_graph_distances(in.value<Skeleton3d>("skeleton").tree), frame.world_to_model,
                               options, &cut_counts);
    if (mesh.triangles.empty())
      throw InputError("scan", "",
                       "nothing of the toy is left after the clean-up (no solid voxel above the ground cut "
                       "inside the fusion cube), so there is no surface to mesh: check where the scan's "
                       "volume lies, the ground clicks, and cleanup.ground_margin_voxels");
    RelabelCounts relabel;
    if (bone_by_shape) {
      const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
      relabel = relabel_by_bone_shapes(mesh, bone_shapes_of(skeleton), frame.world_to_model, bone_graph_distances(skeleton.tree),
                                       options.cut_threshold, margin_voxels * clean.grid.voxel_size);
    }
    // The closedness check reads only the triangles: it runs beside normals and colours.
    size_t uncoloured = 0;
    MeshEdgeCheck edges;
    tbb::parallel_invoke([&] { edges = check_mesh_edges(mesh); },
                         [&] {
                           vertex_normals(mesh);
                           uncoloured = sample_fused_colors(in.value<SurfaceColors>("colors"), frame.world_to_model, mesh);
                         });
    if (!edges.watertight())
      throw InternalError("mesh_with_cuts produced a mesh that is not closed (" + std::to_string(edges.open_edges) +
                          " open, " + std::to_string(edges.overshared_edges) + " overshared, " +
                          std::to_string(edges.misoriented_edges) + " misoriented edges)");
    int parts = 0;
    for (int32_t p : mesh.part) parts = std::max(parts, p + 1);
    nlohmann::json counts = {{"vertices", mesh.positions.size()},
                             {"triangles", mesh.triangles.size()},
                             {"parts", parts},
                             {"surface_triangles", cut_counts.surface_triangles},
                             {"cut_triangles", cut_counts.cut_triangles},
                             {"cracks_removed", cut_counts.cracks_removed},
                             {"specks_removed", cut_counts.specks_removed},
                             {"uncoloured_vertices", uncoloured},
                             {"relabelled_by_shape", relabel.relabelled},
                             {"relabel_reverted", relabel.reverted}};
    return StageResult{make_artifact(std::move(mesh)), counts};
  };
  registry.add(std::move(s));

  Stage simplify;
  simplify.name = "simplify_mesh";
  simplify.version = 1;
  simplify.options_section = "mesh";
  simplify.default_options = {{"target_triangles", SimplifyMeshOptions{}.target_triangles},
                              {"simplify_max_error_voxels", SimplifyMeshOptions{}.max_error_voxels}};
  simplify.inputs = {{"mesh", artifact_type<Mesh>()},
                     {"segment", artifact_type<Segmentation>()},
                     {"skeleton", artifact_type<Skeleton3d>()},
                     {"frame", artifact_type<ModelFrame>()}};
  simplify.output_type = artifact_type<Mesh>();
  simplify.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
    JsonRef j(o, "config", "/mesh");
    SimplifyMeshOptions options;
    options.target_triangles = j["target_triangles"].integer_in(0, int64_t(1) << 40);
    options.max_error_voxels = j["simplify_max_error_voxels"].number();
    if (!(options.max_error_voxels > 0 && options.max_error_voxels <= 100))
      j["simplify_max_error_voxels"].fail("expected a number in (0, 100]");
    const Mesh& full = in.value<Mesh>("mesh");
    const double voxel = in.value<ModelFrame>("frame").grid.voxel_size;
    const auto graph = bone_graph_distances(in.value<Skeleton3d>("skeleton").tree);
    options.bone_graph = &graph;
    options.cut_threshold = in.value<Segmentation>("segment").cut_threshold;
    SimplifiedMesh simplified = simplify_mesh(full, voxel, options);
    // The geometric error, measured: a full-mesh vertex's distance to the kept surface. A
    // kept vertex lies on it (0); of the dropped ones an even sample of at most 16384 is
    // measured (every vertex took 1-2 s of the stage on 173k vertices), which gives the
    // mean over all vertices and the worst of the sample.
    double mean = 0, worst = 0;
    if (simplified.mesh.triangles.size() != full.triangles.size()) {
      std::vector<uint8_t> kept(full.positions.size(), 0);
      for (int32_t v : simplified.source_vertex) kept[size_t(v)] = 1;
      std::vector<Eigen::Vector3f> dropped;
      for (size_t v = 0; v < kept.size(); ++v)
        if (!kept[v]) dropped.push_back(full.positions[v]);
      const size_t step = std::max<size_t>(1, (dropped.size() + 16383) / 16384);
      std::vector<Eigen::Vector3f> sample;
      for (size_t i = 0; i < dropped.size(); i += step) sample.push_back(dropped[i]);
      const std::vector<double> d = distances_to_surface(sample, simplified.mesh.positions, simplified.mesh.triangles);
      for (double x : d) {
        mean += x;
        worst = std::max(worst, x);
      }
      mean = d.empty() ? 0 : mean / double(d.size()) * double(dropped.size()) / double(full.positions.size());
    }
    nlohmann::json counts = {{"triangles_before", simplified.triangles_before},
                             {"triangles", simplified.mesh.triangles.size()},
                             {"vertices", simplified.mesh.positions.size()},
                             {"parts_simplified", simplified.parts_simplified},
                             {"parts_retried", simplified.parts_retried},
                             {"parts_kept_whole", simplified.parts_kept_whole},
                             {"mean_error_voxels", mean / voxel},
                             {"max_error_voxels", worst / voxel}};
    return StageResult{make_artifact(std::move(simplified.mesh)), counts};
  };
  registry.add(std::move(simplify));
}

}  // namespace skelseg
