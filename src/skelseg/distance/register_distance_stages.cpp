#include "skelseg/distance/register_distance_stages.h"


#include <tbb/task_arena.h>

#include <algorithm>

#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/core/memory_budget.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/distance/estimate_node_radius.h"
#include "skelseg/distance/fast_marching.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/segment/move_cuts_to_necks.h"
#include "skelseg/skeleton/bone_shape.h"
#include "skelseg/skeleton/bone_shape_of.h"
#include "skelseg/skeleton/register_skeleton_stages.h"

namespace skelseg {

namespace {

// Memory of the bone fields while they are computed and held for the segmentation:
// 4 bytes per solid voxel and bone for the result, and for each bone being marched
// (one per worker) a 20-byte record per solid voxel (fast_marching.cpp) plus a 4-byte
// copy when it is cached.
uint64_t bone_fields_bytes(uint64_t bones, uint64_t solid_voxels) {
  const uint64_t running = std::min<uint64_t>(bones, static_cast<uint64_t>(tbb::this_task_arena::max_concurrency()));
  return bones * solid_voxels * 4 + running * solid_voxels * 24;
}

// The bones in tree order with their shapes (world), as the per-bone stages see them.
struct BoneList {
  std::vector<std::pair<int, int>> bones;
  std::vector<std::string> names;
};
BoneList bone_list(const Skeleton3d& s) {
  BoneList out;
  out.bones = s.tree.bones();
  for (const auto& b : out.bones) out.names.push_back(s.tree.bone_name(b));
  return out;
}


}  // namespace

std::string ArtifactTraits<SolidIndex>::serialize(const SolidIndex& index) {
  ByteWriter w("SKSOLID1");
  w.json({{"grid", json_of(index.grid)}, {"voxels", index.dense.size()}});
  w.array(index.dense);
  w.array(index.neighbours);
  return w.take();
}

SolidIndex ArtifactTraits<SolidIndex>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKSOLID1", "cache");
  SolidIndex index;
  nlohmann::json h = r.json();
  index.grid = volume_grid_of(h.at("grid"));
  index.dense = r.array<int64_t>(int_of<size_t>(h.at("voxels")));
  index.neighbours = r.array<std::array<int32_t, 6>>(index.dense.size());
  r.finish();
  return index;
}

std::string ArtifactTraits<BoneField>::serialize(const BoneField& f) {
  ByteWriter w("SKFIELD1");
  w.json({{"bone", f.bone}, {"seeds", f.seeds}, {"fallback", f.fallback}});
  w.blob(f.distance.data(), f.distance.size() * sizeof(float));
  return w.take();
}

BoneField ArtifactTraits<BoneField>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKFIELD1", "cache");
  nlohmann::json h = r.json();
  BoneField f;
  f.bone = h.at("bone").get<std::string>();
  f.seeds = int_of<int64_t>(h.at("seeds"));
  f.fallback = h.at("fallback").get<bool>();
  f.distance = r.blob_array<float>("bad bone field");
  r.finish();
  return f;
}

std::string ArtifactTraits<Segmentation>::serialize(const Segmentation& s) {
  ByteWriter w("SKSEGM01");
  w.json({{"unreachable", s.unreachable}, {"adjacent_pairs", s.adjacent_pairs}, {"cut_pairs", s.cut_pairs},
          {"cut_threshold", s.cut_threshold}, {"voxels", s.bone.size()}, {"voxels_per_bone", s.voxels_per_bone},
          {"fallback_bones", s.fallback_bones}});
  w.array(s.bone);
  w.array(s.cut_mask);
  return w.take();
}

Segmentation ArtifactTraits<Segmentation>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKSEGM01", "cache");
  nlohmann::json h = r.json();
  Segmentation s;
  s.unreachable = int_of<int64_t>(h.at("unreachable"));
  s.adjacent_pairs = int_of<int64_t>(h.at("adjacent_pairs"));
  s.cut_pairs = int_of<int64_t>(h.at("cut_pairs"));
  s.cut_threshold = int_of<int32_t>(h.at("cut_threshold"));
  s.voxels_per_bone = ints_of<int64_t>(h.at("voxels_per_bone"));
  s.fallback_bones = h.at("fallback_bones").get<std::vector<std::string>>();
  const size_t n = int_of<size_t>(h.at("voxels"));
  s.bone = r.array<int32_t>(n);
  s.cut_mask = r.array<uint8_t>(n);
  r.finish();
  return s;
}

