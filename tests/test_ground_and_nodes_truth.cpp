// The ground plane and the skeleton nodes recovered from a synthetic scan's annotations
// (ground clicks lifted through depth, nodes triangulated from two clicked views with the
// generator's click noise) against the generator's truth; and the model frame they give.
#include <gtest/gtest.h>

#include <cmath>

#include "skelseg/cleanup/ground_plane_from_annotations.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/skeleton/build_skeleton.h"
#include "skelseg/skeleton/model_frame.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "support/testing.h"

using namespace skelseg;

namespace {

struct Case {
  const char* toy;
  uint64_t seed;
  double tilt_deg;
  double click_noise_px;
};

class GroundAndNodesTruth : public ::testing::TestWithParam<Case> {};

TEST_P(GroundAndNodesTruth, MatchTruth) {
  const Case c = GetParam();
  skelseg::testing::ScratchDir dir(std::string("truth-") + c.toy);
  SynthOptions o;
  o.toy = c.toy;
  o.seed = c.seed;
  o.tilt_deg = c.tilt_deg;
  o.cameras = 24;
  o.click_noise_px = c.click_noise_px;
  o.rings = 2;
  SynthResult r = synth_scan(o, dir.path());
  Scan scan = read_scan(r.scan_dir);
  Annotations ann = read_annotations(r.annotations);
  Truth truth = read_truth(r.truth);

  GroundPlane plane = ground_plane_from_annotations(ann, scan);
  Eigen::Vector3d n_true = truth.ground_plane_world.head<3>();
  double angle_deg = std::acos(std::min(1.0, plane.normal.dot(n_true))) * 180.0 / M_PI;
  double offset_mm = std::fabs(plane.offset - truth.ground_plane_world.w()) * 1000.0;
  RecordProperty("ground_angle_deg", std::to_string(angle_deg));
  RecordProperty("ground_offset_mm", std::to_string(offset_mm));
  EXPECT_LT(angle_deg, 1.0);
  EXPECT_LT(offset_mm, 1.0);

  Skeleton3d skeleton = build_skeleton(ann, scan);
  ASSERT_EQ(skeleton.nodes.size(), truth.nodes_world.size());
  double worst = 0, sum = 0;
  for (size_t i = 0; i < skeleton.nodes.size(); ++i) {
    int t = truth.node_index(skeleton.nodes[i].name);
    ASSERT_GE(t, 0) << skeleton.nodes[i].name;
    double err_mm = (skeleton.nodes[i].position - truth.nodes_world[t]).norm() * 1000.0;
    // Two clicks per node, about 90 degrees apart, with sd s px per axis at about 0.5 m
    // (1 px = 0.9 mm): the axis both views see is averaged, the other two are seen once,
    // so the expected error is about sqrt(2.5) * s * 0.9 mm = 2.1 mm RMS at s = 1.5.
    // The noise is truncated at 3 sd, so no node can be off by more than about
    // sqrt(2.5) * 3 s * 0.9 mm = 6.4 mm at s = 1.5. Without click noise triangulation
    // must be exact.
    const double bound_mm = c.click_noise_px == 0 ? 0.05 : std::sqrt(2.5) * 3.0 * c.click_noise_px * 0.9;
    EXPECT_LT(err_mm, bound_mm) << "node " << skeleton.nodes[i].name;
    worst = std::max(worst, err_mm);
    sum += err_mm;
  }
  if (c.click_noise_px > 0) {
    EXPECT_LT(sum / skeleton.nodes.size(), 1.7 * c.click_noise_px) << "mean node error";
  }
  std::printf("%s seed %llu tilt %.0f: ground %.3f deg %.3f mm; nodes mean %.2f mm, worst %.2f mm\n", c.toy,
              static_cast<unsigned long long>(c.seed), c.tilt_deg, angle_deg, offset_mm, sum / skeleton.nodes.size(),
              worst);

  // The model frame: ground at y = 0, +Y up, origin under the toy, same as truth's up to
  // a rotation about Y (the horizontal axes are a choice).
  std::vector<Eigen::Vector3d> positions;
  for (const auto& n : skeleton.nodes) positions.push_back(n.position);
  Eigen::Isometry3d w2m = world_to_model(plane, positions);
  Eigen::Vector3d up_in_model = w2m.linear() * n_true;
  EXPECT_GT(up_in_model.y(), std::cos(1.0 * M_PI / 180.0));
  for (size_t i = 0; i < positions.size(); ++i) {
    int t = truth.node_index(skeleton.nodes[i].name);
    double y_mine = (w2m * positions[i]).y();
    double y_true = (truth.world_to_model * truth.nodes_world[t]).y();
    EXPECT_NEAR(y_mine, y_true, 0.003) << skeleton.nodes[i].name;
  }
}

INSTANTIATE_TEST_SUITE_P(Toys, GroundAndNodesTruth,
                         ::testing::Values(Case{"humanoid", 1, 20, 1.5}, Case{"quadruped", 2, 20, 1.5},
                                           Case{"humanoid", 3, 30, 1.5}, Case{"quadruped", 4, 30, 1.5},
                                           Case{"humanoid", 5, 30, 0.0}, Case{"quadruped", 6, 30, 0.0}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.toy) + "_tilt" +
                                  std::to_string(static_cast<int>(info.param.tilt_deg)) +
                                  (info.param.click_noise_px == 0 ? "_exact_clicks" : "");
                         });

}  // namespace
