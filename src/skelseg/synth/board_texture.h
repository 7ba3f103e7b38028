// The printed look of a marker board, as a function of a point on it, for rendering
// the board into synthetic colour frames.
//
// In : a MarkerBoard (read_marker_board.h).
// Out: make_board_texture: the board's marker bit patterns and where they sit;
//      board_reflectance: at a point (x, y) of the board frame (m; z = 0 on the board),
//      the printed reflectance: 0.05 for black ink, 0.95 for white paper, and
//      kOffBoard outside the printed area.
// The layout is OpenCV 4.6's own (the marker corners of cv::aruco::Board::objPoints,
// ChArUco black squares where row + column is even), so what OpenCV detects in a
// rendering is the board OpenCV expects.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "skelseg/capture/read_marker_board.h"

namespace skelseg {

constexpr double kOffBoard = -1.0;

struct BoardTexture {
  MarkerBoard board;
  struct Marker {
    Eigen::Vector2d top_left = Eigen::Vector2d::Zero();  // board frame (m)
    cv::Mat bits;  // CV_8UC1, one pixel per bit (border included), 0 black / 255 white
  };
  std::vector<Marker> markers;
};

BoardTexture make_board_texture(const MarkerBoard& board);
double board_reflectance(const BoardTexture& texture, const Eigen::Vector2d& xy);

}  // namespace skelseg
