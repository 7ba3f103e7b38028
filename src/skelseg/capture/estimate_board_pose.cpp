#include "skelseg/capture/estimate_board_pose.h"

#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace skelseg {

BoardPose estimate_board_pose(const cv::Mat& rgb, const Intrinsics& K, const MarkerBoard& board,
                              const cv::Ptr<cv::aruco::Board>& cv_board, const BoardPoseOptions& options) {
  BoardPose pose;
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  const cv::Matx33d camera(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Mat distortion = K.has_distortion() ? cv::Mat(K.distortion, true) : cv::Mat::zeros(5, 1, CV_64F);

  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  // A ChArUco board refines its chessboard corners itself; a grid board's marker corners
  // are all it has, so refine those.
  if (board.type != "charuco") params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, cv_board->dictionary, corners, ids, params, rejected);
  if (!ids.empty()) {
    cv::aruco::refineDetectedMarkers(gray, cv_board, corners, ids, rejected, camera, distortion);
  }
  pose.markers = static_cast<int>(ids.size());
  if (pose.markers < options.min_markers) {
    pose.why_not = std::to_string(pose.markers) + " markers seen, " + std::to_string(options.min_markers) + " needed";
    return pose;
  }

  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  if (board.type == "charuco") {
    const auto charuco = cv_board.staticCast<cv::aruco::CharucoBoard>();  // Board is not polymorphic in 4.6
    std::vector<cv::Point2f> ch_corners;
    std::vector<int> ch_ids;
    cv::aruco::interpolateCornersCharuco(corners, ids, gray, charuco, ch_corners, ch_ids, camera, distortion);
    for (size_t i = 0; i < ch_ids.size(); ++i) {
      object.push_back(charuco->chessboardCorners[ch_ids[i]]);
      image.push_back(ch_corners[i]);
    }
    if (static_cast<int>(object.size()) >= options.min_points &&
        cv::aruco::testCharucoCornersCollinear(charuco, ch_ids)) {
      pose.why_not = "the board's corners seen are collinear";
      return pose;
    }
  } else {
    cv::aruco::getBoardObjectAndImagePoints(cv_board, corners, ids, object, image);
  }
  pose.points = static_cast<int>(object.size());
  if (pose.points < options.min_points) {
    pose.why_not = std::to_string(pose.points) + " board points seen, " + std::to_string(options.min_points) + " needed";
    return pose;
  }

  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object, image, camera, distortion, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) {
    pose.why_not = "the pose fit failed";
    return pose;
  }
  cv::solvePnPRefineLM(object, image, camera, distortion, rvec, tvec);
  auto residuals = [&] {
    std::vector<cv::Point2f> reprojected;
    cv::projectPoints(object, rvec, tvec, camera, distortion, reprojected);
    std::vector<double> r(image.size());
    for (size_t i = 0; i < image.size(); ++i) r[i] = cv::norm(reprojected[i] - image[i]);
    return r;
  };
  // One pass against outliers: a marker half hidden by the toy gives corners that are
  // off by pixels. Drop them and refit when enough points remain.
  std::vector<double> r = residuals();
  std::vector<cv::Point3f> kept_object;
  std::vector<cv::Point2f> kept_image;
  for (size_t i = 0; i < r.size(); ++i) {
    if (r[i] <= options.outlier_px) {
      kept_object.push_back(object[i]);
      kept_image.push_back(image[i]);
    }
  }
  if (kept_object.size() < object.size() && static_cast<int>(kept_object.size()) >= options.min_points) {
    object.swap(kept_object);
    image.swap(kept_image);
    cv::solvePnPRefineLM(object, image, camera, distortion, rvec, tvec);
    r = residuals();
  }
  pose.points = static_cast<int>(object.size());
  double sum = 0;
  for (double e : r) sum += e * e;
  pose.rms_px = std::sqrt(sum / r.size());
  if (!(pose.rms_px <= options.max_rms_px)) {
    pose.why_not = "the pose fit's RMS error is " + std::to_string(pose.rms_px) + " px, above " +
                   std::to_string(options.max_rms_px);
    return pose;
  }
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.board_to_camera.linear()(r, c) = R(r, c);
    pose.board_to_camera.translation()[r] = tvec.at<double>(r);
  }
  pose.found = true;
  return pose;
}

}  // namespace skelseg
