// How close a coloured mesh comes to the photos it was made from: the mesh rendered from
// each frame's colour camera (render_camera_view.h), once with its texture and once
// with its vertex colours, compared with the photo.
//
// In : the mesh (model frame, m), its texture (may be empty: then only the vertex colours
//      are judged), the frames as TextureViews, depth_tolerance_m.
// Out: PhotoColorError: the mean absolute difference per channel (0-255) over the toy's
//      pixels: those where the mesh is drawn, the depth map has a measurement within
//      depth_tolerance_m of the rendered depth (nothing in front of the toy, no hole),
//      and the pixel is not on the mesh's silhouette (all 8 neighbours drawn too: an edge
//      pixel mixes toy and background in the photo). Per frame, and over all frames
//      (pixel-weighted). The frames are rendered in parallel (TBB).
// The photos are those the texture was baked from, so this is a fit, not a prediction:
// it shows what the texture keeps of the photos that vertex colours lose.
#pragma once

#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/core/mesh_texture.h"
#include "skelseg/texture/texture_view.h"

namespace skelseg {

struct PhotoColorError {
  double textured = 0;  // 0 when there is no texture
  double vertex = 0;
  size_t pixels = 0;
  std::vector<double> frame_textured, frame_vertex;
  std::vector<size_t> frame_pixels;
};

PhotoColorError photo_color_error(const Mesh& mesh, const MeshTexture& texture, const std::vector<TextureView>& views,
                                  double depth_tolerance_m);

}  // namespace skelseg
