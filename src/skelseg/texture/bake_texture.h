// A base-colour texture baked from the scan's photos onto the final mesh.
//
// In : the mesh (model frame, m; closed parts, CCW from outside; colours = the fused
//      colour), the scan's frames as TextureViews (texture_view.h), options.
// Out: BakedTexture: a MeshTexture (per-corner UVs, the atlas as PNG) and counts.
//   1. Each triangle's photo: choose_triangle_frames (visible, facing, close, sharp,
//      smooth); a triangle no frame sees keeps the fused colour.
//   2. Charts: edge-connected triangles that share a photo. A chart's UVs are its
//      corners' projections into that photo, scaled by texels_per_pixel, so the chart
//      is a copy of the photo's pixels with no distortion. The triangles no photo sees
//      form fused-colour charts: edge-connected, normals within 60 degrees of the first
//      triangle's, projected along that normal at one texel per fused_texel_m.
//   3. Levelling: level_chart_seams gives each (vertex, chart) an RGB offset so that a
//      seam's two sides agree (robustly: occlusion edges and stripes a pixel off do not
//      count): the photo charts among themselves, then the fused-colour charts towards
//      the levelled photos (which they do not pull).
//   4. Atlas: the charts' bounding rectangles (plus padding_texels on each side), packed
//      by pack_rectangles into size x size texels; when they do not fit, every chart's
//      scale shrinks by 0.8 until they do. A texel inside a triangle takes its photo's
//      colour there (bilinear; a fused chart: the vertex colours interpolated) plus the
//      interpolated offset; the padding is then filled outwards from the charts' texels,
//      against bleeding.
// The atlas is always size x size (its unused area compresses to almost nothing).
// Errors: InputError("config", "/texture/size", ...) when even 1/100 texel per photo
//      pixel does not fit; std::invalid_argument for a view without colour (a caller bug).
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/core/mesh_texture.h"
#include "skelseg/texture/choose_triangle_frames.h"
#include "skelseg/texture/level_chart_seams.h"
#include "skelseg/texture/texture_view.h"

namespace skelseg {

struct BakeTextureOptions {
  int size = 2048;                // atlas edge, texels
  double texels_per_pixel = 1.0;  // chart scale: the photos hold no finer detail
  int padding_texels = 2;         // around each chart, filled from its border
  bool level_seams = true;        // level the photo charts among themselves (the fused ones always follow)
  double fused_texel_m = 0.001;   // texel size of the fused-colour charts (the stage: half a voxel)
  TriangleFrameOptions frames;
  SeamLevelOptions seams;
};

struct BakedTexture {
  MeshTexture texture;
  cv::Mat atlas;                   // CV_8UC3 RGB, the image the PNG holds
  size_t charts = 0;               // photo charts
  size_t fused_charts = 0;
  size_t photo_triangles = 0;      // painted from a photo
  size_t fused_triangles = 0;      // painted from the fused colour
  size_t frames_used = 0;
  double texels_per_pixel = 0;     // the scale that fitted
  double atlas_fill = 0;           // fraction of the atlas's texels in use
  double seam_median_before = 0;   // median RGB distance of a vertex's colours in two photo charts (0-255), before levelling
  double seam_median_after = 0;    // ... and after
  TriangleFrames frames;
};

BakedTexture bake_texture(const Mesh& mesh, const std::vector<TextureView>& views,
                          const BakeTextureOptions& options = {});

}  // namespace skelseg
