#include "skelseg/capture/capture_scan.h"

#include <tbb/concurrent_vector.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "skelseg/capture/aruco_board.h"
#include "skelseg/capture/frame_read_ack.h"
#include "skelseg/capture/open_capture_device.h"
#include "skelseg/capture/read_calibration.h"
#include "skelseg/capture/read_marker_board.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/core/log.h"
#include "skelseg/io/write_png_file.h"
#include "skelseg/job/write_outputs.h"

namespace skelseg {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct FrameRecord {
  int index = 0;
  double time = 0;
  BoardPose pose;
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
};

struct Pending {
  cv::Mat image;
  uint64_t timestamp = 0;
  bool valid = false;
};

std::string frame_file(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d.png", i);
  return buf;
}

json intrinsics_json(const Intrinsics& k) {
  json j = {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
  if (k.has_distortion()) j["distortion"] = k.distortion;
  return j;
}

void require_empty_or_absent(const fs::path& dir, bool overwrite) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "exists and is not a folder");
  if (fs::is_empty(dir, ec) || overwrite) return;
  throw InputError(dir.string(), "", "folder is not empty (pass --overwrite to replace it)");
}

void check_size(const Intrinsics& calibrated, const Intrinsics& stream, const fs::path& file, const char* field) {
  if (calibrated.width != stream.width || calibrated.height != stream.height) {
    throw InputError(file.string(), field,
                     "is for " + std::to_string(calibrated.width) + "x" + std::to_string(calibrated.height) +
                         " images, the device's stream is " + std::to_string(stream.width) + "x" +
                         std::to_string(stream.height));
  }
}

// A frame's pixels as an owned image (OpenNI2 reuses its buffers).
cv::Mat copy_frame(const openni::VideoFrameRef& f, int type) {
  const cv::Mat view(f.getHeight(), f.getWidth(), type, const_cast<void*>(f.getData()),
                     static_cast<size_t>(f.getStrideInBytes()));
  return view.clone();
}

}  // namespace

std::filesystem::path recording_calibration_path(const std::filesystem::path& oni) {
  fs::path p = oni;
  return p.replace_extension(".calibration.json");
}

