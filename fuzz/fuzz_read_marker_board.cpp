// A capture board file (skelseg-board/1) through read_marker_board; a board that reads
// is written back with marker_board_json and must read again.
#include "fuzz_support.h"
#include "skelseg/capture/read_marker_board.h"
#include "skelseg/core/error.h"

namespace skelseg::fuzz {

int fuzz_read_marker_board(const uint8_t* data, size_t size) {
  const auto file = write_scratch("board.json", std::string(reinterpret_cast<const char*>(data), size));
  MarkerBoard board;
  try {
    board = read_marker_board(file);
  } catch (const InputError&) {
    return 0;
  }
  // What we wrote ourselves must read back: an InputError here escapes (a finding).
  read_marker_board(write_scratch("board-again.json", marker_board_json(board)));
  return 0;
}

}  // namespace skelseg::fuzz
