// choose_triangle_frames against known geometry: a flat grid seen by three cameras, with
// an occluder that is not part of the mesh (only the depth maps show it). No triangle is
// painted from a camera whose view of it the occluder blocks; the triangles every camera
// sees take the camera that faces them; the labels form few charts.
#include "skelseg/texture/choose_triangle_frames.h"

#include <gtest/gtest.h>

#include <set>

#include "skelseg/render/render_camera_view.h"

namespace skelseg {
namespace {

// A grid in the plane z = 0 of [-0.1, 0.1]^2 (m), facing +Z, `cells` per side.
Mesh grid(int cells, float z = 0, float half = 0.1f) {
  Mesh m;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      m.positions.emplace_back(-half + 2 * half * i / cells, -half + 2 * half * j / cells, z);
      m.normals.emplace_back(0, 0, 1);
      m.colors.push_back({128, 128, 128});
    }
  auto at = [&](int i, int j) { return j * (cells + 1) + i; };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  const size_t n = m.positions.size();
  m.bone.assign(n, 0);
  m.solid_voxel.assign(n, -1);
  m.part.assign(n, 0);
  return m;
}

Intrinsics camera() {
  Intrinsics k;
  k.width = 160;
  k.height = 120;
  k.fx = k.fy = 150;
  k.cx = 79.5;
  k.cy = 59.5;
  return k;
}

// A camera at (x, 0, 0.5) looking along -Z (OpenCV axes: x right, y down).
Eigen::Isometry3d looking_down_z(double x) {
  Eigen::Isometry3d camera_to_mesh = Eigen::Isometry3d::Identity();
  camera_to_mesh.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  camera_to_mesh.translation() = Eigen::Vector3d(x, 0, 0.5);
  return camera_to_mesh.inverse();
}

// Whether the segment from the camera at (x, 0, 0.5) to p crosses the occluder square at
// z = 0.25, x in [-0.06, 0], y in [-0.05, 0.05].
bool blocked(double camera_x, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c(camera_x, 0, 0.5);
  const double t = (0.25 - c.z()) / (p.z() - c.z());
  const Eigen::Vector3d q = c + t * (p - c);
  return q.x() >= -0.06 && q.x() <= 0 && q.y() >= -0.05 && q.y() <= 0.05;
}

TEST(ChooseTriangleFrames, NothingIsPaintedFromAFrameWhoseDepthShowsAnOccluder) {
  const Mesh mesh = grid(20);
  // The scene the cameras saw: the grid and, in front of it, the occluder.
  Mesh scene = mesh;
  const Mesh occluder = grid(2, 0.25f, 0.05f);
  const int32_t base = int32_t(scene.positions.size());
  for (const Eigen::Vector3f& p : occluder.positions) scene.positions.emplace_back(p.x() - 0.03f, p.y(), p.z());
  for (auto t : occluder.triangles) scene.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  std::vector<TextureView> views;
  const double xs[] = {-0.2, 0.0, 0.2};
  for (double x : xs) {
    TextureView v;
    v.color_camera = v.depth_camera = camera();
    v.mesh_to_color = v.mesh_to_depth = looking_down_z(x);
    const CameraView seen = render_camera_view(scene.positions, scene.triangles, v.color_camera, v.mesh_to_color);
    v.depth = cv::Mat(seen.depth.size(), CV_16UC1, cv::Scalar(0));
    for (int y = 0; y < seen.depth.rows; ++y)
      for (int x2 = 0; x2 < seen.depth.cols; ++x2) {
        const float z = seen.depth.at<float>(y, x2);
        if (std::isfinite(z)) v.depth.at<uint16_t>(y, x2) = uint16_t(std::lround(z * 1000));
      }
    v.color = cv::Mat(seen.depth.size(), CV_8UC3, cv::Scalar(100, 100, 100));
    views.push_back(v);
  }
  const TriangleFrames frames = choose_triangle_frames(mesh, views);
  ASSERT_EQ(frames.frame.size(), mesh.triangles.size());
  size_t occluded_in_centre = 0, checked = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int32_t v : mesh.triangles[t]) centre += mesh.positions[size_t(v)].cast<double>() / 3;
    if (blocked(0.0, centre)) ++occluded_in_centre;
    const int32_t f = frames.frame[t];
    ASSERT_GE(f, 0) << "triangle " << t << " is seen by a camera but got none";
    // Away from the occluder's shadow edge (where a corner may be blocked and the centre
    // not), the chosen camera's view of the centre is clear.
    bool near_edge = false;
    for (int32_t v : mesh.triangles[t]) near_edge = near_edge || blocked(xs[f], mesh.positions[size_t(v)].cast<double>());
    if (near_edge) continue;
    ++checked;
    EXPECT_FALSE(blocked(xs[f], centre)) << "triangle " << t << " painted from camera " << f << " through the occluder";
  }
  EXPECT_GT(occluded_in_centre, 100u);  // the test means something: the centre camera lost a third
  EXPECT_GT(checked, 600u);
  std::set<int32_t> used(frames.frame.begin(), frames.frame.end());
  EXPECT_LE(used.size(), 2u) << "a few large charts, not one per best camera";
}

// Of two cameras facing the grid, the one at a third of the distance sees each triangle
// nine times larger: it paints all of it.
TEST(ChooseTriangleFrames, TheCloseCameraWinsOverTheFarOne) {
  const Mesh mesh = grid(10);
  std::vector<TextureView> views;
  for (double distance : {1.2, 0.4}) {
    TextureView v;
    v.color_camera = v.depth_camera = camera();
    Eigen::Isometry3d camera_to_mesh = Eigen::Isometry3d::Identity();
    camera_to_mesh.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
    camera_to_mesh.translation() = Eigen::Vector3d(0, 0, distance);
    v.mesh_to_color = v.mesh_to_depth = camera_to_mesh.inverse();
    v.depth = cv::Mat(120, 160, CV_16UC1, cv::Scalar(uint16_t(distance * 1000)));
    v.color = cv::Mat(120, 160, CV_8UC3, cv::Scalar(9, 9, 9));
    views.push_back(v);
  }
  const TriangleFrames frames = choose_triangle_frames(mesh, views);
  for (int32_t f : frames.frame) EXPECT_EQ(f, 1);
}

TEST(ChooseTriangleFrames, BackFacesAndFramesThatMissTheMeshPaintNothing) {
  const Mesh mesh = grid(4);
  TextureView behind;
  behind.color_camera = behind.depth_camera = camera();
  Eigen::Isometry3d camera_to_mesh = Eigen::Isometry3d::Identity();
  camera_to_mesh.translation() = Eigen::Vector3d(0, 0, -0.5);  // looks along +Z at the grid's back
  behind.mesh_to_color = behind.mesh_to_depth = camera_to_mesh.inverse();
  behind.depth = cv::Mat(120, 160, CV_16UC1, cv::Scalar(500));
  behind.color = cv::Mat(120, 160, CV_8UC3, cv::Scalar(1, 2, 3));
  const TriangleFrames frames = choose_triangle_frames(mesh, {behind});
  for (int32_t f : frames.frame) EXPECT_EQ(f, -1);
  EXPECT_EQ(frames.seen_triangles, 0u);
}

}  // namespace
}  // namespace skelseg
