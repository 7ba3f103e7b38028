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

void register_distance_stages(StageRegistry& registry) {
  registry.add_type<SolidIndex>();
  registry.add_type<BoneField>();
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
}

}  // namespace skelseg
