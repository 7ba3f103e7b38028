#include "skelseg/report/render_removed_voxels.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <cmath>
#include <iterator>
#include <string>

#include "skelseg/core/error.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_mesh.h"
#include "skelseg/render/voxel_boundary_mesh.h"

namespace skelseg {

namespace {

// A layer of voxels drawn over a render of the mesh (x-ray: they show even where the
// surface hides them), both fitted to the same box.
cv::Mat xray(const MeshRender& base, const SolidIndex& set, const Eigen::Isometry3d& world_to_model,
             const std::array<uint8_t, 3>& rgb, const RenderView& view, const RenderOptions& options) {
  cv::Mat out = base.image.clone();
  if (set.size() == 0) return out;
  const Mesh cubes = voxel_boundary_mesh(set, world_to_model);
  const std::vector<std::array<uint8_t, 3>> colors(cubes.positions.size(), rgb);
  const MeshRender layer = render_mesh(cubes.positions, cubes.triangles, colors, {}, view, options);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      if (!std::isfinite(layer.depth.at<float>(y, x))) continue;
      const cv::Vec3b a = out.at<cv::Vec3b>(y, x), b = layer.image.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) out.at<cv::Vec3b>(y, x)[c] = uint8_t((a[c] + 3 * b[c]) / 4);
    }
  return out;
}

std::vector<int64_t> dense_ids(const std::vector<int32_t>& ids) { return {ids.begin(), ids.end()}; }

}  // namespace

ReportSection render_removed_voxels(const Mesh& mesh, const CleanVolume& clean, const SurfaceColors& colors,
                                    const SolidIndex& index, const Segmentation& segmentation,
                                    const Eigen::Isometry3d& world_to_model, const ReportFigureOptions& options) {
  ReportSection s;
  RenderOptions render;
  render.width = render.height = options.image_size;
  render.fit_box = points_box(mesh.positions);
  render.cull_back_faces = true;  // the mesh's parts are closed and outward (mesh_with_cuts)
  s.title = "Removed and cut voxels";
  s.intro = "Drawn through the surface (x-ray) over the mesh in grey.";
  const VolumeGrid& grid = clean.grid;
  if (!(colors.grid == grid) || !(index.grid == grid))
    throw InternalError("render_removed_voxels: the volumes' grids differ");
  const std::vector<std::array<uint8_t, 3>> grey(mesh.positions.size(), {205, 205, 205});
  // Each layer from the increasing dense indices of its voxels (make_solid_index checks
  // them): no mask of the grid's size is made, the lists are small.
  std::vector<int64_t> cut_ids;
  for (int32_t id = 0; id < index.size(); ++id)
    if (segmentation.cut_mask[size_t(id)] != 0) cut_ids.push_back(index.dense[size_t(id)]);
  SolidIndex ground, artefacts, cut;
  tbb::parallel_invoke([&] { ground = make_solid_index(grid, dense_ids(colors.ground_observed)); },
                       [&] { artefacts = make_solid_index(grid, dense_ids(colors.filled_observed_free)); },
                       [&] { cut = make_solid_index(grid, std::move(cut_ids)); });
  struct Layer {
    const char* title;
    const SolidIndex* voxels;
    std::array<uint8_t, 3> rgb;
    RenderView view;
    const char* what;
  };
  const Layer layers[] = {
      {"ground removed", &ground, {150, 100, 50}, turned(side_view(), options.yaw), "observed surface at or below the ground cut"},
      {"interior artefacts removed", &artefacts, {200, 0, 200}, turned(front_view(), options.yaw),
       "seen as free space by some frame, yet unreachable from outside: now solid"},
      {"cuts", &cut, {230, 20, 20}, turned(front_view(), options.yaw), "solid voxels on either side of a cut (bones 3+ apart)"}};
  s.figures.resize(std::size(layers));
  auto draw = [&](size_t k, const MeshRender& base, const RenderOptions& o) {
    const Layer& l = layers[k];
    const cv::Mat image = xray(base, *l.voxels, world_to_model, l.rgb, l.view, o);
    s.figures[k] = {l.title, std::to_string(l.voxels->size()) + " voxels: " + l.what, encode_png(image)};
  };
  // The floor reaches beyond the toy: its picture fits both. The other two layers share
  // one render of the mesh (front view, fitted to the mesh).
  auto ground_layer = [&] {
    RenderOptions o = render;
    for (int32_t id = 0; id < ground.size(); ++id) o.fit_box->extend(world_to_model * ground.center_world(id));
    draw(0, render_mesh(mesh.positions, mesh.triangles, grey, mesh.normals, layers[0].view, o), o);
  };
  auto front_layers = [&] {
    const MeshRender base = render_mesh(mesh.positions, mesh.triangles, grey, mesh.normals, layers[1].view, render);
    tbb::parallel_for(size_t(1), std::size(layers), [&](size_t k) { draw(k, base, render); });
  };
  tbb::parallel_invoke(ground_layer, front_layers);
  return s;
}

}  // namespace skelseg
