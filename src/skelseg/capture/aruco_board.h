// A MarkerBoard as OpenCV 4.6's aruco objects.
//
// aruco_dictionary_size: markers in a predefined dictionary named like OpenCV's enum
//   ("DICT_4X4_50", "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_36h11", ...); 0 when unknown.
// aruco_dictionary     : that dictionary (InternalError when unknown: read_marker_board
//   has checked the name).
// aruco_board          : a cv::aruco::CharucoBoard (type "charuco") or GridBoard
//   ("aruco_grid") with the board's sizes (m) and marker ids from first_marker on.
#pragma once

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <string>

#include "skelseg/capture/read_marker_board.h"

namespace skelseg {

int aruco_dictionary_size(const std::string& name);
cv::Ptr<cv::aruco::Dictionary> aruco_dictionary(const std::string& name);
cv::Ptr<cv::aruco::Board> aruco_board(const MarkerBoard& board);

}  // namespace skelseg
