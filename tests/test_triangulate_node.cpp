// triangulate_node and build_skeleton on a synthetic rig: a ring of colour cameras
// looking at the toy in a tilted world, known 3D points projected with 1-2 px noise.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "skelseg/core/error.h"
#include "skelseg/skeleton/build_skeleton.h"
#include "skelseg/skeleton/triangulate_node.h"

namespace {

using namespace skelseg;

// The rig: n colour cameras on a ring of radius 0.5 m, 0.3 m above the toy, looking
// at the world point `centre`; the whole rig rotated (the world's up is not an axis).
// The depth camera sits 2.5 cm beside the colour camera (depth_to_color not identity).
Scan ring_scan(int n, bool distortion = false) {
  Scan scan;
  Intrinsics k;
  k.width = 640, k.height = 480, k.fx = 570, k.fy = 575, k.cx = 319.5, k.cy = 239.5;
  if (distortion) k.distortion = {0.08, -0.15, 0.001, -0.0005, 0.02};
  scan.color_intrinsics = k;
  scan.depth_intrinsics = k;
  scan.depth_intrinsics.distortion.clear();
  scan.depth_to_color = Eigen::Translation3d(-0.025, 0, 0) *
                        Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY());
  const Eigen::Isometry3d tilt(Eigen::Translation3d(0.2, -0.1, 0.4) *
                               Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -1, 0.5).normalized()));
  const Eigen::Vector3d centre(0, 0, 0.1);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d eye(0.5 * std::cos(a), 0.5 * std::sin(a), 0.4);
    const Eigen::Vector3d z = (centre - eye).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Isometry3d color_to_world = Eigen::Isometry3d::Identity();
    color_to_world.linear() << x, z.cross(x), z;
    color_to_world.translation() = eye;
    ScanFrame f;
    // camera_to_world is the depth camera's: color_to_world = camera_to_world * inv(depth_to_color).
    f.camera_to_world = tilt * color_to_world * scan.depth_to_color;
    scan.frames.push_back(f);
  }
  return scan;
}

Eigen::Isometry3d world_tilt() {
  return Eigen::Isometry3d(Eigen::Translation3d(0.2, -0.1, 0.4) *
                           Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -1, 0.5).normalized()));
}

Eigen::Vector2d project(const Scan& scan, int frame, const Eigen::Vector3d& world) {
  Eigen::Vector2d q;
  EXPECT_TRUE(scan.color_intrinsics.project(scan.color_camera_to_world(frame).inverse() * world, &q));
  return q;
}

NodeAnnotation clicked_node(const Scan& scan, const Eigen::Vector3d& world,
                            const std::vector<int>& frames, std::mt19937_64* rng,
                            double noise_px = 1.5) {
  NodeAnnotation node;
  node.source = "ann.json:/skeleton/nodes/l_elbow";
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  int k = 0;
  for (int f : frames) {
    const double a = angle(*rng);
    Click c;
    c.frame = f;
    c.pixel = project(scan, f, world) + noise_px * Eigen::Vector2d(std::cos(a), std::sin(a));
    c.source = node.source + "/clicks/" + std::to_string(k++);
    node.clicks.push_back(c);
  }
  return node;
}

TEST(TriangulateNode, ExactClicksGiveTheExactPoint) {
  for (bool distortion : {false, true}) {
    const Scan scan = ring_scan(8, distortion);
    std::mt19937_64 rng(1);
    const Eigen::Vector3d truth = world_tilt() * Eigen::Vector3d(0.03, -0.02, 0.15);
    const TriangulatedNode t = triangulate_node(clicked_node(scan, truth, {0, 2}, &rng, 0.0), scan);
    EXPECT_LT((t.position - truth).norm(), 1e-7) << "distortion " << distortion;
    ASSERT_EQ(t.reprojection_px.size(), 2u);
    for (double e : t.reprojection_px) EXPECT_LT(e, 1e-5);
  }
}

// Clicks 1 px off in a random direction, cameras ~0.6 m away (1 px ~ 1 mm there).
TEST(TriangulateNode, TwoViewsWithinTwoMillimetresMoreViewsBetter) {
  const Scan scan = ring_scan(8, true);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> box(-0.08, 0.08);
  double sum2_two = 0, sum2_many = 0;
  const int trials = 40;
  for (int i = 0; i < trials; ++i) {
    const Eigen::Vector3d truth = world_tilt() * Eigen::Vector3d{box(rng), box(rng), 0.1 + box(rng)};
    const TriangulatedNode two = triangulate_node(clicked_node(scan, truth, {1, 3}, &rng, 1.0), scan);
    const double e2 = (two.position - truth).norm();
    EXPECT_LT(e2, 0.002) << "trial " << i;
    sum2_two += e2 * e2;
    const NodeAnnotation many_node = clicked_node(scan, truth, {0, 1, 2, 3, 4, 5, 6, 7}, &rng, 1.0);
    const TriangulatedNode many = triangulate_node(many_node, scan);
    sum2_many += (many.position - truth).squaredNorm();
    // Reported errors are the residuals of the solution, one per click.
    ASSERT_EQ(many.reprojection_px.size(), 8u);
    for (size_t c = 0; c < 8; ++c) {
      const double reported = many.reprojection_px[c];
      EXPECT_NEAR(reported, (project(scan, many_node.clicks[c].frame, many.position) -
                             many_node.clicks[c].pixel).norm(), 1e-9);
      EXPECT_LT(reported, 2.5);
    }
  }
  EXPECT_LT(std::sqrt(sum2_many / trials), 0.6 * std::sqrt(sum2_two / trials));
}

