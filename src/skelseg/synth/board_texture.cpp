#include "skelseg/synth/board_texture.h"

#include <cmath>
#include <opencv2/aruco.hpp>

#include "skelseg/capture/aruco_board.h"

namespace skelseg {

namespace {
constexpr double kBlack = 0.05, kWhite = 0.95;
}

BoardTexture make_board_texture(const MarkerBoard& board) {
  BoardTexture t;
  t.board = board;
  const cv::Ptr<cv::aruco::Board> cv_board = aruco_board(board);
  const int cells = cv_board->dictionary->markerSize + 2;  // the bits and a one-bit black border
  for (size_t i = 0; i < cv_board->ids.size(); ++i) {
    BoardTexture::Marker m;
    // objPoints[i][0] is the marker's top-left corner; OpenCV 4.6 boards are axis-aligned.
    m.top_left = Eigen::Vector2d(cv_board->objPoints[i][0].x, cv_board->objPoints[i][0].y);
    cv::aruco::drawMarker(cv_board->dictionary, cv_board->ids[i], cells, m.bits, 1);
    t.markers.push_back(m);
  }
  return t;
}

double board_reflectance(const BoardTexture& t, const Eigen::Vector2d& p) {
  const MarkerBoard& b = t.board;
  if (p.x() < 0 || p.y() < 0 || p.x() >= b.width() || p.y() >= b.height()) return kOffBoard;
  if (b.type == "charuco") {
    const int col = static_cast<int>(std::floor(p.x() / b.square_length));
    const int row = static_cast<int>(std::floor(p.y() / b.square_length));
    if ((row + col) % 2 == 0) return kBlack;
  }
  for (const auto& m : t.markers) {
    const Eigen::Vector2d local = (p - m.top_left) / b.marker_length;
    if (local.x() < 0 || local.y() < 0 || local.x() >= 1 || local.y() >= 1) continue;
    const int cx = std::min(m.bits.cols - 1, static_cast<int>(local.x() * m.bits.cols));
    const int cy = std::min(m.bits.rows - 1, static_cast<int>(local.y() * m.bits.rows));
    return m.bits.at<uint8_t>(cy, cx) > 127 ? kWhite : kBlack;
  }
  return kWhite;
}

}  // namespace skelseg
