// Records a skelseg-scan/1 folder (FORMATS.md section 1) from an OpenNI2 camera or an
// .oni recording, with camera poses from a marker board seen in the colour frames
// (the paper's capture, 4.1: the board is steadier than KinectFusion's tracking).
//
// In : CaptureOptions (below): the device, the board file (skelseg-board/1,
//      read_marker_board.h), an optional calibration file (skelseg-calibration/1,
//      read_calibration.h; without it the intrinsics come from the device).
// Out: options.out, written whole or not at all: scan.json, depth/NNNNNN.png (16-bit,
//      value / depth_scale = m), color/NNNNNN.png (8-bit RGB), and capture.json
//      ("skelseg-capture/1": device, board, counts, and per frame read: time, whether
//      kept, markers, points, RMS px, why dropped). NNNNNN is the pair's number in the
//      capture, so dropped frames leave gaps. A frame's camera_to_world is the depth
//      camera's: board_to_world * camera_to_board * depth_to_color.
//      `skelseg run --scan` takes the folder as it is.
// Frames: depth and colour frames are paired when their timestamps are within
//   max_pair_dt_s (the older of an unpaired two is dropped and counted as unpaired; gaps
//   in a stream's frame numbers are counted as lost); a pair whose colour frame
//   does not show the board (estimate_board_pose.h) is dropped and counted, with its
//   reason, in the log and capture.json. Reading stops after max_frames pairs or when
//   no frame arrives for end_of_stream_s (a recording's end). Board detection and image
//   writing run on TBB workers while the next frames are read. With record_oni, OpenNI2's
//   recorder writes the raw streams (every frame, board or not) to an .oni file that
//   capture can read again later (--device FILE.oni), and recording_calibration_path()
//   beside it: a recording keeps no registration mode, so reading it back needs that
//   file as the calibration.
// Errors (InputError, exit code 2): a board or calibration file that does not parse;
//   no device, no colour stream, ... (open_capture_device.h); a calibration whose sizes
//   differ from the streams'; fewer than min_frames frames with the board; a non-empty
//   out folder without overwrite.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "skelseg/capture/estimate_board_pose.h"

namespace skelseg {

struct CaptureOptions {
  std::string device;                               // URI or .oni path; empty = the first device found
  std::filesystem::path out;                        // the scan folder to write
  std::filesystem::path board;                      // skelseg-board/1 file (required)
  std::optional<std::filesystem::path> calibration; // skelseg-calibration/1 file
  std::string name;                                 // scan name; empty = out's folder name
  int max_frames = 300;                             // frame pairs read, at most
  int min_frames = 10;                              // frames with the board, at least
  double end_of_stream_s = 2.0;                     // s without a frame: the stream has ended
  double max_pair_dt_s = 0.017;                     // s, depth/colour timestamp difference for a pair
  bool overwrite = false;                           // replace a non-empty out folder
  std::optional<std::filesystem::path> record_oni;  // also record the raw streams to this .oni file
  BoardPoseOptions board_pose;
};

struct CaptureResult {
  std::filesystem::path scan_dir;
  int frames_read = 0;     // depth/colour pairs read
  int frames_kept = 0;     // with the board
  int frames_dropped = 0;  // without it
};

CaptureResult capture_scan(const CaptureOptions& options);

// Where capture with record_oni writes the recording's calibration (skelseg-calibration/1,
// the cameras as recorded, registered or not): "rec.oni" -> "rec.calibration.json".
std::filesystem::path recording_calibration_path(const std::filesystem::path& oni);

}  // namespace skelseg