TEST(TriangulateNode, NearlyParallelRaysNameTheNode) {
  Scan scan = ring_scan(2);
  // Frame 1 moved to 1 cm beside frame 0: the rays to the toy are ~1 degree apart.
  scan.frames[1].camera_to_world = Eigen::Translation3d(world_tilt().linear() * Eigen::Vector3d(0, 0.01, 0)) *
                                   scan.frames[0].camera_to_world;
  std::mt19937_64 rng(2);
  const NodeAnnotation node = clicked_node(scan, world_tilt() * Eigen::Vector3d(0, 0, 0.1), {0, 1}, &rng, 0.0);
  try {
    triangulate_node(node, scan);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "ann.json");
    EXPECT_EQ(e.field(), "/skeleton/nodes/l_elbow");
    EXPECT_NE(e.message().find("nearly parallel"), std::string::npos) << e.what();
  }
}

TEST(TriangulateNode, RaysMeetingBehindTheCamerasNameTheNode) {
  // Two cameras side by side looking the same way, clicks whose rays diverge.
  Scan scan;
  scan.color_intrinsics.width = 640, scan.color_intrinsics.height = 480;
  scan.color_intrinsics.fx = scan.color_intrinsics.fy = 500;
  scan.color_intrinsics.cx = 319.5, scan.color_intrinsics.cy = 239.5;
  scan.depth_intrinsics = scan.color_intrinsics;
  scan.frames.resize(2);
  scan.frames[1].camera_to_world.translation() = Eigen::Vector3d(0.1, 0, 0);
  NodeAnnotation node;
  node.source = "ann.json:/skeleton/nodes/head";
  node.clicks = {Click{0, {219.5, 239.5}, ""}, Click{1, {419.5, 239.5}, ""}};
  try {
    triangulate_node(node, scan);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "/skeleton/nodes/head");
    EXPECT_NE(e.message().find("behind"), std::string::npos) << e.what();
  }
}

Annotations two_node_annotations() {
  Annotations a;
  a.file = "ann.json";
  a.tree.names = {"pelvis", "spine", "head"};
  a.tree.parent = {-1, 0, 1};
  a.nodes.resize(3);
  for (size_t i = 0; i < 3; ++i) a.nodes[i].source = "ann.json:/skeleton/nodes/" + a.tree.names[i];
  return a;
}

TEST(BuildSkeleton, PositionsRadiiAndErrors) {
  const Scan scan = ring_scan(6);
  std::mt19937_64 rng(9);
  Annotations a = two_node_annotations();
  const Eigen::Vector3d pelvis = world_tilt() * Eigen::Vector3d(0, 0, 0.05);
  const Eigen::Vector3d spine = world_tilt() * Eigen::Vector3d(0, 0, 0.1);
  a.nodes[0].clicks = clicked_node(scan, pelvis, {0, 2}, &rng, 1.0).clicks;
  a.nodes[0].radius = 0.035;
  a.nodes[1].clicks = clicked_node(scan, spine, {1, 3, 5}, &rng, 1.0).clicks;
  a.nodes[2].position = Eigen::Vector3d(0.01, 0.02, 0.3);
  // Clicks on the given-position node are wildly off: position wins, they are unused.
  a.nodes[2].clicks = clicked_node(scan, spine, {0, 1}, &rng, 40.0).clicks;
  a.nodes[2].radius = 0.05;
  const Skeleton3d s = build_skeleton(a, scan);
  ASSERT_EQ(s.nodes.size(), 3u);
  EXPECT_EQ(s.nodes[1].name, "spine");
  EXPECT_LT((s.nodes[0].position - pelvis).norm(), 0.002);
  EXPECT_LT((s.nodes[1].position - spine).norm(), 0.002);
  EXPECT_EQ(s.nodes[0].reprojection_px.size(), 2u);
  EXPECT_EQ(s.nodes[1].reprojection_px.size(), 3u);
  EXPECT_TRUE(s.nodes[0].triangulated);
  EXPECT_EQ(s.nodes[0].radius, 0.035);
  EXPECT_FALSE(s.nodes[1].radius.has_value());
  EXPECT_EQ(s.nodes[2].position, Eigen::Vector3d(0.01, 0.02, 0.3));
  EXPECT_FALSE(s.nodes[2].triangulated);
  EXPECT_TRUE(s.nodes[2].reprojection_px.empty());
  EXPECT_EQ(s.tree.parent, a.tree.parent);
}

TEST(BuildSkeleton, AClickFarOffNamesTheNodeAndItsError) {
  const Scan scan = ring_scan(6);
  std::mt19937_64 rng(4);
  Annotations a = two_node_annotations();
  const Eigen::Vector3d p = world_tilt() * Eigen::Vector3d(0.02, 0, 0.1);
  for (auto& n : a.nodes) n.clicks = clicked_node(scan, p, {0, 2}, &rng, 0.5).clicks;
  // spine: a third click 20 px off in frame 4 (the others still agree).
  a.nodes[1].clicks = clicked_node(scan, p, {0, 2, 4}, &rng, 0.5).clicks;
  a.nodes[1].clicks[2].pixel += Eigen::Vector2d(16, 12);
  try {
    build_skeleton(a, scan);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "ann.json");
    EXPECT_EQ(e.field(), "/skeleton/nodes/spine");
    EXPECT_NE(e.message().find("frame 4"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find(" px from the triangulated point"), std::string::npos) << e.what();
    // The reported error is the real residual: most of the 20 px offset stays in that click.
    const double reported = std::stod(e.message().substr(e.message().find(") is ") + 5));
    EXPECT_GT(reported, 5.0);
    EXPECT_LT(reported, 20.5);
  }
  SkeletonOptions lenient;
  lenient.max_reprojection_px = 25;
  EXPECT_NO_THROW(build_skeleton(a, scan, lenient));
}

}  // namespace
