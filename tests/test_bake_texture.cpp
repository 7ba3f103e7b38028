// The baked texture of whole synthetic scans against the photos it comes from: the
// textured mesh, rendered from every camera of the scan, is clearly closer to the photos
// than the vertex-coloured one; an exposure that drifts between frames is levelled at the
// seams; a run without a texture keeps the vertex colours.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "skelseg/core/rig.h"
#include "skelseg/io/decode_png.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "skelseg/skin/register_skin_stages.h"
#include "skelseg/texture/load_texture_views.h"
#include "skelseg/texture/photo_color_error.h"
#include "support/rig_cases.h"
#include "support/synth_pipeline.h"
#include "support/testing.h"

namespace skelseg {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

SynthOptions humanoid() {
  SynthOptions o;
  o.toy = "humanoid";
  o.seed = 3;
  o.cameras = 24;
  o.rings = 2;
  return o;
}

const nlohmann::json& counts_of(const PipelineResult& result, const std::string& id) {
  for (const StageRecord& r : result.records)
    if (r.name == id) return r.counts;
  throw std::runtime_error("no record of " + id);
}

nlohmann::json config(const nlohmann::json& texture) {
  return {{"format", "skelseg-config/1"}, {"texture", texture}};
}

TEST(BakeTexture, TheTextureIsClearlyCloserToThePhotosThanVertexColours) {
  ScratchDir dir("bake_texture_photos");
  const SynthResult s = synth_scan(humanoid(), dir / "scan");
  const testing::SynthPipelineRun run = testing::run_builtin_pipeline(s);
  const Rig& rig = value_of<Rig>(*run.result.outputs.at("skin"));
  ASSERT_FALSE(rig.texture.empty());
  ASSERT_EQ(rig.texture.corner_uv.size(), rig.mesh.triangles.size());
  EXPECT_EQ(rig.texture.width, 2048);
  const nlohmann::json& baked = counts_of(run.result, "texture");
  EXPECT_GT(baked.at("photo_triangles").get<double>(), 0.8 * double(rig.mesh.triangles.size())) << baked.dump();
  EXPECT_GT(baked.at("fused_triangles").get<double>(), 0) << "the underside is seen by no camera";
  // Every camera of the scan, not only the report's nine.
  const ModelFrame& frame = value_of<ModelFrame>(*run.result.outputs.at("frame"));
  const auto views = load_texture_views(run.scan, frame.world_to_model, 1000);
  ASSERT_EQ(views.size(), run.scan.frames.size());
  const PhotoColorError error = photo_color_error(rig.mesh, rig.texture, views, 2 * frame.grid.voxel_size);
  EXPECT_GT(error.pixels, 50000u);
  EXPECT_LT(error.textured, 0.7 * error.vertex) << "texture " << error.textured << ", vertex colours " << error.vertex;
  for (size_t f = 0; f < views.size(); ++f) {
    if (error.frame_pixels[f] <= 1000) continue;
    EXPECT_LT(error.frame_textured[f], error.frame_vertex[f]) << "frame " << f;
  }
  // The report measures the same way on its nine frames.
  const nlohmann::json& report = counts_of(run.result, "figures_texture");
  EXPECT_LT(report.at("color_error_texture").get<double>(), 0.7 * report.at("color_error_vertex").get<double>());
}

// An artist's character with its own texture (the Fox of ../shared/external/models, its
// first contact-pose case): the photos' flat-shaded facets are kept, not blurred.
TEST(BakeTexture, AnArtistsTexturedCharacterIsClearlyCloserToItsPhotos) {
  ScratchDir dir("bake_texture_fox");
  const auto cases = testing::rig_cases();
  const auto fox = std::find_if(cases.begin(), cases.end(), [](const testing::RigCase& c) {
    return c.options.model_file.find("Fox.glb") != std::string::npos;
  });
  ASSERT_NE(fox, cases.end());
  const SynthResult s = synth_scan(fox->options, dir / "scan");
  const testing::SynthPipelineRun run = testing::run_builtin_pipeline(s);
  const Rig& rig = value_of<Rig>(*run.result.outputs.at("skin"));
  ASSERT_FALSE(rig.texture.empty());
  const ModelFrame& frame = value_of<ModelFrame>(*run.result.outputs.at("frame"));
  const auto views = load_texture_views(run.scan, frame.world_to_model, 1000);
  const PhotoColorError error = photo_color_error(rig.mesh, rig.texture, views, 2 * frame.grid.voxel_size);
  EXPECT_GT(error.pixels, 20000u);
  EXPECT_LT(error.textured, 0.7 * error.vertex) << fox->name << ": texture " << error.textured << ", vertex colours "
                                                << error.vertex;
  std::cout << fox->name << ": photo error per channel " << error.textured << " textured, " << error.vertex
            << " vertex colours, over " << error.pixels << " pixels of " << views.size() << " frames\n";
}

// Every other frame a third darker, as an auto-exposing camera gives: the chart seams are
// levelled (the colours of a seam vertex in its two charts come together) when
// texture.level_seams is on, and stay apart when it is off.
TEST(BakeTexture, AnExposureThatDriftsBetweenFramesIsLevelledAtTheSeams) {
  ScratchDir dir("bake_texture_exposure");
  const SynthResult s = synth_scan(humanoid(), dir / "scan");
  const Scan scan = read_scan(s.scan_dir);
  for (size_t f = 1; f < scan.frames.size(); f += 2) {
    cv::Mat bgr = decode_png(testing::read_text(scan.frames[f].color), scan.frames[f].color.string(), "color");
    bgr.convertTo(bgr, CV_8UC3, 0.67);
    testing::write_text(scan.frames[f].color, encode_png(bgr));
  }
  double after[2] = {0, 0}, before[2] = {0, 0};
  for (int level = 0; level < 2; ++level) {
    const nlohmann::json c = config({{"level_seams", level == 1}});
    const testing::SynthPipelineRun run = testing::run_builtin_pipeline(s, &c);
    const nlohmann::json& baked = counts_of(run.result, "texture");
    before[level] = baked.at("seam_median_before").get<double>();
    after[level] = baked.at("seam_median_after").get<double>();
  }
  EXPECT_NEAR(before[0], before[1], 1e-9);  // the same charts either way
  EXPECT_LT(after[1], 0.5 * after[0]) << "levelled " << after[1] << ", not levelled " << after[0];
  std::cout << "exposure drift: seam median " << after[0] << " not levelled, " << after[1] << " levelled\n";
}

TEST(BakeTexture, DisabledGivesARigWithItsVertexColoursOnly) {
  ScratchDir dir("bake_texture_disabled");
  const SynthResult s = synth_scan(humanoid(), dir / "scan");
  const nlohmann::json c = config({{"enabled", false}});
  const testing::SynthPipelineRun run = testing::run_builtin_pipeline(s, &c);
  const Rig& rig = value_of<Rig>(*run.result.outputs.at("skin"));
  EXPECT_TRUE(rig.texture.empty());
  EXPECT_TRUE(rig.texture.corner_uv.empty());
  EXPECT_EQ(counts_of(run.result, "texture").at("textured"), 0);
  EXPECT_EQ(counts_of(run.result, "figures_texture").count("color_error_texture"), 0u);
}

}  // namespace
}  // namespace skelseg
