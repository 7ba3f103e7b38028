// lift_click on small synthetic depth images of known planes (no files), registered
// and unregistered cameras, holes filled from a neighbour, and the no-depth error.
// ground_plane_from_annotations end to end on depth PNGs of a tilted ground.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "skelseg/cleanup/ground_plane_from_annotations.h"
#include "skelseg/cleanup/lift_click.h"
#include "skelseg/io/write_png_file.h"
#include "skelseg/core/error.h"
#include "support/testing.h"

namespace {

using namespace skelseg;

Intrinsics small_camera(int w = 64, int h = 48, double f = 60) {
  Intrinsics k;
  k.width = w, k.height = h, k.fx = f, k.fy = f, k.cx = (w - 1) / 2.0, k.cy = (h - 1) / 2.0;
  return k;
}

Scan registered_scan(const Eigen::Isometry3d& pose) {
  Scan s;
  s.depth_intrinsics = s.color_intrinsics = small_camera();
  s.frames.resize(1);
  s.frames[0].camera_to_world = pose;
  return s;
}

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.3, -0.2, 0.5);
  return pose;
}

// Depth (camera z) of the plane n.x + d = 0 (camera frame) seen through each pixel.
cv::Mat render_plane(const Intrinsics& k, const Eigen::Vector3d& n, double d, double scale) {
  cv::Mat depth(k.height, k.width, CV_16UC1, cv::Scalar(0));
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray = k.unproject(Eigen::Vector2d(u, v), 1.0);
      const double z = -d / n.dot(ray);
      if (z > 0) depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z * scale));
    }
  return depth;
}

Click click_at(double u, double v, int frame = 0) {
  Click c;
  c.frame = frame;
  c.pixel = {u, v};
  c.source = "ann.json:/ground/clicks/1";
  return c;
}

TEST(LiftClick, FrontoParallelPlaneAtKnownDepth) {
  const Scan scan = registered_scan(some_pose());
  const cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(750));  // 0.75 m
  const Click c = click_at(10.3, 40.2);
  const Eigen::Vector3d truth_cam((10.3 - 31.5) / 60 * 0.75, (40.2 - 23.5) / 60 * 0.75, 0.75);
  const Eigen::Vector3d p = lift_click(scan, c, depth);
  EXPECT_NEAR((p - some_pose() * truth_cam).norm(), 0, 1e-12);
}

TEST(LiftClick, HoleIsFilledFromTheNearestNeighbourWithinFourPixels) {
  const Scan scan = registered_scan(Eigen::Isometry3d::Identity());
  cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(800));
  // A square hole of half-width 3 around (20, 20), and a nearer surface 3 px right of it at
  // 0.6 m that is farther (in pixels) than the 0.8 m rim on the left.
  depth(cv::Rect(17, 17, 7, 7)).setTo(0);  // |dx|, |dy| <= 3
  depth.at<std::uint16_t>(20, 24) = 600;
  const Eigen::Vector3d p = lift_click(scan, click_at(19.6, 20.0), depth);
  EXPECT_NEAR(p.z(), 0.8, 1e-12);
  EXPECT_NEAR(p.x(), (19.6 - 31.5) / 60 * 0.8, 1e-12);  // on the clicked ray
  // A click right of the hole's centre reaches the 0.6 m pixel first.
  EXPECT_NEAR(lift_click(scan, click_at(21.4, 20.0), depth).z(), 0.6, 1e-12);
}

TEST(LiftClick, NoDepthWithinTheRadiusNamesTheClick) {
  const Scan scan = registered_scan(Eigen::Isometry3d::Identity());
  cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(800));
  depth(cv::Rect(24, 19, 13, 13)).setTo(0);  // |dx|, |dy| <= 6
  try {
    lift_click(scan, click_at(30, 25), depth);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "ann.json");
    EXPECT_EQ(e.field(), "/ground/clicks/1");
    EXPECT_NE(e.message().find("no depth within 4 px"), std::string::npos) << e.what();
  }
  LiftOptions wide;
  wide.search_radius_px = 8;
  EXPECT_NEAR(lift_click(scan, click_at(30, 25), depth, wide).z(), 0.8, 1e-12);
}

