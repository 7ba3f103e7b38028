#include "skelseg/synth/synth_scan.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "skelseg/core/error.h"
#include "skelseg/io/write_png_file.h"
#include "skelseg/synth/board_on_slab.h"
#include "skelseg/synth/board_texture.h"
#include "skelseg/synth/choose_artifact_blobs.h"
#include "skelseg/synth/choose_ground_clicks.h"
#include "skelseg/synth/choose_node_clicks.h"
#include "skelseg/synth/depth_noise.h"
#include "skelseg/synth/inject_artifact_depth.h"
#include "skelseg/synth/paint_marker_board.h"
#include "skelseg/synth/read_model_pose.h"
#include "skelseg/synth/read_rigged_model.h"
#include "skelseg/synth/render_depth.h"
#include "skelseg/synth/rigged_toy.h"
#include "skelseg/synth/ring_cameras.h"
#include "skelseg/synth/sample_surface.h"
#include "skelseg/synth/synth_random.h"
#include "skelseg/synth/toy_model.h"
#include "skelseg/synth/truth.h"

namespace skelseg {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kVolumeSize = 0.25;
constexpr int kVolumeResolution = 128;

template <class T>
void check_range(const char* field, T value, T lo, T hi) {
  if (!(value >= lo && value <= hi)) {
    throw InputError("synth options", field,
                     "expected a value in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "], got " + std::to_string(value));
  }
}

void check_options(const SynthOptions& o) {
  toy_skeleton(o.toy);  // names the option when the toy is unknown
  if (o.model_file.empty() != o.pose_file.empty())
    throw InputError("synth options", o.model_file.empty() ? "model" : "pose", "a model needs a pose file and a pose file a model");
  if (!o.model_file.empty()) {
    if (o.toy != SynthOptions().toy) throw InputError("synth options", "toy", "not with a model: the pose file names the template");
    if (o.girth != 1.0) throw InputError("synth options", "girth", "not with a model: only procedural toys have a girth");
    if (o.internal_artifacts != 0)
      throw InputError("synth options", "internal_artifacts", "not with a model: artefacts are placed inside primitives");
  }
  check_range("cameras", o.cameras, 24, 48);
  check_range("rings", o.rings, 2, 3);
  check_range("width", o.width, 32, 4096);
  check_range("height", o.height, 32, 4096);
  check_range("tilt_deg", o.tilt_deg, 0.0, 45.0);
  if (!(o.girth > 0.5 && o.girth <= 2.0))
    throw InputError("synth options", "girth", "must lie in (0.5, 2], got " + std::to_string(o.girth));
  if (o.girth != 1.0 && o.toy != "humanoid")
    throw InputError("synth options", "girth", "only the humanoid has a girth option");
  check_range("depth_sigma_at_half_m", o.depth_sigma_at_half_m, 0.0, 0.01);
  check_range("click_noise_px", o.click_noise_px, 0.0, 5.0);
  check_range("ground_click_frames", o.ground_click_frames, 2, 8);
  check_range("ground_clicks_per_frame", o.ground_clicks_per_frame, 1, 8);
  check_range("surface_candidates", o.surface_candidates, 1000, 1000000);
  check_range("internal_artifacts", o.internal_artifacts, 0, 8);
  if (o.board) {
    const ToyModel m = make_toy_model(o.toy, o.seed);
    const double slab_x = m.slab_max.x() - m.slab_min.x(), slab_z = m.slab_max.z() - m.slab_min.z();
    if (o.board->width() > slab_x || o.board->height() > slab_z) {
      throw InputError(o.board->source, "", "the board (" + std::to_string(o.board->width()) + " x " +
                                                std::to_string(o.board->height()) +
                                                " m) does not fit on the synthetic ground slab (" +
                                                std::to_string(slab_x) + " x " + std::to_string(slab_z) + " m)");
    }
  }
}

// The model-to-world transform: tilt about a seed-chosen, mostly horizontal axis
// (so the up direction really moves), then a seed-chosen translation.
Eigen::Isometry3d make_model_to_world(uint64_t seed, double tilt_deg) {
  SynthRng rng(stream_key(seed, {0x776F726C64}));
  const double phi = 2 * 3.14159265358979323846 * rng.uniform();
  const Eigen::Vector3d axis = Eigen::Vector3d(std::cos(phi), rng.uniform(-0.5, 0.5), std::sin(phi)).normalized();
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(tilt_deg * 3.14159265358979323846 / 180.0, axis).toRotationMatrix();
  // Drawn z, y, x (gcc's order of the former call's arguments; see ring_cameras.cpp).
  const double tz = rng.uniform(-0.3, 0.3), ty = rng.uniform(-0.3, 0.3), tx = rng.uniform(-0.3, 0.3);
  m.translation() = Eigen::Vector3d(tx, ty, tz);
  return m;
}

json matrix_json(const Eigen::Matrix4d& m) {
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(m(r, c));
  return a;
}

json click_json(const Click& c) {
  return {{"frame", c.frame}, {"pixel", json::array({c.pixel.x(), c.pixel.y()})}};
}

void write_json(const fs::path& path, const json& j) {
  std::ofstream out(path, std::ios::binary);
  out << j.dump(1) << "\n";
  if (!out) throw InternalError("cannot write " + path.string());
}

std::string frame_file(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d.png", i);
  return buf;
}

}  // namespace

