// Live capture, tested for real without a camera: `skelseg synth --board` prints a
// ChArUco board on the ground slab, the project's OpenNI2 driver (libSkelsegSynth.so.0)
// serves that scan as a 640x480 depth + colour camera, and `skelseg capture` records it
// through OpenNI2. Judged against the generator's truth: every recovered camera pose
// within 2 mm and 0.5 degree, and the captured scan fuses to the generator's surface.
// Errors: no device, no colour stream, a bad board file, too few frames with the
// board: each a clear message and exit code 2. OpenNI2 runs from a private copy of
// libOpenNI2.so.0 with its own OpenNI2/Drivers/ folder (LD_LIBRARY_PATH), so the
// system's OpenNI2 setup is never touched.
#include <gtest/gtest.h>

#include <algorithm>

#include <unistd.h>

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "skelseg/capture/read_marker_board.h"
#include "skelseg/core/error.h"
#include "skelseg/fusion/fuse_tsdf.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

constexpr const char* kBoard = R"({"format": "skelseg-board/1", "type": "charuco", "dictionary": "DICT_4X4_50",
  "squares_x": 7, "squares_y": 7, "square_length": 0.05, "marker_length": 0.037})";

// The synthetic scan with the board, made once per build of this test and shared by its
// processes (ctest runs every test in its own): a folder keyed by this executable's path
// and modification time, renamed into place whole, so a reader never sees half of it.
fs::path shared_synth_scan(const fs::path& board_file) {
  const fs::path exe = fs::canonical("/proc/self/exe");
  const std::string key = std::to_string(std::hash<std::string>()(exe.string()) % 1000000007);
  const std::string stamp = std::to_string(fs::last_write_time(exe).time_since_epoch().count());
  const fs::path base = fs::temp_directory_path() / "skelseg-tests";
  const fs::path dir = base / ("capture-synth-" + key + "-" + stamp);
  if (fs::exists(dir / "board.json")) return dir;
  std::error_code ec;
  // This test's older builds go; this build's own folders stay, including another
  // process's staging folder (ctest -j2 runs two of these at once: removing it mid-write
  // made that process's suite set-up fail, which ctest reports as skipped).
  const std::string this_build = "capture-synth-" + key + "-" + stamp;
  for (const auto& entry : fs::directory_iterator(base, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("capture-synth-" + key + "-", 0) == 0 && name.rfind(this_build, 0) != 0)
      fs::remove_all(entry.path(), ec);
  }
  SynthOptions options;
  options.cameras = 24;
  options.rings = 2;
  options.surface_candidates = 1000;  // the tests measure against the primitives, not the samples
  options.board = read_marker_board(board_file);
  const fs::path staging = base / ("capture-synth-" + key + "-" + stamp + ".tmp-" + std::to_string(::getpid()));
  synth_scan(options, staging);
  fs::rename(staging, dir, ec);  // another process may have won the race: then use its folder
  if (ec) fs::remove_all(staging, ec);
  return dir;
}

class CaptureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("capture");
    write_text(*dir_ / "board.json", kBoard);
    fs::create_directory_symlink(shared_synth_scan(*dir_ / "board.json"), *dir_ / "synth");
    // A private OpenNI2: the library, and beside it OpenNI2/Drivers/ with our driver and
    // Debian's file driver (for .oni playback).
    const fs::path ni = *dir_ / "openni2";
    fs::create_directories(ni / "OpenNI2" / "Drivers");
    fs::copy_file(fs::canonical(SKELSEG_OPENNI2_LIBRARY), ni / "libOpenNI2.so.0");
    fs::copy_file(SKELSEG_SYNTH_DRIVER, ni / "OpenNI2" / "Drivers" / "libSkelsegSynth.so.0");
    const fs::path oni_file = fs::canonical(SKELSEG_OPENNI2_LIBRARY).parent_path() / "OpenNI2/Drivers/libOniFile.so.0";
    if (fs::exists(oni_file)) fs::copy_file(oni_file, ni / "OpenNI2" / "Drivers" / "libOniFile.so.0");
  }
  static void TearDownTestSuite() { dir_.reset(); }

  // Runs skelseg under the private OpenNI2; `env` adds variables ("A=b C=d").
  static CommandResult run_with_openni(const std::string& env, const std::vector<std::string>& args) {
    std::string cmd = "env LD_LIBRARY_PATH='" + (*dir_ / "openni2").string() + "' SKELSEG_SYNTH_LOCKSTEP=1 " + env + " '" +
                      skelseg_binary().string() + "'";
    for (const auto& a : args) cmd += " '" + a + "'";
    const bool timeout_given = std::find(args.begin(), args.end(), "--stream-timeout") != args.end();
    if ((args[0] == "capture" || args[0] == "run") && !timeout_given) cmd += " --stream-timeout 1";
    return run_shell(cmd + " 2>&1");
  }
  static std::string synth_uri() { return "skelseg-synth:" + (*dir_ / "synth").string(); }
  static std::string scans_env() { return "SKELSEG_SYNTH_SCANS='" + (*dir_ / "synth").string() + "'"; }

  // Frames a capture's reader lost or could not pair, by its own log (capture.json).
  static size_t reader_losses(const fs::path& capture) {
    const nlohmann::json log = nlohmann::json::parse(read_text(capture / "capture.json"));
    return log.at("lost_frames").get<size_t>() + log.at("unpaired_frames").get<size_t>();
  }

  // Runs a capture into `out`, again (at most three times) while its log says the reader
  // lost a frame. Only for an .oni played back by OpenNI2's own player, whose pacing by
  // pokes (one frame each time the reader waits) we cannot see into: the live capture of the
  // synthetic camera is paced by the reader's acknowledgements (capture/frame_read_ack.h)
  // and must lose nothing. Its poke pacing lost one frame once under heavy load (live 23
  // frames, playback 24; session 11), which is why the acknowledgements exist. A retry
  // first removes what the lossy run wrote: `out` and `also` (a capture refuses to
  // overwrite). Returns the last result.
  static CommandResult capture_without_losses(const fs::path& out, const std::vector<fs::path>& also,
                                              const std::function<CommandResult()>& run) {
    CommandResult r;
    for (int attempt = 1; attempt <= 3; ++attempt) {
      if (attempt > 1) {
        fs::remove_all(out);
        for (const fs::path& p : also) fs::remove_all(p);
      }
      r = run();
      if (r.exit_code != 0 || !fs::exists(out / "capture.json") || reader_losses(out) == 0) return r;
      std::printf("capture into %s: the reader lost %zu frame(s) under load (attempt %d)\n", out.string().c_str(),
                  reader_losses(out), attempt);
    }
    return r;
  }

  // One capture of the synthetic camera shared by the tests that judge it.
  static const fs::path& captured() {
    static const fs::path out = [] {
      const fs::path o = *dir_ / "captured";
      // Every frame the camera has, then stop: on a loaded machine the 1 s without a frame
      // the other captures here stop at could end this one a frame early while the recorder
      // still took that frame (live 23 frames, playback 24, seen at load 13-16).
      const std::string frames = std::to_string(read_scan(*dir_ / "synth").frames.size());
      const CommandResult r =
          run_with_openni(scans_env(), {"capture", "--device", synth_uri(), "--out", o.string(), "--board",
                                        (*dir_ / "synth" / "board.json").string(), "--record-oni",
                                        (*dir_ / "capture.oni").string(), "--frames", frames, "--stream-timeout", "60"});
      EXPECT_EQ(r.exit_code, 0) << r.output;
      if (fs::exists(o / "capture.json")) {
        EXPECT_EQ(reader_losses(o), 0u) << "the live capture is paced by acknowledgements: nothing may be lost";
      }
      return o;
    }();
    return out;
  }

  // Annotations in world terms (the board's frame), as a rig with a fixed toy stand would
  // give them before any frame exists: the ground plane and the nodes' positions.
  static void write_world_annotations(const fs::path& file) {
    const Truth truth = read_truth(*dir_ / "synth" / "truth.json");
    nlohmann::json nodes = nlohmann::json::object();
    for (size_t n = 0; n < truth.nodes_world.size(); ++n) {
      const Eigen::Vector3d& p = truth.nodes_world[n];
      nodes[truth.model.tree.names[n]] = {{"position", {p.x(), p.y(), p.z()}}, {"radius", truth.model.node_radii[n]}};
    }
    const Eigen::Vector4d& g = truth.ground_plane_world;
    write_text(file, nlohmann::json({{"format", "skelseg-annotations/1"},
                                     {"ground", {{"plane", {g[0], g[1], g[2], g[3]}}}},
                                     {"skeleton", {{"template", "humanoid"}, {"nodes", nodes}}}})
                         .dump());
  }

  static std::unique_ptr<ScratchDir> dir_;
};
std::unique_ptr<ScratchDir> CaptureTest::dir_;