TEST(LiftClick, UnregisteredColourCameraFindsTheSurfaceSeenByTheClick) {
  // Depth camera at the world origin; colour camera 5 cm to its right, rotated
  // slightly, with its own intrinsics. Scene: a tilted plane.
  Scan scan;
  scan.depth_scale = 10000;  // 0.1 mm steps keep quantisation small
  scan.depth_intrinsics = small_camera(80, 60, 70);
  scan.color_intrinsics = small_camera(64, 48, 55);
  scan.depth_to_color = Eigen::Isometry3d::Identity();
  scan.depth_to_color.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  scan.depth_to_color.translation() = Eigen::Vector3d(-0.05, 0.002, 0.0);
  scan.frames.resize(1);
  scan.frames[0].camera_to_world = some_pose();
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, -1).normalized();
  const double d = 0.7 * 1.0 / std::sqrt(1.05);  // plane n.x + d = 0 in the depth camera
  const cv::Mat depth = render_plane(scan.depth_intrinsics, n, d, scan.depth_scale);
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(32, 24), Eigen::Vector2d(10.5, 7.2),
                                   Eigen::Vector2d(50.1, 40.9)}) {
    // Truth: intersect the colour ray with the plane, in depth-camera coordinates.
    const Eigen::Isometry3d color_to_depth = scan.depth_to_color.inverse();
    const Eigen::Vector3d o = color_to_depth.translation();
    const Eigen::Vector3d dir = color_to_depth.linear() * scan.color_intrinsics.unproject(px, 1.0);
    const Eigen::Vector3d hit = o - (n.dot(o) + d) / n.dot(dir) * dir;
    const Eigen::Vector3d truth = some_pose() * hit;
    const Eigen::Vector3d p = lift_click(scan, click_at(px.x(), px.y()), depth);
    // The chosen depth pixel is within a pixel of the ray: error of the order of a
    // pixel's footprint times the plane's slope (a few mm at 0.7 m).
    EXPECT_LT((p - truth).norm(), 0.004) << px.transpose();
  }
}

TEST(GroundPlaneFromAnnotations, ClicksOnDepthImagesOfATiltedGround) {
  skelseg::testing::ScratchDir dir("ground_clicks");
  Scan scan;
  scan.depth_intrinsics = scan.color_intrinsics = small_camera(160, 120, 150);
  // World: ground z = 0.01 tilted; two cameras looking down at it from above.
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, 0.05, 1).normalized();
  const double offset = -0.01;
  std::vector<Eigen::Isometry3d> poses;
  for (double yaw : {0.0, 2.0}) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d centre = Eigen::Vector3d(0.4 * std::cos(yaw), 0.4 * std::sin(yaw), 0.45);
    const Eigen::Vector3d z = (-centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    pose.linear().col(0) = x, pose.linear().col(1) = z.cross(x), pose.linear().col(2) = z;
    pose.translation() = centre;
    poses.push_back(pose);
  }
  for (size_t f = 0; f < poses.size(); ++f) {
    const Eigen::Isometry3d w2c = poses[f].inverse();
    const Eigen::Vector3d n_cam = w2c.linear() * up;
    const double d_cam = offset - n_cam.dot(w2c.translation());
    const std::string name = "depth" + std::to_string(f) + ".png";
    skelseg::write_png_file(dir / name, render_plane(scan.depth_intrinsics, n_cam, d_cam, 1000));
    ScanFrame frame;
    frame.depth = dir / name;
    frame.camera_to_world = poses[f];
    scan.frames.push_back(frame);
  }
  Annotations a;
  a.file = "ann.json";
  int k = 0;
  for (auto [f, u, v] : {std::tuple{0, 20.0, 100.0}, {0, 140.0, 95.0}, {0, 80.0, 20.0}, {1, 30.0, 30.0},
                         {1, 120.0, 110.0}}) {
    Click c = click_at(u, v, f);
    c.source = "ann.json:/ground/clicks/" + std::to_string(k++);
    a.ground.clicks.push_back(c);
  }
  const GroundPlane plane = ground_plane_from_annotations(a, scan);
  EXPECT_GT(plane.normal.dot(up), std::cos(1.0 * M_PI / 180));
  EXPECT_NEAR(plane.offset, offset, 0.001);
  EXPECT_EQ(plane.inliers.size(), 5u);

  // Points and plane forms.
  Annotations b;
  b.file = "ann.json";
  b.ground.plane = Eigen::Vector4d(-up.x(), -up.y(), -up.z(), -offset);
  const GroundPlane given = ground_plane_from_annotations(b, scan);
  EXPECT_NEAR((given.normal - up).norm(), 0, 1e-12);
  b.ground.plane.reset();
  try {
    b.ground.points = {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}};
    ground_plane_from_annotations(b, scan);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "/ground/points");
  }
}

}  // namespace
