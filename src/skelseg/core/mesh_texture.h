// A base-colour texture of a Mesh: per-corner texture coordinates into one atlas image.
//
// corner_uv is parallel to Mesh::triangles (three per triangle, in the triangle's corner
// order), in glTF's convention: (0, 0) is the image's top-left corner, u right, v down,
// both in [0, 1], multiples of 1/65535 (the cache and the .glb store them as uint16).
// Corners, not vertices: a vertex on a chart seam has one UV per chart,
// and the writers split it (glTF) or index per polygon corner (FBX). png: the atlas as a
// PNG file's bytes (8-bit RGB, sRGB like the photos it comes from); empty = no texture.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace skelseg {

struct MeshTexture {
  std::vector<std::array<Eigen::Vector2f, 3>> corner_uv;
  std::string png;
  int width = 0, height = 0;  // the atlas, texels

  bool empty() const { return png.empty(); }
};

}  // namespace skelseg