double rotation_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / 3.14159265358979323846;
}

TEST_F(CaptureTest, PosesFromTheBoardMatchTheGeneratorsTruth) {
  const Scan truth = read_scan(*dir_ / "synth");
  const Scan cap = read_scan(captured());
  // The device's intrinsics (from its fields of view) are the generator's.
  EXPECT_NEAR(cap.depth_intrinsics.fx, truth.depth_intrinsics.fx, 1e-3);
  EXPECT_NEAR(cap.depth_intrinsics.cy, truth.depth_intrinsics.cy, 1e-9);
  EXPECT_EQ(cap.depth_intrinsics.width, 640);
  // Every frame shows the board, and the camera in lockstep loses none.
  ASSERT_EQ(cap.frames.size(), truth.frames.size());
  std::map<long, const ScanFrame*> by_time;
  for (const auto& f : truth.frames) by_time[std::lround(f.time * 30)] = &f;
  double worst_mm = 0, worst_deg = 0;
  for (const auto& f : cap.frames) {
    const auto it = by_time.find(std::lround(f.time * 30));
    ASSERT_NE(it, by_time.end()) << "captured frame at t=" << f.time << " has no source frame";
    ASSERT_NEAR(f.time, it->second->time, 1e-5);
    worst_mm = std::max(worst_mm, 1000 * (f.camera_to_world.translation() - it->second->camera_to_world.translation()).norm());
    worst_deg = std::max(worst_deg, rotation_deg(f.camera_to_world, it->second->camera_to_world));
  }
  EXPECT_LT(worst_mm, 2.0);
  EXPECT_LT(worst_deg, 0.5);
  std::printf("capture: %zu of %zu frames, worst pose error %.3f mm, %.3f deg\n", cap.frames.size(),
              truth.frames.size(), worst_mm, worst_deg);
  const nlohmann::json log = nlohmann::json::parse(read_text(captured() / "capture.json"));
  EXPECT_EQ(log["format"], "skelseg-capture/1");
  EXPECT_EQ(log["frames_dropped"], 0);
  EXPECT_EQ(log["frames_kept"].get<size_t>(), cap.frames.size());
}

