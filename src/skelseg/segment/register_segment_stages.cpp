#include "skelseg/segment/register_segment_stages.h"

#include <algorithm>

#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/segment/move_cuts_to_necks.h"
#include "skelseg/skeleton/bone_shape.h"
#include "skelseg/skeleton/bone_shape_of.h"
#include "skelseg/skeleton/register_skeleton_stages.h"

namespace skelseg {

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

void register_segment_stages(StageRegistry& registry) {
  registry.add_type<Segmentation>();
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
      const auto bones = skeleton.tree.bones();
      std::vector<std::vector<float>> distances;
      std::vector<BoneShape> shapes;
      std::vector<std::string> fallback_bones;
      for (size_t b = 0; b < bones.size(); ++b) {
        const BoneField& field = fields.value<BoneField>(skeleton.tree.bone_name(bones[b]));
        distances.push_back(field.distance);
        shapes.push_back(bone_shape_of(skeleton, bones[b]));
        if (field.fallback) {
          fallback_bones.push_back(skeleton.tree.bone_name(bones[b]));
          log_warn("bone_seed_fallback",
                   "bone " + skeleton.tree.bone_name(bones[b]) + ": its shape holds no solid voxel; seeded at the solid voxel nearest its segment",
                   {{"bone", skeleton.tree.bone_name(bones[b])}});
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
