// The report's "Removed and cut voxels" section (report/render_removed_voxels.h) on a
// hand-made scene: a 12^3-voxel block as the mesh, a floor layer under it (ground), a small
// cluster on its right-hand side of the front view (interior artefacts) and a column on
// its left-hand side whose pairs are cut. Checked: each figure's caption counts its layer's
// voxels; a layer changes the picture only where its voxels are drawn, in its own colour,
// on the side of the image where its voxels are; empty layers leave the plain mesh render
// with a count of 0; grids that differ are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <string>

#include "skelseg/core/error.h"
#include "skelseg/io/decode_png.h"
#include "skelseg/render/voxel_boundary_mesh.h"
#include "skelseg/report/render_removed_voxels.h"

namespace {

using namespace skelseg;

constexpr int kSide = 24;       // grid voxels a side
constexpr double kVoxel = 0.01;  // m
constexpr int kLo = 6, kHi = 18;  // the block: voxels [kLo, kHi) on every axis

struct Scene {
  VolumeGrid grid;
  Mesh mesh;
  CleanVolume clean;
  SolidIndex index;
  SurfaceColors colors;
  Segmentation segmentation;
  int64_t cut_voxels = 0;
};

Scene make_scene(bool with_layers) {
  Scene s;
  s.grid.dims = Eigen::Vector3i(kSide, kSide, kSide);
  s.grid.voxel_size = kVoxel;
  s.grid.grid_to_world = Eigen::Translation3d(-0.5 * kSide * kVoxel, 0.0, -0.5 * kSide * kVoxel);
  auto inside = [](int i, int j, int k) { return i >= kLo && i < kHi && j >= kLo && j < kHi && k >= kLo && k < kHi; };
  std::vector<uint8_t> solid(s.grid.count(), 0);
  for (int k = 0; k < kSide; ++k)
    for (int j = 0; j < kSide; ++j)
      for (int i = 0; i < kSide; ++i) solid[s.grid.index(i, j, k)] = inside(i, j, k);
  s.index = make_solid_index(s.grid, solid);
  s.mesh = voxel_boundary_mesh(s.index, Eigen::Isometry3d::Identity());
  s.clean.grid = s.grid;
  s.colors.grid = s.grid;
  s.segmentation.bone.assign(size_t(s.index.size()), 0);
  s.segmentation.cut_mask.assign(size_t(s.index.size()), 0);
  if (!with_layers) return s;
  // Ground: the block's bottom layer, inside the mesh's box (so the side view's fit, which
  // takes in the floor, stays the same as without it).
  for (int k = kLo; k < kHi; ++k)
    for (int i = kLo; i < kHi; ++i) s.colors.ground_observed.push_back(int32_t(s.grid.index(i, kLo, k)));
  std::sort(s.colors.ground_observed.begin(), s.colors.ground_observed.end());
  // Artefacts: 2 x 2 x 2 voxels at small x (model -x: the image's left in the front view).
  for (int k = 10; k < 12; ++k)
    for (int j = 10; j < 12; ++j)
      for (int i = 7; i < 9; ++i) s.colors.filled_observed_free.push_back(int32_t(s.grid.index(i, j, k)));
  // Cuts: a column at large x (the image's right), its pairs towards +x cut.
  for (int32_t id = 0; id < s.index.size(); ++id) {
    const Eigen::Vector3i v = s.index.voxel(id);
    if (v.x() == 15 && v.y() >= 8 && v.y() < 16 && v.z() == 12) {
      s.segmentation.cut_mask[size_t(id)] = 1 << 1;
      ++s.cut_voxels;
    }
  }
  return s;
}

ReportSection render(const Scene& s) {
  ReportFigureOptions o;
  o.image_size = 160;
  return render_removed_voxels(s.mesh, s.clean, s.colors, s.index, s.segmentation, Eigen::Isometry3d::Identity(), o);
}

// The count at the head of a caption ("N voxels: ...").
long long caption_count(const std::string& caption) {
  const size_t at = caption.find(" voxels: ");
  EXPECT_NE(at, std::string::npos) << caption;
  return at == std::string::npos ? -1 : std::stoll(caption.substr(0, at));
}

// The pixels where `layer` differs from `base`: how many, the mean column, and how many of
// them are in the expected hue (BGR images).
struct Changed {
  int64_t pixels = 0, in_hue = 0;
  double mean_x = 0;
};
template <class Hue>
Changed changed_pixels(const cv::Mat& base, const cv::Mat& layer, Hue hue) {
  Changed c;
  for (int y = 0; y < base.rows; ++y)
    for (int x = 0; x < base.cols; ++x) {
      const cv::Vec3b a = base.at<cv::Vec3b>(y, x), b = layer.at<cv::Vec3b>(y, x);
      if (a == b) continue;
      ++c.pixels;
      c.mean_x += x;
      c.in_hue += hue(int(b[2]), int(b[1]), int(b[0]));
    }
  if (c.pixels > 0) c.mean_x /= double(c.pixels);
  return c;
}

TEST(RenderRemovedVoxels, EachLayerIsCountedAndDrawnInItsColourWhereItsVoxelsAre) {
  const Scene plain = make_scene(false), layered = make_scene(true);
  const ReportSection without = render(plain), with = render(layered);
  ASSERT_EQ(with.figures.size(), 3u);
  ASSERT_EQ(without.figures.size(), 3u);
  EXPECT_EQ(caption_count(with.figures[0].caption), int64_t(layered.colors.ground_observed.size()));
  EXPECT_EQ(caption_count(with.figures[1].caption), int64_t(layered.colors.filled_observed_free.size()));
  EXPECT_EQ(caption_count(with.figures[2].caption), layered.cut_voxels);
  EXPECT_EQ(layered.cut_voxels, 8);
  for (const auto& f : without.figures) EXPECT_EQ(caption_count(f.caption), 0) << f.title;

  const int size = 160;
  struct Expect {
    bool (*hue)(int r, int g, int b);
    int side;  // -1 left half of the image, +1 right half, 0 either
  };
  const Expect expect[3] = {
      {[](int r, int g, int b) { return r > b + 20 && g > b; }, 0},        // brown ground
      {[](int r, int g, int b) { return r > g + 30 && b > g + 30; }, -1},  // purple artefacts
      {[](int r, int g, int b) { return r > g + 40 && r > b + 40; }, +1}}; // red cuts
  for (size_t k = 0; k < 3; ++k) {
    const cv::Mat base = decode_png(without.figures[k].png, "without.png", without.figures[k].title);
    const cv::Mat layer = decode_png(with.figures[k].png, "with.png", with.figures[k].title);
    ASSERT_EQ(base.size(), cv::Size(size, size));
    ASSERT_EQ(layer.size(), cv::Size(size, size));
    const Changed c = changed_pixels(base, layer, expect[k].hue);
    SCOPED_TRACE(with.figures[k].title);
    EXPECT_GT(c.pixels, 20);
    EXPECT_GE(c.in_hue, c.pixels * 9 / 10) << c.in_hue << " of " << c.pixels;
    if (expect[k].side < 0) {
      EXPECT_LT(c.mean_x, size / 2.0);
    }
    if (expect[k].side > 0) {
      EXPECT_GT(c.mean_x, size / 2.0);
    }
  }
}

TEST(RenderRemovedVoxels, RefusesVolumesOnDifferentGrids) {
  Scene s = make_scene(true);
  s.colors.grid.voxel_size *= 2;
  EXPECT_THROW(render(s), InternalError);
}

}  // namespace
