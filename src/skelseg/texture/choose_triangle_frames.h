// Which photo paints each triangle (Waechter, Moehrle and Goesele 2014, "Let There Be
// Color!", section 4, with a simpler data term and solver).
//
// In : a closed mesh (model frame, m; CCW from outside), the scan's frames as
//      TextureViews, options.
// Out: TriangleFrames: per triangle the chosen frame (index into the views) or -1 when
//      no frame sees it (the underside, deep folds): those keep the fused colour.
//   Visible in a frame means: every corner projects into the photo, the triangle faces
//   the camera (cosine of normal and view ray at least min_facing), its corners and
//   centre are not behind the mesh itself (a z-buffer of the mesh from the colour camera,
//   within depth_tolerance_m) and the depth map agrees at its centre (a measured depth
//   there, within depth_tolerance_m of the triangle's): nothing is painted from a frame
//   whose depth says the triangle is hidden (by the toy or by anything else).
//   Quality of a visible (triangle, frame): the triangle's projected area in photo pixels
//   (close and facing) times the frame's sharpness. Data cost 1 - quality / best quality
//   of that triangle; a Potts term of `smoothness` per edge whose two triangles take
//   different frames. Minimised approximately: a greedy cover first (the frame that is
//   near-best, data cost at most near_best, for the most triangles takes them all, then
//   the next frame, ...: large charts), then iterated conditional modes (each step
//   lowers the energy; it stops in a local minimum), each triangle choosing only among
//   the frames that see it; last, a chart of fewer than min_chart_triangles takes a
//   neighbouring chart's frame when that frame sees all of it (most shared edges first).
// Frames are rendered in parallel (TBB).
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/core/mesh.h"
#include "skelseg/texture/texture_view.h"

namespace skelseg {

struct TriangleFrameOptions {
  double min_facing = 0.15;         // cosine; about 81 degrees from the normal at most
  double depth_tolerance_m = 0.004; // the stage passes 2 voxels
  double smoothness = 0.5;          // Potts weight per edge, in data-cost units (0..1)
  double near_best = 0.5;           // data cost a frame may have and still start as a triangle's frame
  int max_sweeps = 10;              // ICM sweeps (it stops earlier when nothing changes)
  int min_chart_triangles = 50;     // smaller charts join a neighbour whose frame sees them all
};

struct TriangleFrames {
  std::vector<int32_t> frame;    // per triangle; -1 = seen by no frame
  size_t seen_triangles = 0;     // triangles some frame sees
  size_t label_changes = 0;      // moves the smoothing made
  size_t merged_triangles = 0;   // triangles of small charts given a neighbour's frame
  double energy_before = 0, energy_after = 0;
};

TriangleFrames choose_triangle_frames(const Mesh& mesh, const std::vector<TextureView>& views,
                                      const TriangleFrameOptions& options = {});

// The three edge-neighbours of each triangle (-1 on an open edge), from shared vertex
// pairs: a slit's two sheets use different vertices, so parts never neighbour.
std::vector<std::array<int32_t, 3>> triangle_neighbours(const std::vector<std::array<int32_t, 3>>& triangles);

}  // namespace skelseg