SynthResult synth_scan(const SynthOptions& o, const fs::path& out_dir) {
  check_options(o);
  ToyModel model;
  std::string name = "synth_" + o.toy + "_s" + std::to_string(o.seed);
  if (o.model_file.empty()) {
    model = make_toy_model(o.toy, o.seed, o.girth);
  } else {
    const ModelPose pose = read_model_pose(o.pose_file);
    auto rigged = std::make_shared<RiggedToy>(make_rigged_toy(read_rigged_model(o.model_file), pose));
    model.kind = pose.skeleton_template;
    model.tree = rigged->tree;
    model.nodes = rigged->nodes;
    model.node_radii = rigged->node_radii;
    model.rigged = rigged;
    name = pose.name;
  }
  const Eigen::Isometry3d model_to_world = make_model_to_world(o.seed, o.tilt_deg);

  // Truth surface samples; they also give the toy's extent.
  const SurfaceSamples samples = sample_surface(model, o.surface_candidates, stream_key(o.seed, {0x53555246}));
  Eigen::Vector3d lo_w = Eigen::Vector3d::Constant(1e9), hi_w = -lo_w;
  double top = 0;
  for (const auto& p : samples.points) {
    const Eigen::Vector3d w = model_to_world * p;
    lo_w = lo_w.cwiseMin(w);
    hi_w = hi_w.cwiseMax(w);
    top = std::max(top, p.y());
  }
  const double margin = 0.004;  // beyond the samples' spacing
  if ((hi_w - lo_w).maxCoeff() + 2 * margin > kVolumeSize) {
    throw InputError("synth options", "tilt_deg", "the tilted toy does not fit the 0.25 m volume");
  }
  const Eigen::Vector3d volume_origin = 0.5 * (lo_w + hi_w) - Eigen::Vector3d::Constant(0.5 * kVolumeSize);

  // Cameras and intrinsics (registered colour: the same camera).
  const std::vector<RingCamera> cams =
      ring_cameras(o.cameras, o.rings, Eigen::Vector3d(0, 0.5 * top, 0), stream_key(o.seed, {0x43414D}));
  Intrinsics K;
  K.width = o.width;
  K.height = o.height;
  K.fx = K.fy = 570.0 * o.width / 640.0;
  K.cx = 0.5 * (o.width - 1);
  K.cy = 0.5 * (o.height - 1);

  fs::create_directories(out_dir / "depth");
  fs::create_directories(out_dir / "color");
  DepthNoiseOptions noise;
  noise.enabled = o.noise;
  noise.sigma_at_half_m = o.depth_sigma_at_half_m;

  const std::vector<ArtifactBlob> blobs =
      choose_artifact_blobs(model, o.internal_artifacts, o.cameras, stream_key(o.seed, {0x424C4F42}));

  std::vector<int> ground_frames;
  for (int k = 0; k < o.ground_click_frames; ++k) ground_frames.push_back(k * o.cameras / o.ground_click_frames);
  std::vector<std::vector<Click>> ground_clicks(cams.size());
  PngEncodeOptions png_options;
  png_options.compression_level = 3;
  std::optional<BoardTexture> board_texture;
  Eigen::Isometry3d board_to_model = Eigen::Isometry3d::Identity();
  if (o.board) {
    board_texture = make_board_texture(*o.board);
    board_to_model = board_on_slab(*o.board);
  }

  tbb::parallel_for(tbb::blocked_range<size_t>(0, cams.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f < r.end(); ++f) {
      RenderedView view = render_depth(model, K, cams[f].camera_to_model);
      inject_artifact_depth(view, blobs, K, cams[f].camera_to_model, static_cast<int>(f));
      if (board_texture) paint_marker_board(view, K, cams[f].camera_to_model, *board_texture, board_to_model);
      const cv::Mat depth = depth_noise(view, noise, stream_key(o.seed, {0x4E4F4953, f}));
      cv::Mat bgr;
      cv::cvtColor(view.color, bgr, cv::COLOR_RGB2BGR);  // encode_png takes BGR
      const fs::path dp = out_dir / "depth" / frame_file(static_cast<int>(f));
      const fs::path cp = out_dir / "color" / frame_file(static_cast<int>(f));
      write_png_file(dp, depth, png_options);
      write_png_file(cp, bgr, png_options);
      // Clicks for every frame (cheap); the planned frames are used first.
      ground_clicks[f] = choose_ground_clicks(view, depth, static_cast<int>(f), o.ground_clicks_per_frame,
                                              o.click_noise_px, stream_key(o.seed, {0x47524E44, f}));
    }
  });

  // scan.json
  json intr = {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}};
  json frames = json::array();
  for (size_t f = 0; f < cams.size(); ++f) {
    frames.push_back({{"depth", "depth/" + frame_file(static_cast<int>(f))},
                      {"color", "color/" + frame_file(static_cast<int>(f))},
                      {"camera_to_world", matrix_json((model_to_world * cams[f].camera_to_model).matrix())},
                      {"time", static_cast<double>(f) / 30.0}});
  }
  json scan = {{"format", "skelseg-scan/1"},
               {"name", name},
               {"depth_scale", 1000.0},
               {"depth_intrinsics", intr},
               {"color_intrinsics", intr},
               {"depth_to_color", matrix_json(Eigen::Matrix4d::Identity())},
               {"frames", frames},
               {"volume",
                {{"origin", json::array({volume_origin.x(), volume_origin.y(), volume_origin.z()})},
                 {"size", kVolumeSize},
                 {"resolution", kVolumeResolution}}}};
  write_json(out_dir / "scan.json", scan);

  // annotations.json
  // Ground clicks from the planned frames; where they see too little ground,
  // from further frames in order, until there are 4+ clicks in 2+ frames.
  json gclicks = json::array();
  int ground_count = 0, ground_frames_used = 0;
  std::vector<int> order = ground_frames;
  for (int f = 0; f < o.cameras; ++f)
    if (std::find(order.begin(), order.end(), f) == order.end()) order.push_back(f);
  for (size_t k = 0; k < order.size(); ++k) {
    const bool planned = k < ground_frames.size();
    if (!planned && ground_count >= 4 && ground_frames_used >= 2) break;
    const auto& clicks = ground_clicks[order[k]];
    ground_frames_used += clicks.empty() ? 0 : 1;
    for (const auto& c : clicks) {
      gclicks.push_back(click_json(c));
      ++ground_count;
    }
  }
  if (ground_count < 4 || ground_frames_used < 2) {
    throw InternalError("synth: too few frames see enough of the ground for the ground clicks");
  }
  const auto node_clicks = choose_node_clicks(model, cams, K, o.click_noise_px, stream_key(o.seed, {0x4E4F4445}));
  json nodes = json::object();
  for (int n = 0; n < model.tree.size(); ++n) {
    json clicks = json::array();
    for (const auto& c : node_clicks[n]) clicks.push_back(click_json(c));
    nodes[model.tree.names[n]] = {{"clicks", clicks}, {"radius", model.node_radii[n]}};
  }
  json ann = {{"format", "skelseg-annotations/1"},
              {"ground", {{"clicks", gclicks}}},
              {"skeleton", {{"template", model.kind}, {"nodes", nodes}}}};
  write_json(out_dir / "annotations.json", ann);

  // truth.json + truth_surface.bin
  Truth t;
  t.toy = model.rigged ? "model" : o.toy;
  t.seed = o.seed;
  t.scan_name = name;
  t.world_to_model = model_to_world.inverse();
  const Eigen::Vector3d up = model_to_world.linear() * Eigen::Vector3d::UnitY();
  t.ground_plane_world << up, -up.dot(model_to_world.translation());
  t.model = model;
  for (const auto& p : model.nodes) t.nodes_world.push_back(model_to_world * p);
  t.bones = model.tree.bones();
  for (size_t b = 0; b < t.bones.size(); ++b) {
    t.bone_names.push_back(model.tree.bone_name(t.bones[b]));
    t.bone_colors.push_back(bone_albedo(static_cast<int>(b)));
  }
  if (model.rigged) {
    t.rig_model = fs::path(o.model_file).filename().string();
    t.rig_pose = name;
  }
  for (size_t i = 0; i < samples.points.size(); ++i) {
    t.surface_points.push_back((model_to_world * samples.points[i]).cast<float>());
    t.surface_labels.push_back(samples.labels[i]);
  }
  write_truth(t, out_dir / "truth.json");

  if (o.board) {
    MarkerBoard placed = *o.board;
    placed.board_to_world = model_to_world * board_to_model;
    std::ofstream board_out(out_dir / "board.json", std::ios::binary);
    board_out << marker_board_json(placed);
    if (!board_out) throw InternalError("cannot write " + (out_dir / "board.json").string());
  }

  return {out_dir, out_dir / "annotations.json", out_dir / "truth.json"};
}

}  // namespace skelseg