// The capture acknowledges every frame it reads (capture/frame_read_ack.h): with the
// synthetic camera paced by acknowledgements alone, a capture that sent none would get
// the first pair and then wait out its stream timeout.
TEST_F(CaptureTest, CaptureAcknowledgesEveryFrameItReads) {
  const size_t frames = read_scan(*dir_ / "synth").frames.size();
  const fs::path out = *dir_ / "acknowledged";
  const CommandResult r = run_with_openni(
      scans_env() + " SKELSEG_SYNTH_LOCKSTEP=ack",
      {"capture", "--device", synth_uri(), "--out", out.string(), "--board", (*dir_ / "synth" / "board.json").string(),
       "--frames", std::to_string(frames), "--stream-timeout", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json log = nlohmann::json::parse(read_text(out / "capture.json"));
  EXPECT_EQ(log.at("frames_read").get<size_t>(), frames) << log.dump(1);
  EXPECT_EQ(log.at("lost_frames").get<size_t>(), 0u);
  EXPECT_EQ(log.at("unpaired_frames").get<size_t>(), 0u);
  EXPECT_EQ(read_scan(out).frames.size(), frames);
}

TEST_F(CaptureTest, CapturedScanFusesToTheGeneratorsSurface) {
  const Scan truth = read_scan(*dir_ / "synth");
  const Scan cap = read_scan(captured());
  const Truth surface = read_truth(*dir_ / "synth" / "truth.json");
  ASSERT_TRUE(truth.volume.has_value());
  VolumeGrid grid;  // the generator's cube at 64^3, to keep the test quick
  grid.grid_to_world.translation() = truth.volume->origin;
  grid.dims = Eigen::Vector3i(64, 64, 64);
  grid.voxel_size = truth.volume->size / 64;
  FuseOptions options;
  options.integrate_color = false;
  const TsdfVolume a = fuse_tsdf(truth, grid, options);
  const TsdfVolume b = fuse_tsdf(cap, grid, options);
  size_t near = 0, both = 0;
  double sum = 0;
  for (size_t v = 0; v < grid.count(); ++v) {
    if (a.weight[v] <= 0 || std::abs(a.tsdf[v]) > 0.5 * a.truncation) continue;
    ++near;
    if (b.weight[v] <= 0) continue;
    ++both;
    sum += std::abs(a.tsdf[v] - b.tsdf[v]);
  }
  ASSERT_GT(near, 5000u);
  EXPECT_GT(both, 0.99 * near);  // the captured scan sees the same surface
  const double mean_mm = 1000 * sum / both;
  EXPECT_LT(mean_mm, 1.0) << "mean |tsdf difference| near the surface (a quarter voxel)";
  // And both zero level sets lie as close to the true surface (toy or slab): the capture's
  // within 0.3 mm of the generator's own.
  auto surface_error_mm = [&](const TsdfVolume& t) {
    double err = 0;
    size_t n = 0;
    for (int k = 0; k < grid.dims.z(); ++k)
      for (int j = 0; j < grid.dims.y(); ++j)
        for (int i = 0; i < grid.dims.x(); ++i) {
          const size_t v = grid.index(i, j, k);
          if (t.weight[v] <= 0 || std::abs(t.tsdf[v]) > 0.25 * grid.voxel_size) continue;
          const Eigen::Vector3d p = grid.voxel_center_world(i, j, k);
          const double truth_distance =
              std::min(std::abs(surface.distance_to_surface(p)), std::abs(surface.distance_to_slab(p)));
          err += std::abs(truth_distance - std::abs(t.tsdf[v]));
          ++n;
        }
    return 1000 * err / n;
  };
  const double gen_mm = surface_error_mm(a), cap_mm = surface_error_mm(b);
  EXPECT_LT(cap_mm, gen_mm + 0.3);
  std::printf("fusion: %zu surface voxels, mean |tsdf difference| %.3f mm; distance to the true surface %.3f mm "
              "(generator's scan %.3f mm)\n", near, mean_mm, cap_mm, gen_mm);
}

TEST_F(CaptureTest, RunTakesACaptureSourceAndRunsThePipelineOnTheRecording) {
  // A coarse volume keeps the pipeline quick; the judging of its output is other tests' job.
  write_text(*dir_ / "small.json", R"({"format": "skelseg-config/1", "fusion": {"volume": {"resolution": 64}}})");
  write_world_annotations(*dir_ / "world_annotations.json");
  const fs::path rec = *dir_ / "run-capture";
  const fs::path out = *dir_ / "run-out";
  const CommandResult r = run_with_openni(
      scans_env(), {"run", "--capture", synth_uri(), "--capture-out", rec.string(), "--board",
                    (*dir_ / "synth" / "board.json").string(), "--annotations",
                    (*dir_ / "world_annotations.json").string(), "--out", out.string(), "--config",
                    (*dir_ / "small.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_scan(rec).frames.size(), 24u);  // the recording is kept for batch reruns
  const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  EXPECT_EQ(report["format"], "skelseg-report/1");
  EXPECT_TRUE(fs::exists(out / (report["name"].get<std::string>() + ".glb")));
}

TEST_F(CaptureTest, OniRecordingGivesTheSameScanThroughTheSameCodePath) {
  captured();
  const fs::path oni = *dir_ / "capture.oni";
  ASSERT_TRUE(fs::exists(oni));
  EXPECT_GT(fs::file_size(oni), 1000000u);
  ASSERT_TRUE(fs::exists(*dir_ / "capture.calibration.json"));
  // Without the calibration the recording's registration is unknown: a clear refusal.
  const CommandResult refused = run_with_openni("", {"capture", "--device", oni.string(), "--out",
                                                     (*dir_ / "from-oni").string(), "--board",
                                                     (*dir_ / "synth" / "board.json").string()});
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("calibration"), std::string::npos) << refused.output;
  const CommandResult r = capture_without_losses(*dir_ / "from-oni", {}, [&] {
    return run_with_openni("", {"capture", "--device", oni.string(), "--out", (*dir_ / "from-oni").string(),
                                "--board", (*dir_ / "synth" / "board.json").string(), "--calibration",
                                (*dir_ / "capture.calibration.json").string(), "--frames",
                                std::to_string(read_scan(*dir_ / "synth").frames.size()), "--stream-timeout", "60"});
  });
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The played-back scan is the live one: same images, same poses, frame for frame.
  const Scan live = read_scan(captured());
  const Scan played = read_scan(*dir_ / "from-oni");
  ASSERT_EQ(played.frames.size(), live.frames.size());
  std::map<long, const ScanFrame*> live_by_time;
  for (const auto& f : live.frames) live_by_time[std::lround(f.time * 30)] = &f;
  size_t matched = 0;
  for (const auto& f : played.frames) {
    const auto it = live_by_time.find(std::lround(f.time * 30));
    if (it == live_by_time.end()) continue;
    ++matched;
    EXPECT_LT((f.camera_to_world.matrix() - it->second->camera_to_world.matrix()).norm(), 1e-9);
    EXPECT_EQ(read_text(f.depth), read_text(it->second->depth));
  }
  EXPECT_EQ(matched, live.frames.size());
  EXPECT_EQ(played.depth_intrinsics.fx, live.depth_intrinsics.fx);
}

// Refusals after the recording is open close its player before it has run (seen: a
// SIGSEGV at exit under load, when OpenNI2 was shut down with the player's thread still
// being cancelled). Repeated, as the crash needed the player's thread to start late.
TEST_F(CaptureTest, RecordingWithACalibrationOfAnotherSizeIsExitCode2) {
  captured();
  nlohmann::json calibration = nlohmann::json::parse(read_text(*dir_ / "capture.calibration.json"));
  calibration["color_intrinsics"]["width"] = 320;
  write_text(*dir_ / "other-size.calibration.json", calibration.dump());
  for (int attempt = 0; attempt < 3; ++attempt) {
    const CommandResult r = run_with_openni(
        "", {"capture", "--device", (*dir_ / "capture.oni").string(), "--out", (*dir_ / "other-size").string(),
             "--board", (*dir_ / "synth" / "board.json").string(), "--calibration",
             (*dir_ / "other-size.calibration.json").string()});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("other-size.calibration.json:/color_intrinsics: is for 320x480 images"), std::string::npos)
        << r.output;
  }
  EXPECT_FALSE(fs::exists(*dir_ / "other-size"));
}

TEST_F(CaptureTest, NoDeviceIsExitCode2) {
  const CommandResult r = run_with_openni("", {"capture", "--out", (*dir_ / "none").string(), "--board",
                                               (*dir_ / "board.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no OpenNI2 device found"), std::string::npos) << r.output;
  const CommandResult named = run_with_openni("", {"capture", "--device", "skelseg-synth:/no/such/scan", "--out",
                                                   (*dir_ / "none").string(), "--board", (*dir_ / "board.json").string()});
  EXPECT_EQ(named.exit_code, 2) << named.output;
  EXPECT_NE(named.output.find("does not open"), std::string::npos) << named.output;
  EXPECT_FALSE(fs::exists(*dir_ / "none"));
}

TEST_F(CaptureTest, DeviceWithoutColourIsExitCode2) {
  const CommandResult r = run_with_openni(scans_env() + " SKELSEG_SYNTH_SENSORS=depth",
                                          {"capture", "--out", (*dir_ / "nocolour").string(), "--board",
                                           (*dir_ / "board.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no colour stream"), std::string::npos) << r.output;
}

TEST_F(CaptureTest, BoardFileThatDoesNotParseIsExitCode2) {
  write_text(*dir_ / "broken.json", R"({"format": "skelseg-board/1", "type": "charuco",)");
  const CommandResult r = run_with_openni(scans_env(), {"capture", "--out", (*dir_ / "broken").string(), "--board",
                                                        (*dir_ / "broken.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("broken.json"), std::string::npos) << r.output;
  // Fields are checked and named too, before any device is opened.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"format": "skelseg-board/1", "type": "charuco", "dictionary": "DICT_4X4_50", "squares_x": 7,
           "squares_y": 7, "square_length": 0.05, "marker_length": 0.06})", "/marker_length"},
      {R"({"format": "skelseg-board/1", "type": "charuco", "dictionary": "DICT_9X9_50", "squares_x": 7,
           "squares_y": 7, "square_length": 0.05, "marker_length": 0.03})", "/dictionary"},
      {R"({"format": "skelseg-board/1", "type": "charuco", "dictionary": "DICT_4X4_50", "squares_x": 7,
           "squares_y": 7, "square_length": 0.05, "marker_length": 0.03, "marker_lenght": 1})", "marker_lenght"},
      {R"({"format": "skelseg-board/1", "type": "hexagons"})", "/type"},
      {R"({"format": "skelseg-board/1", "type": "charuco", "dictionary": "DICT_4X4_50", "squares_x": 11,
           "squares_y": 11, "square_length": 0.05, "marker_length": 0.03})", "/dictionary"}};  // 60 ids > 50
  for (const auto& [text, field] : bad) {
    write_text(*dir_ / "bad_board.json", text);
    EXPECT_NE(error_of([&] { read_marker_board(*dir_ / "bad_board.json"); }).find(field), std::string::npos) << text;
  }
}

TEST_F(CaptureTest, TooFewFramesWithTheBoardIsExitCode2) {
  // The same camera, but the board file describes a board that is not there.
  write_text(*dir_ / "other_board.json", R"({"format": "skelseg-board/1", "type": "charuco", "dictionary": "DICT_6X6_50",
    "squares_x": 5, "squares_y": 5, "square_length": 0.05, "marker_length": 0.037})");
  const CommandResult r = run_with_openni(scans_env(), {"capture", "--out", (*dir_ / "fewframes").string(), "--board",
                                                        (*dir_ / "other_board.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("only 0 of 24 frames show the board"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(*dir_ / "fewframes"));
}

}  // namespace

// Issue 7 item 3, the spool half: a skelsegd job manifest naming a capture source instead
// of a scan is recorded through the device, then run; the recording is kept.
TEST_F(CaptureTest, SpoolJobTakesACaptureSource) {
  write_text(*dir_ / "small.json", R"({"format": "skelseg-config/1", "fusion": {"volume": {"resolution": 64}}})");
  write_world_annotations(*dir_ / "spool_annotations.json");
  const fs::path spool = *dir_ / "spool";
  fs::create_directories(spool / "incoming");
  const nlohmann::json manifest = {
      {"format", "skelseg-job/1"},
      {"capture", {{"device", synth_uri()}, {"board", (*dir_ / "synth" / "board.json").string()},
                   {"out", (*dir_ / "spool-capture").string()}}},
      {"annotations", (*dir_ / "spool_annotations.json").string()},
      {"config", (*dir_ / "small.json").string()},
      {"out", (*dir_ / "spool-out").string()}};
  write_text(spool / "incoming" / "bear.json", manifest.dump());
  const fs::path skelsegd = skelseg_binary().parent_path() / "skelsegd";
  const std::string cmd = "env LD_LIBRARY_PATH='" + (*dir_ / "openni2").string() + "' SKELSEG_SYNTH_LOCKSTEP=1 " +
                          scans_env() + " '" + skelsegd.string() + "' --spool '" + spool.string() +
                          "' --workers 1 & pid=$!; for i in $(seq 1200); do [ -e '" + (spool / "done" / "bear").string() +
                          "/report.json' ] || [ -e '" + (spool / "failed" / "bear").string() +
                          "/error.json' ] && break; sleep 0.1; done; kill -TERM $pid; wait $pid";
  const CommandResult r = run_shell(cmd + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(spool / "done" / "bear" / "report.json"))
      << r.output << (fs::exists(spool / "failed" / "bear" / "error.json") ? read_text(spool / "failed" / "bear" / "error.json") : "");
  EXPECT_EQ(read_scan(*dir_ / "spool-capture").frames.size(), 24u);
  EXPECT_TRUE(fs::exists(*dir_ / "spool-out" / "report.json"));
}
