// The pose of a marker board in one colour frame (the paper's camera poses, 4.1).
//
// In : an 8-bit RGB image (CV_8UC3, channels R,G,B), the colour camera's intrinsics
//      (OpenCV pinhole, optional distortion), the board and its OpenCV object
//      (aruco_board.h), the options below.
// Out: BoardPose: found or not (and why not), board_to_camera (m), how many markers
//      and points were used, the RMS reprojection error (px) of the fit.
// Method: ArUco marker detection (OpenCV 4.6); a ChArUco board then interpolates and
//   sub-pixel refines its chessboard corners and fits the pose to them (the corners
//   are far more precise than the marker outlines); a grid board fits the pose to the
//   markers' sub-pixel refined corners. The fit is polished by Levenberg-Marquardt
//   (cv::solvePnPRefineLM), then refitted once without the points off by more than
//   outlier_px (corners of markers partly hidden). A frame is refused when too few markers or points are
//   seen, the points are collinear, or the RMS error is above max_rms_px.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "skelseg/capture/read_marker_board.h"
#include "skelseg/core/camera.h"

namespace skelseg {

struct BoardPoseOptions {
  int min_markers = 3;       // markers detected, at least
  int min_points = 8;        // ChArUco corners (or 4 per marker for a grid) in the fit, at least
  double outlier_px = 2.0;   // px, points farther off after the first fit are dropped, then a refit
  double max_rms_px = 1.0;   // px, largest accepted RMS reprojection error (after the refit)
};

struct BoardPose {
  bool found = false;
  std::string why_not;       // when not found: what was missing
  Eigen::Isometry3d board_to_camera = Eigen::Isometry3d::Identity();
  int markers = 0;           // markers detected
  int points = 0;            // points in the pose fit
  double rms_px = 0;         // RMS reprojection error of the fit (px)
};

BoardPose estimate_board_pose(const cv::Mat& rgb, const Intrinsics& intrinsics, const MarkerBoard& board,
                              const cv::Ptr<cv::aruco::Board>& cv_board, const BoardPoseOptions& options = {});

}  // namespace skelseg
