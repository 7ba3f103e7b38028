#include "skelseg/capture/read_marker_board.h"

#include <nlohmann/json.hpp>

#include "skelseg/capture/aruco_board.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"

namespace skelseg {

double MarkerBoard::width() const {
  if (type == "charuco") return squares_x * square_length;
  return markers_x * marker_length + (markers_x - 1) * marker_separation;
}

double MarkerBoard::height() const {
  if (type == "charuco") return squares_y * square_length;
  return markers_y * marker_length + (markers_y - 1) * marker_separation;
}

MarkerBoard read_marker_board(const std::filesystem::path& file) {
  const nlohmann::json doc = read_json_file(file);
  const JsonRef j(doc, file.string());
  if (!j.is_object()) j.fail("expected a JSON object (a skelseg-board/1 definition)");
  if (j["format"].string() != "skelseg-board/1") {
    j["format"].fail("expected \"skelseg-board/1\", got " + describe_json(j["format"].value()));
  }
  MarkerBoard b;
  b.source = file.string();
  b.type = j["type"].string();
  if (b.type == "charuco") {
    j.only_keys({"format", "type", "dictionary", "squares_x", "squares_y", "square_length",
                 "marker_length", "first_marker", "board_to_world"});
    b.squares_x = static_cast<int>(j["squares_x"].integer_in(2, 100));
    b.squares_y = static_cast<int>(j["squares_y"].integer_in(2, 100));
    b.square_length = j["square_length"].positive();
    b.marker_length = j["marker_length"].positive();
    if (b.marker_length >= b.square_length) {
      j["marker_length"].fail("must be smaller than square_length (" + std::to_string(b.square_length) +
                              " m): a ChArUco marker sits inside a white square");
    }
  } else if (b.type == "aruco_grid") {
    j.only_keys({"format", "type", "dictionary", "markers_x", "markers_y", "marker_length",
                 "marker_separation", "first_marker", "board_to_world"});
    b.markers_x = static_cast<int>(j["markers_x"].integer_in(1, 100));
    b.markers_y = static_cast<int>(j["markers_y"].integer_in(1, 100));
    b.marker_length = j["marker_length"].positive();
    b.marker_separation = j["marker_separation"].positive();
  } else {
    j["type"].fail("expected \"charuco\" or \"aruco_grid\", got " + describe_json(j["type"].value()));
  }
  b.dictionary = j["dictionary"].string();
  const int dictionary_size = aruco_dictionary_size(b.dictionary);
  if (dictionary_size == 0) {
    j["dictionary"].fail("unknown dictionary " + describe_json(j["dictionary"].value()) +
                         " (expected an OpenCV predefined name such as DICT_4X4_50 or DICT_6X6_250)");
  }
  if (j.has("first_marker")) b.first_marker = static_cast<int>(j["first_marker"].integer_in(0, dictionary_size - 1));
  const int markers = b.type == "charuco" ? (b.squares_x * b.squares_y) / 2 : b.markers_x * b.markers_y;
  if (b.first_marker + markers > dictionary_size) {
    j["dictionary"].fail("the board needs marker ids " + std::to_string(b.first_marker) + ".." +
                         std::to_string(b.first_marker + markers - 1) + " but " + b.dictionary + " has only " +
                         std::to_string(dictionary_size));
  }
  if (j.has("board_to_world")) b.board_to_world = j["board_to_world"].rigid_transform();
  return b;
}

std::string marker_board_json(const MarkerBoard& b) {
  nlohmann::json j = {{"format", "skelseg-board/1"}, {"type", b.type}, {"dictionary", b.dictionary}};
  if (b.type == "charuco") {
    j["squares_x"] = b.squares_x;
    j["squares_y"] = b.squares_y;
    j["square_length"] = b.square_length;
  } else {
    j["markers_x"] = b.markers_x;
    j["markers_y"] = b.markers_y;
    j["marker_separation"] = b.marker_separation;
  }
  j["marker_length"] = b.marker_length;
  j["first_marker"] = b.first_marker;
  j["board_to_world"] = json_of(b.board_to_world);
  return j.dump(1) + "\n";
}

}  // namespace skelseg
