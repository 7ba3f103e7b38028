#include "skelseg/capture/aruco_board.h"

#include <utility>
#include <vector>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

struct NamedDictionary {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
  int size;
};

const std::vector<NamedDictionary>& dictionaries() {
  using namespace cv::aruco;
  static const std::vector<NamedDictionary> table = {
      {"DICT_4X4_50", DICT_4X4_50, 50},       {"DICT_4X4_100", DICT_4X4_100, 100},
      {"DICT_4X4_250", DICT_4X4_250, 250},    {"DICT_4X4_1000", DICT_4X4_1000, 1000},
      {"DICT_5X5_50", DICT_5X5_50, 50},       {"DICT_5X5_100", DICT_5X5_100, 100},
      {"DICT_5X5_250", DICT_5X5_250, 250},    {"DICT_5X5_1000", DICT_5X5_1000, 1000},
      {"DICT_6X6_50", DICT_6X6_50, 50},       {"DICT_6X6_100", DICT_6X6_100, 100},
      {"DICT_6X6_250", DICT_6X6_250, 250},    {"DICT_6X6_1000", DICT_6X6_1000, 1000},
      {"DICT_7X7_50", DICT_7X7_50, 50},       {"DICT_7X7_100", DICT_7X7_100, 100},
      {"DICT_7X7_250", DICT_7X7_250, 250},    {"DICT_7X7_1000", DICT_7X7_1000, 1000},
      {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL, 1024},
      {"DICT_APRILTAG_16h5", DICT_APRILTAG_16h5, 30},
      {"DICT_APRILTAG_25h9", DICT_APRILTAG_25h9, 35},
      {"DICT_APRILTAG_36h10", DICT_APRILTAG_36h10, 2320},
      {"DICT_APRILTAG_36h11", DICT_APRILTAG_36h11, 587},
  };
  return table;
}

}  // namespace

int aruco_dictionary_size(const std::string& name) {
  for (const auto& d : dictionaries())
    if (name == d.name) return d.size;
  return 0;
}

cv::Ptr<cv::aruco::Dictionary> aruco_dictionary(const std::string& name) {
  for (const auto& d : dictionaries())
    if (name == d.name) return cv::aruco::getPredefinedDictionary(d.id);
  throw InternalError("aruco_dictionary: unknown dictionary " + name);
}

cv::Ptr<cv::aruco::Board> aruco_board(const MarkerBoard& b) {
  const cv::Ptr<cv::aruco::Dictionary> dict = aruco_dictionary(b.dictionary);
  cv::Ptr<cv::aruco::Board> board;
  if (b.type == "charuco") {
    board = cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y, static_cast<float>(b.square_length),
                                            static_cast<float>(b.marker_length), dict);
  } else if (b.type == "aruco_grid") {
    board = cv::aruco::GridBoard::create(b.markers_x, b.markers_y, static_cast<float>(b.marker_length),
                                         static_cast<float>(b.marker_separation), dict, b.first_marker);
  } else {
    throw InternalError("aruco_board: unknown board type " + b.type);
  }
  // CharucoBoard::create numbers its markers from 0; shift them to the board's ids.
  if (b.type == "charuco")
    for (int& id : board->ids) id += b.first_marker;
  return board;
}

}  // namespace skelseg