CaptureResult capture_scan(const CaptureOptions& o) {
  // Every input file first: a typo fails before the camera is touched.
  const MarkerBoard board = read_marker_board(o.board);
  const cv::Ptr<cv::aruco::Board> cv_board = aruco_board(board);
  std::optional<Calibration> calibration;
  if (o.calibration) calibration = read_calibration(*o.calibration);
  if (o.max_frames < 1) throw InputError("capture options", "frames", "expected at least 1 frame");
  if (o.min_frames < 1) throw InputError("capture options", "min_frames", "expected at least 1 frame");
  require_empty_or_absent(o.out, o.overwrite);

  const bool registered = !(calibration && calibration->depth);
  std::unique_ptr<CaptureDevice> dev = open_capture_device(o.device, registered);
  Intrinsics color_k = dev->color_intrinsics, depth_k = dev->depth_intrinsics;
  Eigen::Isometry3d depth_to_color = Eigen::Isometry3d::Identity();
  if (calibration) {
    check_size(calibration->color, dev->color_intrinsics, *o.calibration, "/color_intrinsics");
    color_k = calibration->color;
    depth_k = color_k;
    if (calibration->depth) {
      check_size(*calibration->depth, dev->depth_intrinsics, *o.calibration, "/depth_intrinsics");
      depth_k = *calibration->depth;
      depth_to_color = calibration->depth_to_color;
    }
  } else if (!dev->registered) {
    throw InternalError("capture: unregistered depth without a calibration");
  }

  OutputFolder folder(o.out);
  const fs::path staging = folder.staging();
  fs::create_directories(staging / "depth");
  fs::create_directories(staging / "color");
  PngEncodeOptions png_options;
  png_options.compression_level = 1;

  tbb::concurrent_vector<FrameRecord> records;
  tbb::task_group workers;
  auto process = [&](int index, cv::Mat depth, cv::Mat rgb, double time) {
    FrameRecord r;
    r.index = index;
    r.time = time;
    r.pose = estimate_board_pose(rgb, color_k, board, cv_board, o.board_pose);
    if (r.pose.found) {
      r.camera_to_world = board.board_to_world * r.pose.board_to_camera.inverse() * depth_to_color;
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      write_png_file(staging / "depth" / frame_file(index), depth, png_options);
      write_png_file(staging / "color" / frame_file(index), bgr, png_options);
    }
    records.push_back(r);
  };

  openni::Recorder recorder;
  if (o.record_oni) {
    if (recorder.create(o.record_oni->string().c_str()) != openni::STATUS_OK ||
        recorder.attach(dev->depth) != openni::STATUS_OK || recorder.attach(dev->color) != openni::STATUS_OK ||
        recorder.start() != openni::STATUS_OK) {
      throw InputError(o.record_oni->string(), "", std::string("cannot record: ") + openni::OpenNI::getExtendedError());
    }
    // OpenNI2's Recorder::start() only queues the start for its writer thread, and drops
    // every frame that arrives before that thread has taken it: a recording then lacked
    // the first depth frame now and then (seen in 3 of 6 runs once the process ran
    // faster). The streams are not started yet, so no frame can be lost while we wait.
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }

  // Read pairs until max_frames or the end of the stream.
  const std::string device_name = o.device.empty() ? std::string("--device") : o.device;
  if (dev->depth.start() != openni::STATUS_OK || dev->color.start() != openni::STATUS_OK) {
    throw InputError(device_name, "", std::string("the streams do not start: ") + openni::OpenNI::getExtendedError());
  }
  openni::VideoStream* streams[2] = {&dev->depth, &dev->color};
  Pending depth, color;
  int pairs = 0, unpaired = 0, lost = 0, last_depth_index = -1, last_color_index = -1;
  // A device that paces itself by its reader is told of every frame read (frame_read_ack.h).
  const bool acknowledge = dev->device.isPropertySupported(kFrameReadAckProperty);
  int frames_read = 0;
  const int timeout_ms = static_cast<int>(std::lround(o.end_of_stream_s * 1000.0));
  const auto max_dt_us = static_cast<uint64_t>(std::llround(o.max_pair_dt_s * 1e6));
  std::string stop_reason = "frame limit";
  try {
    while (pairs < o.max_frames) {
      // Waiting also tells a manually triggered source (an .oni played at speed -1, a
      // device paced by its reader's pokes) that the reader is ready for the next frame.
      int ready = -1;
      const openni::Status status = openni::OpenNI::waitForAnyStream(streams, 2, &ready, timeout_ms);
      if (status == openni::STATUS_TIME_OUT) {
        stop_reason = "end of stream";
        break;
      }
      if (status != openni::STATUS_OK || ready < 0) {
        stop_reason = std::string("stream error: ") + openni::OpenNI::getExtendedError();
        break;
      }
      openni::VideoFrameRef frame;
      const bool read = streams[ready]->readFrame(&frame) == openni::STATUS_OK && frame.isValid();
      // Acknowledged even when unreadable: the device's frame is gone either way.
      if (acknowledge) dev->device.setProperty(kFrameReadAckProperty, ++frames_read);
      if (!read) continue;
      // A stream only holds its latest frame: gaps in its numbers are frames a slow reader lost.
      int& last = ready == 0 ? last_depth_index : last_color_index;
      if (last >= 0 && frame.getFrameIndex() > last + 1) lost += frame.getFrameIndex() - last - 1;
      last = frame.getFrameIndex();
      Pending& slot = ready == 0 ? depth : color;
      slot.image = copy_frame(frame, ready == 0 ? CV_16UC1 : CV_8UC3);
      slot.timestamp = frame.getTimestamp();
      slot.valid = true;
      if (!depth.valid || !color.valid) continue;
      const uint64_t dt = depth.timestamp > color.timestamp ? depth.timestamp - color.timestamp
                                                            : color.timestamp - depth.timestamp;
      if (dt > max_dt_us) {  // keep the newer one: its partner may still come
        (depth.timestamp < color.timestamp ? depth : color).valid = false;
        ++unpaired;
        continue;
      }
      const int index = pairs++;
      const double time = static_cast<double>(depth.timestamp) * 1e-6;
      workers.run([&process, index, d = depth.image, c = color.image, time] { process(index, d, c, time); });
      depth.valid = color.valid = false;
    }
  } catch (...) {
    workers.wait();
    throw;
  }
  workers.wait();
  if (o.record_oni) {
    recorder.stop();
    recorder.destroy();
    // A recording does not keep the registration mode or a calibration: write the cameras
    // the frames were recorded with beside it, for `--device FILE.oni --calibration`.
    const json calib = {{"format", "skelseg-calibration/1"},
                        {"color_intrinsics", intrinsics_json(color_k)},
                        {"depth_intrinsics", intrinsics_json(depth_k)},
                        {"depth_to_color", json_of(depth_to_color)}};
    write_file_synced(recording_calibration_path(*o.record_oni), calib.dump(1) + "\n");
  }
  const std::string device_uri = dev->uri;
  const double depth_scale = dev->depth_scale;
  const bool recording = dev->is_recording;
  const int recorded_frames = dev->recorded_frames;
  dev.reset();  // the camera is released before the files are finished

  std::vector<FrameRecord> frames(records.begin(), records.end());
  std::sort(frames.begin(), frames.end(), [](const FrameRecord& a, const FrameRecord& b) { return a.index < b.index; });
  CaptureResult result;
  result.frames_read = pairs;
  std::map<std::string, int> reasons;
  json log_frames = json::array(), scan_frames = json::array();
  for (const FrameRecord& r : frames) {
    json entry = {{"index", r.index}, {"time", r.time}, {"kept", r.pose.found}, {"markers", r.pose.markers},
                  {"points", r.pose.points}};
    if (r.pose.found) {
      ++result.frames_kept;
      entry["rms_px"] = r.pose.rms_px;
      scan_frames.push_back({{"depth", "depth/" + frame_file(r.index)},
                             {"color", "color/" + frame_file(r.index)},
                             {"camera_to_world", json_of(r.camera_to_world)},
                             {"time", r.time}});
    } else {
      ++result.frames_dropped;
      entry["why_dropped"] = r.pose.why_not;
      ++reasons[r.pose.why_not];
      log_event(LogLevel::kDebug, "capture_frame_dropped", "frame without the board dropped",
                {{"frame", r.index}, {"time", r.time}, {"why", r.pose.why_not}});
    }
    log_frames.push_back(entry);
  }
  log_info("capture_frames", "captured frames",
           {{"device", device_uri}, {"read", result.frames_read}, {"kept", result.frames_kept},
            {"dropped_without_board", result.frames_dropped}, {"unpaired", unpaired}, {"lost", lost}, {"stopped_by", stop_reason}});
  if (recording && pairs == 0 && recorded_frames > 0) {
    throw InputError(o.device, "", "the recording holds " + std::to_string(recorded_frames) +
                                       " depth frames but OpenNI2's file player delivered none (it drops the "
                                       "frames of streams recorded without their stride and cropping; see README)");
  }
  if (result.frames_kept < o.min_frames) {
    std::string why;
    for (const auto& [reason, count] : reasons) why += (why.empty() ? "" : "; ") + std::to_string(count) + "x " + reason;
    throw InputError(o.device.empty() ? std::string("--device") : o.device, "frames",
                     "only " + std::to_string(result.frames_kept) + " of " + std::to_string(result.frames_read) +
                         " frames show the board " + o.board.string() + " (at least " + std::to_string(o.min_frames) +
                         " needed)" + (why.empty() ? std::string() : ": " + why));
  }

  const std::string name = !o.name.empty() ? o.name : fs::absolute(o.out).lexically_normal().filename().string();
  json scan = {{"format", "skelseg-scan/1"},
               {"name", name.empty() ? std::string("capture") : name},
               {"depth_scale", depth_scale},
               {"depth_intrinsics", intrinsics_json(depth_k)},
               {"color_intrinsics", intrinsics_json(color_k)},
               {"depth_to_color", json_of(depth_to_color)},
               {"frames", scan_frames}};
  json log = {{"format", "skelseg-capture/1"},
              {"device", device_uri},
              {"recording", recording},
              {"board", o.board.string()},
              {"calibration", o.calibration ? json(o.calibration->string()) : json(nullptr)},
              {"frames_read", result.frames_read},
              {"frames_kept", result.frames_kept},
              {"frames_dropped", result.frames_dropped},
              {"unpaired_frames", unpaired},
              {"lost_frames", lost},
              {"stopped_by", stop_reason},
              {"frames", log_frames}};
  folder.write_text("scan.json", scan.dump(1) + "\n");
  folder.write_text("capture.json", log.dump(1) + "\n");
  folder.commit();
  result.scan_dir = folder.final_dir();
  log_info("capture_done", "wrote captured scan", {{"scan", result.scan_dir.string()}, {"frames", result.frames_kept}});
  return result;
}

}  // namespace skelseg
