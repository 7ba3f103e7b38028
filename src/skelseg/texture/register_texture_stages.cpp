#include "skelseg/texture/register_texture_stages.h"

#include <algorithm>
#include <cmath>

#include "skelseg/core/byte_buffer.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "skelseg/texture/bake_texture.h"
#include "skelseg/texture/load_texture_views.h"

namespace skelseg {

std::string ArtifactTraits<MeshTexture>::serialize(const MeshTexture& texture) {
  ByteWriter w("SKTEX002");
  w.reserve(4096 + texture.corner_uv.size() * sizeof(texture.corner_uv[0]) + texture.png.size());
  w.json({{"width", texture.width}, {"height", texture.height}, {"triangles", texture.corner_uv.size()}});
  // Corner UVs are multiples of 1/65535 (bake_texture quantises them, as the .glb stores
  // them): two bytes each here, read back exactly.
  std::vector<uint16_t> uv;
  uv.reserve(texture.corner_uv.size() * 6);
  for (const auto& corners : texture.corner_uv)
    for (const Eigen::Vector2f& c : corners)
      for (int a = 0; a < 2; ++a) uv.push_back(uint16_t(std::lround(std::clamp(c[a], 0.0f, 1.0f) * 65535.0f)));
  w.array(uv);
  w.blob(texture.png);
  return w.take();
}

MeshTexture ArtifactTraits<MeshTexture>::deserialize(const std::string& bytes) {
  ByteReader r(bytes, "SKTEX002", "cache");
  nlohmann::json h = r.json();
  MeshTexture texture;
  texture.width = int_of<int>(h.at("width"));
  texture.height = int_of<int>(h.at("height"));
  const size_t triangles = int_of<size_t>(h.at("triangles"));
  const std::vector<uint16_t> uv = r.array<uint16_t>(triangles * 6);
  texture.corner_uv.resize(triangles);
  for (size_t t = 0; t < triangles; ++t)
    for (int k = 0; k < 3; ++k)
      texture.corner_uv[t][size_t(k)] = Eigen::Vector2f(float(uv[6 * t + 2 * size_t(k)]) / 65535.0f,
                                                       float(uv[6 * t + 2 * size_t(k) + 1]) / 65535.0f);
  texture.png = r.blob();
  r.finish();
  return texture;
}


void register_texture_stages(StageRegistry& registry) {
  registry.add_type<MeshTexture>();
  {  // (A texture_rig stage joined rig and texture until the skin stage took the texture:
     // its cache entry copied the whole rig on every edit.)
    Stage s;
    s.name = "bake_texture";
    s.version = 1;
    s.options_section = "texture";
    const BakeTextureOptions d;
    s.default_options = {{"enabled", true},
                         {"size", d.size},
                         {"texels_per_pixel", d.texels_per_pixel},
                         {"max_frames", 64},
                         {"smoothness", d.frames.smoothness},
                         {"min_facing", d.frames.min_facing},
                         {"depth_tolerance_voxels", 2.0},
                         {"level_seams", d.level_seams}};
    s.inputs = {{"scan", artifact_type<Scan>()}, {"mesh", artifact_type<Mesh>()}, {"frame", artifact_type<ModelFrame>()}};
    s.output_type = artifact_type<MeshTexture>();
    s.run = [](const StageInputs& in, const nlohmann::json& o, const std::string&, const StageContext&) {
      JsonRef j(o, "config", "/texture");
      const bool enabled = j["enabled"].boolean();
      BakeTextureOptions options;
      options.size = int(j["size"].integer_in(64, 8192));
      options.texels_per_pixel = j["texels_per_pixel"].number();
      if (!(options.texels_per_pixel > 0 && options.texels_per_pixel <= 8))
        j["texels_per_pixel"].fail("expected a number in (0, 8]");
      const size_t max_frames = size_t(j["max_frames"].integer_in(1, 100000));
      options.frames.smoothness = j["smoothness"].number();
      if (!(options.frames.smoothness >= 0 && options.frames.smoothness <= 100)) j["smoothness"].fail("expected a number in [0, 100]");
      options.frames.min_facing = j["min_facing"].number();
      if (!(options.frames.min_facing >= 0 && options.frames.min_facing < 1)) j["min_facing"].fail("expected a number in [0, 1)");
      const double tolerance_voxels = j["depth_tolerance_voxels"].number();
      if (!(tolerance_voxels > 0 && tolerance_voxels <= 100)) j["depth_tolerance_voxels"].fail("expected a number in (0, 100]");
      options.level_seams = j["level_seams"].boolean();
      const Scan& scan = in.value<Scan>("scan");
      const Mesh& mesh = in.value<Mesh>("mesh");
      const ModelFrame& frame = in.value<ModelFrame>("frame");
      options.frames.depth_tolerance_m = tolerance_voxels * frame.grid.voxel_size;
      options.fused_texel_m = 0.5 * frame.grid.voxel_size;
      auto skipped = [](const std::string& why) {
        log_info("texture_skipped", "no texture is baked: " + why);
        return StageResult{make_artifact(MeshTexture{}), nlohmann::json{{"textured", 0}}};
      };
      if (!enabled) return skipped("texture.enabled is false");
      const std::vector<TextureView> views = load_texture_views(scan, frame.world_to_model, max_frames);
      if (views.empty()) return skipped("the scan has no colour frames");
      BakedTexture baked = bake_texture(mesh, views, options);
      nlohmann::json counts = {{"textured", 1},
                               {"frames_read", views.size()},
                               {"frames_used", baked.frames_used},
                               {"charts", baked.charts},
                               {"fused_charts", baked.fused_charts},
                               {"photo_triangles", baked.photo_triangles},
                               {"fused_triangles", baked.fused_triangles},
                               {"smoothing_moves", baked.frames.label_changes},
                               {"merged_triangles", baked.frames.merged_triangles},
                               {"texels_per_pixel", baked.texels_per_pixel},
                               {"atlas_fill", baked.atlas_fill},
                               {"seam_median_before", baked.seam_median_before},
                               {"seam_median_after", baked.seam_median_after},
                               {"png_bytes", baked.texture.png.size()}};
      return StageResult{make_artifact(std::move(baked.texture)), counts};
    };
    registry.add(std::move(s));
  }
}

}  // namespace skelseg
