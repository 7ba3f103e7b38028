// A fiducial marker board's definition, read from its JSON config file
// ("skelseg-board/1"), and the world frame it defines.
//
// In : a JSON file:
//   {"format": "skelseg-board/1",
//    "type": "charuco",                      // or "aruco_grid"
//    "dictionary": "DICT_4X4_50",            // an OpenCV predefined dictionary name
//    "squares_x": 7, "squares_y": 7,         // charuco: chessboard squares per row / column
//    "square_length": 0.05,                  // charuco: square edge (m)
//    "markers_x": 5, "markers_y": 5,         // aruco_grid: markers per row / column
//    "marker_separation": 0.01,              // aruco_grid: gap between markers (m)
//    "marker_length": 0.037,                 // marker edge (m); charuco: < square_length
//    "first_marker": 0,                      // optional: id of the first marker (default 0)
//    "board_to_world": [16 numbers]}         // optional: rigid, row-major (default identity)
// Out: MarkerBoard; an InputError naming the file and the JSON pointer on any bad or
//      unknown field (a misspelt key never falls back to a default).
// Board frame (OpenCV 4.6 aruco): origin at the board's top-left corner as printed,
// x along the rows (right), y down the columns, z into the board; metres.
// Captured camera poses are board_to_world * camera_to_board, so board_to_world says
// where the board lies in the scan's world frame.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

namespace skelseg {

struct MarkerBoard {
  std::string source;              // the file it came from, for messages
  std::string type = "charuco";    // "charuco" or "aruco_grid"
  std::string dictionary = "DICT_4X4_50";
  int squares_x = 0, squares_y = 0;   // charuco
  double square_length = 0;           // charuco (m)
  int markers_x = 0, markers_y = 0;   // aruco_grid
  double marker_separation = 0;       // aruco_grid (m)
  double marker_length = 0;           // m
  int first_marker = 0;
  Eigen::Isometry3d board_to_world = Eigen::Isometry3d::Identity();

  // The board's printed extent in its own frame (m): x and y size.
  double width() const;
  double height() const;
};

MarkerBoard read_marker_board(const std::filesystem::path& file);

// The board as a skelseg-board/1 JSON document (what read_marker_board reads back).
std::string marker_board_json(const MarkerBoard& board);

}  // namespace skelseg
