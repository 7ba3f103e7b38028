// The software rasteriser against geometry known in advance: a box's silhouette in an
// orthographic front view, z-buffer order, view conventions, PNG round trip, the point
// overlay and the bone palette.
#include <gtest/gtest.h>


#include "skelseg/render/bone_palette.h"
#include "skelseg/render/draw_labelled_points.h"
#include "skelseg/core/error.h"
#include "skelseg/io/decode_png.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_mesh.h"
#include "skelseg/render/voxel_boundary_mesh.h"

#include <cmath>
#include <map>

namespace {

using namespace skelseg;

struct Tris {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<std::array<uint8_t, 3>> colors;
};

// An axis-aligned box, 12 CCW triangles seen from outside, one colour.
void add_box(Tris& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, std::array<uint8_t, 3> rgb) {
  const int base = int(m.positions.size());
  for (int c = 0; c < 8; ++c) {
    m.positions.emplace_back(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
    m.colors.push_back(rgb);
  }
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.triangles.push_back({base + q[0], base + q[1], base + q[2]});
    m.triangles.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

// A quad in the plane z = const, facing +Z.
void add_quad(Tris& m, float x0, float y0, float x1, float y1, float z, std::array<uint8_t, 3> rgb) {
  const int base = int(m.positions.size());
  m.positions.insert(m.positions.end(), {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
  for (int i = 0; i < 4; ++i) m.colors.push_back(rgb);
  m.triangles.push_back({base, base + 1, base + 2});
  m.triangles.push_back({base, base + 2, base + 3});
}

TEST(RenderMesh, BoxSilhouetteInTheFrontView) {
  Tris box;
  add_box(box, {-0.1f, 0.0f, -0.02f}, {0.1f, 0.06f, 0.02f}, {200, 100, 50});
  RenderOptions o;
  o.width = 200;
  o.height = 120;
  o.margin = 10;
  const MeshRender r = render_mesh(box.positions, box.triangles, box.colors, {}, front_view(), o);
  ASSERT_EQ(r.image.type(), CV_8UC3);
  // Scale = min(180 / 0.2, 100 / 0.06) = 900 px/m: x in [10, 190], y in [33, 87] (pixel edges).
  EXPECT_NEAR(r.projection.scale, 900.0, 1e-3);  // float vertices
  int covered = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const bool inside = x >= 10 && x < 190 && y >= 33 && y < 87;
      const bool drawn = std::isfinite(r.depth.at<float>(y, x));
      EXPECT_EQ(drawn, inside) << "pixel " << x << "," << y;
      covered += drawn;
      const cv::Vec3b px = r.image.at<cv::Vec3b>(y, x);
      if (!inside) {
        EXPECT_EQ(px, cv::Vec3b(255, 255, 255));
      } else {  // the front face (z = +0.02, depth -0.02 along -Z) is the visible one
        EXPECT_NEAR(r.depth.at<float>(y, x), -0.02f, 1e-6);
      }
    }
  EXPECT_EQ(covered, 180 * 54);
  // Lambert: the front face is lit (shade between ambient and 1), hue kept, BGR order.
  const cv::Vec3b c = r.image.at<cv::Vec3b>(60, 100);
  EXPECT_GT(c[2], c[1]);
  EXPECT_GT(c[1], c[0]);
  EXPECT_LE(c[2], 200);
  EXPECT_GT(c[2], 0.3 * 200);
}

TEST(RenderMesh, NearerTriangleHidesTheFartherInAnyOrder) {
  for (bool near_first : {true, false}) {
    Tris m;
    if (near_first) add_quad(m, -0.5f, -0.5f, 0.2f, 0.5f, 0.1f, {255, 0, 0});
    add_quad(m, -0.2f, -0.5f, 0.5f, 0.5f, -0.1f, {0, 0, 255});
    if (!near_first) add_quad(m, -0.5f, -0.5f, 0.2f, 0.5f, 0.1f, {255, 0, 0});
    RenderOptions o;
    o.width = o.height = 100;
    o.margin = 0;
    o.ambient = 1.0;  // unshaded: exact colours
    const MeshRender r = render_mesh(m.positions, m.triangles, m.colors, {}, front_view(), o);
    // x in [-0.5, 0.5] maps to pixels [0, 100]; the overlap is x in [-0.2, 0.2] = px [30, 70].
    EXPECT_EQ(r.image.at<cv::Vec3b>(50, 50), cv::Vec3b(0, 0, 255)) << "overlap shows the near red quad";
    EXPECT_EQ(r.image.at<cv::Vec3b>(50, 20), cv::Vec3b(0, 0, 255));
    EXPECT_EQ(r.image.at<cv::Vec3b>(50, 85), cv::Vec3b(255, 0, 0)) << "only the far blue quad";
    EXPECT_NEAR(r.depth.at<float>(50, 50), -0.1f, 1e-6);
    // Seen from behind (looking along +Z), the blue quad is the nearer one.
    const MeshRender back = render_mesh(m.positions, m.triangles, m.colors, {},
                                        RenderView{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()}, o);
    EXPECT_EQ(back.image.at<cv::Vec3b>(50, 50), cv::Vec3b(255, 0, 0));
  }
}

// Back-face culling: a face turned away from the camera is not drawn; a closed outward
// surface (an L of voxels: concave, so faces hide faces) looks the same with it, from the
// standard views and an oblique one.
TEST(RenderMesh, CullingDropsFacesTurnedAwayAndKeepsAClosedMeshsPicture) {
  Tris quad;
  add_quad(quad, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f, {255, 0, 0});  // faces +Z
  RenderOptions o;
  o.width = o.height = 64;
  o.cull_back_faces = true;
  const RenderView from_behind{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()};
  EXPECT_TRUE(std::isfinite(render_mesh(quad.positions, quad.triangles, quad.colors, {}, front_view(), o)
                                .depth.at<float>(32, 32)));
  EXPECT_FALSE(std::isfinite(render_mesh(quad.positions, quad.triangles, quad.colors, {}, from_behind, o)
                                 .depth.at<float>(32, 32)))
      << "seen from behind, the quad is culled";

  VolumeGrid g;
  g.dims = Eigen::Vector3i(6, 6, 6);
  g.voxel_size = 0.01;
  std::vector<uint8_t> mask(g.count(), 0);
  for (int k = 1; k < 5; ++k)
    for (int j = 1; j < 5; ++j)
      for (int i = 1; i < 5; ++i)
        if (i < 3 || j < 3) mask[g.index(i, j, k)] = 1;
  const Mesh m = voxel_boundary_mesh(make_solid_index(g, mask), Eigen::Isometry3d::Identity());
  const std::vector<std::array<uint8_t, 3>> colors(m.positions.size(), {90, 160, 220});
  const RenderView oblique{Eigen::Vector3d(-0.6, -0.5, -1.0), Eigen::Vector3d::UnitY()};
  for (const RenderView& view : {front_view(), side_view(), top_view(), oblique}) {
    RenderOptions both;
    both.width = both.height = 200;
    const MeshRender all = render_mesh(m.positions, m.triangles, colors, {}, view, both);
    both.cull_back_faces = true;
    const MeshRender culled = render_mesh(m.positions, m.triangles, colors, {}, view, both);
    cv::Mat differs;
    cv::compare(all.depth, culled.depth, differs, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(differs), 0) << "view " << view.direction.transpose();
    EXPECT_EQ(cv::norm(all.image, culled.image, cv::NORM_INF), 0.0) << "view " << view.direction.transpose();
  }
}

TEST(RenderMesh, ViewConventionsAndSharedFit) {
  const Eigen::Vector3d left(1, 0, 0), front(0, 0, 1), up(0, 1, 0);
  Tris m;
  add_box(m, {-1, -1, -1}, {1, 1, 1}, {128, 128, 128});
  RenderOptions o;
  const auto f = render_mesh(m.positions, m.triangles, m.colors, {}, front_view(), o).projection;
  EXPECT_GT(f.to_pixel(left).x(), f.to_pixel(-left).x());  // the toy's left on the image right
  EXPECT_LT(f.to_pixel(up).y(), f.to_pixel(-up).y());      // up is up
  const auto s = render_mesh(m.positions, m.triangles, m.colors, {}, side_view(), o).projection;
  EXPECT_GT(s.to_pixel(-front).x(), s.to_pixel(front).x());  // from the left side, the front is on the image left
  const auto t = render_mesh(m.positions, m.triangles, m.colors, {}, top_view(), o).projection;
  EXPECT_GT(t.to_pixel(front).y(), t.to_pixel(-front).y());  // front towards the bottom
  EXPECT_GT(t.to_pixel(left).x(), t.to_pixel(-left).x());
  // A fit box fixes the placement whatever the mesh: half the box fills half the room.
  o.fit_box = Eigen::AlignedBox3d(Eigen::Vector3d(-2, -2, -2), Eigen::Vector3d(2, 2, 2));
  const auto boxed = render_mesh(m.positions, m.triangles, m.colors, {}, front_view(), o).projection;
  EXPECT_NEAR(boxed.scale, (o.width - 2.0 * o.margin) / 4.0, 1e-9);
}

TEST(RenderMesh, SmoothNormalsShadeAndBadInputThrows) {
  Tris m;
  add_quad(m, -1, -1, 1, 1, 0, {255, 255, 255});
  RenderOptions o;
  o.ambient = 0.0;
  const std::vector<Eigen::Vector3f> facing(4, Eigen::Vector3f(0, 0, 1));
  const std::vector<Eigen::Vector3f> grazing(4, Eigen::Vector3f(0, -1, 0));  // faces away from the light
  const auto lit = render_mesh(m.positions, m.triangles, m.colors, facing, front_view(), o);
  const auto dark = render_mesh(m.positions, m.triangles, m.colors, grazing, front_view(), o);
  EXPECT_GT(lit.image.at<cv::Vec3b>(240, 240)[0], 150);
  EXPECT_EQ(dark.image.at<cv::Vec3b>(240, 240)[0], 0);
  m.triangles.push_back({0, 1, 9});
  EXPECT_THROW(render_mesh(m.positions, m.triangles, m.colors, {}, front_view(), o), std::invalid_argument);
  m.triangles.back() = {0, -1, 1};
  EXPECT_THROW(render_mesh(m.positions, m.triangles, m.colors, {}, front_view(), o), std::invalid_argument);
  m.triangles.pop_back();
  EXPECT_THROW(render_mesh(m.positions, m.triangles, m.colors, {},
                           RenderView{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY()}, o),
               std::invalid_argument);
}

TEST(RenderMesh, NanAndFarOffScreenVerticesAreSkipped) {
  // A posed rig can throw a vertex far away (or to NaN). A triangle with a NaN corner is not
  // drawn; one reaching 1e30 m is drawn where it covers pixel centres; no pixel range may
  // overflow an int on the way (UBSan's float-cast-overflow in the sanitizer build: the old
  // ranges failed here). The NaN comes first in its triangle, so min/max see it.
  Tris m;
  add_quad(m, -0.5f, -0.5f, 0.5f, 0.5f, 0, {255, 255, 255});
  const int far = int(m.positions.size());
  m.positions.push_back({1e30f, -1e30f, 0});  // below and right of the quad
  m.positions.push_back({std::nanf(""), 0, 0});
  m.colors.push_back({255, 0, 0});
  m.colors.push_back({0, 0, 255});
  m.triangles.push_back({0, 1, far});
  m.triangles.push_back({far + 1, 3, 0});
  RenderOptions o;
  o.fit_box = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  const MeshRender r = render_mesh(m.positions, m.triangles, m.colors, {}, front_view(), o);
  EXPECT_TRUE(std::isfinite(r.depth.at<float>(240, 240))) << "the quad is drawn";
  // Left of the quad, where only the NaN triangle (corners 3 and 0 on the quad's left edge)
  // could reach: background.
  EXPECT_FALSE(std::isfinite(r.depth.at<float>(240, 60)));
  int blue = 0;
  for (int y = 0; y < r.image.rows; ++y)
    for (int x = 0; x < r.image.cols; ++x) {
      const cv::Vec3b p = r.image.at<cv::Vec3b>(y, x);
      blue += p[0] > 200 && p[1] < 50 && p[2] < 50;
    }
  EXPECT_EQ(blue, 0) << "no pixel takes the NaN vertex's colour";
}

TEST(RenderMesh, PngBytesDecodeBack) {
  Tris box;
  add_box(box, {-0.1f, 0.0f, -0.05f}, {0.1f, 0.2f, 0.05f}, {30, 160, 90});
  const MeshRender r = render_mesh(box.positions, box.triangles, box.colors, {}, side_view());
  const std::string png = encode_png(r.image);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const cv::Mat back = decode_png(png, "render.png", "");
  ASSERT_EQ(back.type(), CV_8UC3);
  ASSERT_EQ(back.rows, r.image.rows);
  ASSERT_EQ(back.cols, r.image.cols);
  EXPECT_EQ(cv::norm(back, r.image, cv::NORM_INF), 0.0);
  EXPECT_THROW(encode_png(cv::Mat()), InternalError);
}

TEST(VoxelBoundaryMesh, ClosedOutwardBoxOfVoxels) {
  // Voxels (1..2, 1..3, 2..5) of a 5 x 6 x 8 grid, 1 cm: a 2 x 3 x 4 cm box.
  VolumeGrid g;
  g.dims = Eigen::Vector3i(5, 6, 8);
  g.voxel_size = 0.01;
  g.grid_to_world = Eigen::Translation3d(0.5, 0, 0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  std::vector<uint8_t> mask(g.count(), 0);
  for (int k = 2; k < 6; ++k)
    for (int j = 1; j < 4; ++j)
      for (int i = 1; i < 3; ++i) mask[g.index(i, j, k)] = 1;
  const SolidIndex index = make_solid_index(g, mask);
  std::vector<int32_t> label(index.size());
  for (int32_t s = 0; s < index.size(); ++s) label[s] = index.voxel(s).z();
  const Eigen::Isometry3d world_to_model = g.grid_to_world.inverse();  // back to grid-local
  const Mesh m = voxel_boundary_mesh(index, world_to_model, &label);
  const int faces = 2 * (2 * 3 + 3 * 4 + 2 * 4);
  EXPECT_EQ(m.triangles.size(), size_t(4 * faces));
  EXPECT_EQ(m.vertex_count(), size_t(3 * 4 * 5 - 1 * 2 * 3 + faces));  // surface lattice + centres
  // Closed and consistently wound: every directed edge once, its reverse once.
  std::map<std::pair<int, int>, int> edges;
  double volume = 0;
  for (const auto& t : m.triangles) {
    for (int e = 0; e < 3; ++e) ++edges[{t[e], t[(e + 1) % 3]}];
    const Eigen::Vector3d a = m.positions[t[0]].cast<double>(), b = m.positions[t[1]].cast<double>(),
                          c = m.positions[t[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  for (const auto& [e, count] : edges) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(edges.count({e.second, e.first}), 1u);
  }
  EXPECT_NEAR(volume, 24e-6, 1e-10);  // positive: outward (CCW from outside)
  Eigen::AlignedBox3d box;
  for (const auto& p : m.positions) box.extend(p.cast<double>());
  EXPECT_LT((box.min() - Eigen::Vector3d(0.01, 0.01, 0.02)).norm(), 1e-6);
  EXPECT_LT((box.max() - Eigen::Vector3d(0.03, 0.04, 0.06)).norm(), 1e-6);
  // Each vertex takes the label of a voxel that touches it.
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Eigen::Vector3i vox = index.voxel(m.solid_voxel[v]);
    const Eigen::Vector3d centre = g.voxel_center_local(vox.x(), vox.y(), vox.z());
    EXPECT_LE((m.positions[v].cast<double>() - centre).cwiseAbs().maxCoeff(), 0.005 + 1e-6);
    EXPECT_EQ(m.bone[v], vox.z());
  }
}

TEST(DrawLabelledPoints, DiscAndLabel) {
  cv::Mat image(80, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  LabelledPoint p;
  p.pixel = Eigen::Vector2d(30.5, 40.5);  // the centre of pixel (30, 40)
  p.color = {0, 200, 0};
  p.radius = 5;
  p.label = "l_elbow 0.8px";
  LabelledPoint outside;
  outside.pixel = Eigen::Vector2d(-50, 500);
  outside.label = "never";
  LabelledPoint bad;
  bad.pixel = Eigen::Vector2d(std::nan(""), 3);
  draw_labelled_points(image, {p, outside, bad});
  EXPECT_EQ(image.at<cv::Vec3b>(40, 30), cv::Vec3b(0, 200, 0));
  EXPECT_EQ(image.at<cv::Vec3b>(40, 22), cv::Vec3b(255, 255, 255));  // beyond the disc, left
  int dark_right = 0;  // label text to the right of the disc
  for (int y = 30; y < 50; ++y)
    for (int x = 40; x < 200; ++x) dark_right += image.at<cv::Vec3b>(y, x)[0] < 100;
  EXPECT_GT(dark_right, 20);
  // Near the right edge the label goes to the left of its point.
  cv::Mat edge(80, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  p.pixel = Eigen::Vector2d(190.5, 40.5);
  draw_labelled_points(edge, {p});
  int dark_edge_left = 0;
  for (int y = 30; y < 50; ++y)
    for (int x = 0; x < 180; ++x) dark_edge_left += edge.at<cv::Vec3b>(y, x)[0] < 100;
  EXPECT_GT(dark_edge_left, 20);
  int dark_left = 0;
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 20; ++x) dark_left += image.at<cv::Vec3b>(y, x)[0] < 250;
  EXPECT_EQ(dark_left, 0);
}

TEST(BonePalette, DistinctAndStable) {
  std::vector<std::array<uint8_t, 3>> colors;
  for (int b = 0; b < 19; ++b) colors.push_back(bone_palette(b));
  for (int b = 0; b < 19; ++b) {
    EXPECT_EQ(bone_palette(b), colors[b]);
    for (int c = 0; c < b; ++c) {
      const int d = std::abs(colors[b][0] - colors[c][0]) + std::abs(colors[b][1] - colors[c][1]) +
                    std::abs(colors[b][2] - colors[c][2]);
      EXPECT_GT(d, 30) << "bones " << c << " and " << b;
    }
  }
  EXPECT_EQ(bone_palette(-1), (std::array<uint8_t, 3>{128, 128, 128}));
  Mesh mesh;
  mesh.bone = {2, -1, 2};
  const auto per_vertex = bone_colors(mesh);
  ASSERT_EQ(per_vertex.size(), 3u);
  EXPECT_EQ(per_vertex[0], bone_palette(2));
  EXPECT_EQ(per_vertex[1], bone_palette(-1));
}

}  // namespace
