// Board poses in process, for both board types, against the renderer's truth: a toy on
// the slab with the board printed on it (synth), seen from ring cameras at 640x480.
// Also: a frame without the board is refused with a reason, and calibration files are
// checked field by field.
#include <gtest/gtest.h>

#include <cmath>

#include "skelseg/capture/aruco_board.h"
#include "skelseg/capture/estimate_board_pose.h"
#include "skelseg/capture/read_calibration.h"
#include "skelseg/synth/board_on_slab.h"
#include "skelseg/synth/board_texture.h"
#include "skelseg/synth/paint_marker_board.h"
#include "skelseg/synth/render_depth.h"
#include "skelseg/synth/ring_cameras.h"
#include "skelseg/synth/toy_model.h"
#include "support/testing.h"

using namespace skelseg;
using namespace skelseg::testing;

namespace {

Intrinsics vga() {
  Intrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 570;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

MarkerBoard charuco() {
  MarkerBoard b;
  b.type = "charuco";
  b.squares_x = b.squares_y = 7;
  b.square_length = 0.05;
  b.marker_length = 0.037;
  return b;
}

MarkerBoard grid() {
  MarkerBoard b;
  b.type = "aruco_grid";
  b.dictionary = "DICT_5X5_100";
  b.markers_x = b.markers_y = 6;
  b.marker_length = 0.05;
  b.marker_separation = 0.012;
  b.first_marker = 7;
  return b;
}

// Largest position (mm) and rotation (deg) errors of the recovered camera_to_board.
void check_board(const MarkerBoard& board, double max_mm, double max_deg) {
  const ToyModel toy = make_toy_model("humanoid", 3);
  const BoardTexture texture = make_board_texture(board);
  const Eigen::Isometry3d board_to_model = board_on_slab(board);
  const auto cv_board = aruco_board(board);
  const Intrinsics k = vga();
  int found = 0;
  double worst_mm = 0, worst_deg = 0;
  const auto cams = ring_cameras(24, 2, Eigen::Vector3d(0, 0.08, 0), 11);
  // Every third camera (8 views); the sanitizer builds (SKELSEG_SANITIZER_BUILD), where
  // the board detection runs ~60x slower, take every sixth (4 views, both rings).
#ifdef SKELSEG_SANITIZER_BUILD
  const size_t step = 6;
#else
  const size_t step = 3;
#endif
  for (size_t c = 0; c < cams.size(); c += step) {
    RenderedView view = render_depth(toy, k, cams[c].camera_to_model);
    paint_marker_board(view, k, cams[c].camera_to_model, texture, board_to_model);
    const BoardPose pose = estimate_board_pose(view.color, k, board, cv_board);
    if (!pose.found) {
      std::printf("%s view %zu: %s\n", board.type.c_str(), c, pose.why_not.c_str());
      continue;
    }
    ++found;
    const Eigen::Isometry3d truth = cams[c].camera_to_model.inverse() * board_to_model;
    worst_mm = std::max(worst_mm, 1000 * (pose.board_to_camera.translation() - truth.translation()).norm());
    worst_deg = std::max(worst_deg, Eigen::AngleAxisd(pose.board_to_camera.linear().transpose() * truth.linear()).angle() *
                                        180 / 3.14159265358979323846);
    EXPECT_LE(pose.rms_px, 1.0);  // the accepted bound; the pose against the truth is the real check
    EXPECT_GE(pose.points, 8);
  }
  EXPECT_EQ(size_t(found), (cams.size() + step - 1) / step) << board.type;
  EXPECT_LT(worst_mm, max_mm) << board.type;
  EXPECT_LT(worst_deg, max_deg) << board.type;
  std::printf("%s: %d views, worst board pose error %.3f mm, %.3f deg\n", board.type.c_str(), found, worst_mm, worst_deg);
}

TEST(BoardPose, ChArUcoPoseMatchesTheRenderersTruth) { check_board(charuco(), 2.0, 0.5); }

TEST(BoardPose, ArucoGridPoseMatchesTheRenderersTruth) { check_board(grid(), 2.0, 0.5); }

TEST(BoardPose, AFrameWithoutTheBoardIsRefusedWithAReason) {
  const ToyModel toy = make_toy_model("humanoid", 3);
  const Intrinsics k = vga();
  const auto cams = ring_cameras(24, 2, Eigen::Vector3d(0, 0.08, 0), 11);
  RenderedView view = render_depth(toy, k, cams[0].camera_to_model);  // the slab's plain checker
  const MarkerBoard board = charuco();
  const BoardPose pose = estimate_board_pose(view.color, k, board, aruco_board(board));
  EXPECT_FALSE(pose.found);
  EXPECT_NE(pose.why_not.find("markers seen"), std::string::npos) << pose.why_not;
}

TEST(BoardPose, CalibrationFilesAreCheckedFieldByField) {
  ScratchDir dir("calibration");
  const std::string color = R"("color_intrinsics": {"width": 640, "height": 480, "fx": 570, "fy": 570, "cx": 319.5, "cy": 239.5})";
  write_text(dir / "ok.json", R"({"format": "skelseg-calibration/1", )" + color + "}");
  const Calibration c = read_calibration(dir / "ok.json");
  EXPECT_EQ(c.color.width, 640);
  EXPECT_FALSE(c.depth.has_value());
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"format": "skelseg-calibration/2", )" + color + "}", "/format"},
      {R"({"format": "skelseg-calibration/1", "color_intrinsics": {"width": 640, "height": 480, "fx": -1, "fy": 570, "cx": 0, "cy": 0}})", "/color_intrinsics/fx"},
      {R"({"format": "skelseg-calibration/1", )" + color + R"(, "depth_intrinsics": {"width": 640, "height": 480, "fx": 570, "fy": 570, "cx": 319.5, "cy": 239.5}})", "together"},
      {R"({"format": "skelseg-calibration/1", )" + color + R"(, "extra": 1})", "extra"},
      {R"({"format": "skelseg-calibration/1", )" + color + R"(, "depth_intrinsics": {"width": 640, "height": 480, "fx": 570, "fy": 570, "cx": 319.5, "cy": 239.5}, "depth_to_color": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})", "/depth_to_color"},
  };
  for (const auto& [text, field] : bad) {
    write_text(dir / "bad.json", text);
    EXPECT_NE(error_of([&] { read_calibration(dir / "bad.json"); }).find(field), std::string::npos) << text;
  }
}

}  // namespace
