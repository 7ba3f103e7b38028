#include "skelseg/segment/register_segment_stages.h"

#include <algorithm>

#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/distance/bone_core_seeds.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/distance/solid_depth.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/segment/label_bones_by_graph_cut.h"
#include "skelseg/segment/relative_bone_costs.h"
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
    s.version = 6;  // 2: fallback_bones; 3: the artifact records its cut threshold; 4: cuts moved to necks;
                    // 5: relative cost (assign_bones.h); 6: method graph_cut (label_bones_by_graph_cut.h), no neck moves
    s.options_section = "segment";
    const GraphCutLabelOptions graph_cut_defaults;
    s.default_options = {{"method", "graph_cut"},
                         {"cut_threshold", CutEdgesOptions{}.threshold},
                         {"relative_softening_m", kDefaultRelativeSofteningM},
                         {"cut_data_weight", graph_cut_defaults.data_weight},
                         {"cut_depth_exponent", graph_cut_defaults.depth_exponent},
                         {"cut_near_weight", graph_cut_defaults.near_weight},
                         {"cut_band", graph_cut_defaults.band},
                         {"cut_band_voxels", graph_cut_defaults.band_voxels},
                         {"cut_cycles", graph_cut_defaults.cycles},
                         {"cut_core_scale", BoneCoreOptions{}.scale}};
    s.inputs = {{"index", artifact_type<SolidIndex>()},
                {"skeleton", artifact_type<Skeleton3d>()},
                {"distance", collection_type(artifact_type<BoneField>())}};
    s.output_type = artifact_type<Segmentation>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      const JsonRef options = JsonRef(o, "config", "/segment");
      CutEdgesOptions cut_options;
      cut_options.threshold = static_cast<int>(options["cut_threshold"].integer_in(1, 1000));
      const std::string method = options["method"].string();
      if (method != "graph_cut" && method != "least_cost") options["method"].fail("expected \"graph_cut\" or \"least_cost\"");
      AssignOptions assign_options;
      assign_options.relative_softening_m = options["relative_softening_m"].number();
      if (assign_options.relative_softening_m > 0.1)
        options["relative_softening_m"].fail("expected at most 0.1 m (negative: plain distances)");
      if (method == "graph_cut" && !(assign_options.relative_softening_m >= 0))
        options["relative_softening_m"].fail("expected a number in [0, 0.1] m with method \"graph_cut\"");
      GraphCutLabelOptions graph_cut;
      graph_cut.data_weight = options["cut_data_weight"].number();
      if (!(graph_cut.data_weight >= 0 && graph_cut.data_weight <= 1e6)) options["cut_data_weight"].fail("expected a number in [0, 1e6]");
      graph_cut.depth_exponent = options["cut_depth_exponent"].number();
      if (!(graph_cut.depth_exponent >= 0 && graph_cut.depth_exponent <= 8)) options["cut_depth_exponent"].fail("expected a number in [0, 8]");
      graph_cut.near_weight = options["cut_near_weight"].number();
      if (!(graph_cut.near_weight >= 0.5 && graph_cut.near_weight <= 1)) options["cut_near_weight"].fail("expected a number in [0.5, 1]");
      graph_cut.band = options["cut_band"].number();
      if (!(graph_cut.band >= 0 && graph_cut.band <= 1e6)) options["cut_band"].fail("expected a number in [0, 1e6]");
      graph_cut.band_voxels = static_cast<int>(options["cut_band_voxels"].integer_in(-1, 1000));
      graph_cut.cycles = static_cast<int>(options["cut_cycles"].integer_in(0, 100));
      BoneCoreOptions core_options;
      core_options.scale = options["cut_core_scale"].number();
      if (!(core_options.scale > 0 && core_options.scale <= 1)) options["cut_core_scale"].fail("expected a number in (0, 1]");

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
      BoneAssignment assignment;
      GraphCutLabels labels;
      if (method == "least_cost") {
        assignment = assign_bones(distances, &index, &shapes, assign_options);
      } else {
        std::vector<int> children(size_t(skeleton.tree.size()), 0);
        for (int p : skeleton.tree.parent)
          if (p >= 0) ++children[size_t(p)];
        std::vector<std::vector<int32_t>> cores;
        for (const auto& b : bones)
          cores.push_back(bone_core_seeds(index, bone_shape_of(skeleton, b), children[size_t(b.second)] == 0, core_options).voxels);
        labels = label_bones_by_graph_cut(index, relative_bone_costs(distances, index, shapes, assign_options.relative_softening_m),
                                          skeleton.tree, cut_options.threshold, cores, solid_depth(index), graph_cut);
        assignment.bone = std::move(labels.bone);
        assignment.voxels_per_bone.assign(bones.size(), 0);
        for (const int32_t b : assignment.bone) {
          if (b >= 0) ++assignment.voxels_per_bone[size_t(b)];
          else ++assignment.unreachable;
        }
      }
      CutEdges cuts = cut_edges(index, assignment.bone, bone_graph_distances(skeleton.tree), cut_options);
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
                               {"graph_cut_cycles", labels.cycles},
                               {"graph_cut_free_voxels", labels.free_voxels}};
      return StageResult{make_artifact(std::move(seg)), counts};
    };
    registry.add(std::move(s));
  }
}

}  // namespace skelseg
