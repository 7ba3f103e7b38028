// A synthetic RGB-D scan of a procedural plush toy, with annotations and truth.
//
// In : the options below and an output folder (created if needed).
// Out: out_dir/scan.json (skelseg-scan/1), depth/NNNNNN.png (16-bit mm),
//      color/NNNNNN.png (8-bit RGB), annotations.json (skelseg-annotations/1:
//      ground clicks and every node clicked in two frames, with radii),
//      truth.json + truth_surface.bin (skelseg-truth/1, see truth.h; for a rigged
//      character also truth_mesh.bin, the posed mesh and its artist weights), and with a board
//      board.json (skelseg-board/1).
// Everything is a pure function of the options: the same options give
// byte-identical files whatever the thread count. Bad options are InputErrors
// naming the option ("synth options:cameras: ...").
//
// Frames: the model frame is +Y up; the world is the model moved by a rigid
// transform whose rotation is tilt_deg about a seed-chosen axis (at most 27 deg
// from horizontal, so no world axis is up) plus a seed-chosen translation
// (each coordinate within +-0.3 m). truth.json holds world_to_model.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "skelseg/capture/read_marker_board.h"

namespace skelseg {

struct SynthOptions {
  std::string toy = "humanoid";  // "humanoid" (bear) or "quadruped" (dog)
  uint64_t seed = 1;             // all randomness derives from it
  int cameras = 36;              // 24..48, spread over the rings
  int rings = 3;                 // 2..3 elevations (see ring_cameras.h)
  int width = 640, height = 480; // 32..4096 px; fx = fy = 570 * width / 640, centred
  double tilt_deg = 20.0;        // 0..45, rotation of the world frame against the model
  double girth = 1.0;            // humanoid only, 0.5 < girth <= 2: thicker limbs and body
                                 // (1.55: the paper's Bear_white2 size, ~265k solid voxels at 128^3)
  // Depth noise (see depth_noise.h): sigma = depth_sigma_at_half_m * (z / 0.5 m)^2,
  // dropout at grazing incidence, 0.05% outliers. false: exact depth, only the
  // 1 mm quantisation.
  bool noise = true;
  double depth_sigma_at_half_m = 0.001;  // m, 0..0.01
  double click_noise_px = 1.5;           // 0..5, standard deviation per axis, truncated at 3 sigma
  int ground_click_frames = 3;           // 2..8 frames with ground clicks
  int ground_clicks_per_frame = 2;       // 1..8
  int surface_candidates = 60000;        // 1000..1000000 truth surface samples drawn (about half are kept)
  // 0..8 spurious closed surfaces inside the toy (paper Fig. 2b): blobs deep inside
  // that a few frames' depth reports instead of the toy's surface, so the fused TSDF
  // has inner zero level sets (see choose_artifact_blobs.h, inject_artifact_depth.h).
  // 0 leaves every file exactly as without the option.
  int internal_artifacts = 0;
  // A fiducial marker board printed on the ground slab's top face (colour frames only;
  // see board_on_slab.h, paint_marker_board.h), for testing capture. Its board_to_world
  // is ignored: synth_scan writes board.json beside scan.json with the board_to_world of
  // this scan's world. Unset leaves every file exactly as without the option.
  std::optional<MarkerBoard> board;
  // An artist's rigged character instead of a procedural toy (synth/rigged_toy.h): the
  // .glb and the pose file (skelseg-pose/1, synth/read_model_pose.h) that poses it, maps its
  // joints onto a template and names the scan. Both or neither; with them `toy`, `girth`
  // and `internal_artifacts` must keep their defaults (they describe procedural toys).
  std::string model_file;
  std::string pose_file;
};

struct SynthResult {
  std::filesystem::path scan_dir;     // holds scan.json
  std::filesystem::path annotations;  // annotations.json
  std::filesystem::path truth;        // truth.json
};

SynthResult synth_scan(const SynthOptions& options, const std::filesystem::path& out_dir);

}  // namespace skelseg