void register_distance_stages(StageRegistry& registry) {
  registry.add_type<SolidIndex>();
  registry.add_type<BoneField>();
  registry.add_type<Segmentation>();
  {
    Stage s;
    s.name = "index_solid";
    s.version = 1;
    s.inputs = {{"clean", artifact_type<CleanVolume>()}};
    s.output_type = artifact_type<SolidIndex>();
    s.run = [](const StageInputs& in, const nlohmann::json&, const std::string&, const StageContext&) {
      const CleanVolume& clean = in.value<CleanVolume>("clean");
      SolidIndex index = make_solid_index(clean.grid, clean.solid);
      nlohmann::json counts = {{"solid_voxels", index.size()}};
      return StageResult{make_artifact(std::move(index)), counts};
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "estimate_node_radii";
    s.version = 2;  // 2: no half-voxel correction in the estimate
    s.options_section = "skeleton";
    s.default_options = {{"radius_scale", NodeRadiusOptions{}.scale}};
    s.inputs = {{"clean", artifact_type<CleanVolume>()}, {"skeleton", artifact_type<Skeleton3d>()}};
    s.output_type = artifact_type<Skeleton3d>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      NodeRadiusOptions options;
      options.scale = JsonRef(o, "config", "/skeleton")["radius_scale"].positive();
      const CleanVolume& clean = in.value<CleanVolume>("clean");
      Skeleton3d skeleton = in.value<Skeleton3d>("skeleton");
      size_t estimated = 0;
      for (SkeletonNode3d& n : skeleton.nodes) {
        if (n.radius) continue;
        n.radius = estimate_node_radius(clean.grid, clean.solid, n.position, options);
        n.radius_estimated = true;
        ++estimated;
      }
      nlohmann::json counts = {{"estimated", estimated}};
      return StageResult{make_artifact(std::move(skeleton)), counts};
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "bone_distance";
    s.version = 2;  // 2: the untidy queue (distances within 0.002 voxel of version 1's)
    s.inputs = {{"index", artifact_type<SolidIndex>()}, {"skeleton", artifact_type<Skeleton3d>()}};
    s.output_type = artifact_type<BoneField>();
    s.for_each = "bone";
    s.items = [](const StageInputs& in, const nlohmann::json&) {
      return bone_list(in.value<Skeleton3d>("skeleton")).names;
    };
    s.run = [](const StageInputs& in, const nlohmann::json&, const std::string& item, const StageContext& context) {
      const SolidIndex& index = in.value<SolidIndex>("index");
      const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
      BoneList list = bone_list(skeleton);
      check_memory_budget(bone_fields_bytes(list.names.size(), static_cast<uint64_t>(index.size())),
                          context.memory_budget(), "annotations", "/skeleton",
                          "the distance fields of " + std::to_string(list.names.size()) + " bones over " +
                              std::to_string(index.size()) + " solid voxels");
      size_t b = 0;
      while (b < list.names.size() && list.names[b] != item) ++b;
      if (b == list.names.size()) throw InternalError("no bone " + item);
      BoneSeeds seeds = bone_seeds(index, bone_shape_of(skeleton, list.bones[b]));
      BoneField field;
      field.bone = item;
      field.seeds = static_cast<int64_t>(seeds.voxels.size());
      field.fallback = seeds.fallback;
      fast_marching(index, index.grid.voxel_size, seeds.voxels, field.distance);
      int64_t reached = 0;
      for (float d : field.distance) reached += std::isfinite(d) ? 1 : 0;
      nlohmann::json counts = {{"seeds", field.seeds}, {"reached", reached}, {"fallback", field.fallback ? 1 : 0}};
      return StageResult{make_artifact(std::move(field)), counts};
    };
    registry.add(std::move(s));
  }
  {
    Stage s;
    s.name = "assign_and_cut";
    s.version = 5;  // 2: fallback_bones; 3: the artifact records its cut threshold; 4: cuts moved to necks;
                    // 5: relative cost (assign_bones.h)
    s.options_section = "segment";
    s.default_options = {{"cut_threshold", CutEdgesOptions{}.threshold},
                         {"neck_band_voxels", NeckOptions{}.band_voxels},
                         {"relative_softening_m", kDefaultRelativeSofteningM}};
    s.inputs = {{"index", artifact_type<SolidIndex>()},
                {"skeleton", artifact_type<Skeleton3d>()},
                {"distance", collection_type(artifact_type<BoneField>())}};
    s.output_type = artifact_type<Segmentation>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      CutEdgesOptions cut_options;
      cut_options.threshold = static_cast<int>(JsonRef(o, "config", "/segment")["cut_threshold"].integer_in(1, 1000));
      NeckOptions neck_options;
      neck_options.band_voxels = static_cast<int>(JsonRef(o, "config", "/segment")["neck_band_voxels"].integer_in(0, 64));
      const SolidIndex& index = in.value<SolidIndex>("index");
      const Skeleton3d& skeleton = in.value<Skeleton3d>("skeleton");
      const CollectionArtifact& fields = in.collection("distance");
      BoneList list = bone_list(skeleton);
      std::vector<std::vector<float>> distances;
      std::vector<BoneShape> shapes;
      std::vector<std::string> fallback_bones;
      for (size_t b = 0; b < list.names.size(); ++b) {
        const BoneField& field = fields.value<BoneField>(list.names[b]);
        distances.push_back(field.distance);
        shapes.push_back(bone_shape_of(skeleton, list.bones[b]));
        if (field.fallback) {
          fallback_bones.push_back(list.names[b]);
          log_warn("bone_seed_fallback",
                   "bone " + list.names[b] + ": its shape holds no solid voxel; seeded at the solid voxel nearest its segment",
                   {{"bone", list.names[b]}});
        }
      }
      AssignOptions assign_options;
      assign_options.relative_softening_m = JsonRef(o, "config", "/segment")["relative_softening_m"].number();
      if (assign_options.relative_softening_m > 0.1)
        JsonRef(o, "config", "/segment")["relative_softening_m"].fail("expected at most 0.1 m (negative: plain distances)");
      BoneAssignment assignment = assign_bones(distances, &index, &shapes, assign_options);
      const auto graph = bone_graph_distances(skeleton.tree);
      const NeckCounts necks = move_cuts_to_necks(index, assignment.bone, graph, cut_options.threshold, neck_options);
      if (necks.changed > 0) {  // the counts per bone follow the moved voxels
        std::fill(assignment.voxels_per_bone.begin(), assignment.voxels_per_bone.end(), 0);
        for (const int32_t b : assignment.bone)
          if (b >= 0) ++assignment.voxels_per_bone[size_t(b)];
      }
      CutEdges cuts = cut_edges(index, assignment.bone, graph, cut_options);
      Segmentation seg;
      seg.bone = std::move(assignment.bone);
      seg.cut_mask = std::move(cuts.cut_mask);
      seg.voxels_per_bone = assignment.voxels_per_bone;
      seg.unreachable = assignment.unreachable;
      seg.adjacent_pairs = cuts.adjacent_pairs;
      seg.cut_pairs = cuts.cut_pairs;
      seg.cut_threshold = cut_options.threshold;
      seg.fallback_bones = std::move(fallback_bones);
      nlohmann::json counts = {{"unreachable", seg.unreachable},
                               {"adjacent_pairs", seg.adjacent_pairs},
                               {"cut_pairs", seg.cut_pairs},
                               {"fallback_bones", seg.fallback_bones.size()},
                               {"neck_band_voxels", necks.band},
                               {"moved_to_necks", necks.changed}};
      return StageResult{make_artifact(std::move(seg)), counts};
    };
    registry.add(std::move(s));
  }
}

}  // namespace skelseg
