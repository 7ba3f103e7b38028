// An OpenNI2 driver (OniDriverAPI) that serves a recorded skelseg-scan/1 folder, such
// as `skelseg synth --board FILE` writes, as a live RGB-D camera: a depth stream
// (DEPTH_1_MM) and a colour stream (RGB888) at the scan's resolution, one frame per
// scan frame at SKELSEG_SYNTH_FPS (default 30), frame i's depth and colour raised
// together with the same timestamp (the frame's "time", in microseconds) and index.
// After the last frame the streams go quiet, as a camera that stopped.
//
// Devices: every folder in SKELSEG_SYNTH_SCANS (':'-separated) is announced at
// initialisation with the URI "skelseg-synth:FOLDER"; such a URI is also accepted by
// tryDevice. SKELSEG_SYNTH_SENSORS=depth makes the devices depth-only (no colour
// sensor), for testing the capture's error path. SKELSEG_SYNTH_LOCKSTEP=1 serves the
// next frame pair only when the reader has taken the last, so tests on a loaded machine
// lose no frame; otherwise frames come at SKELSEG_SYNTH_FPS, as a camera. A reader that
// asks whether the device takes frame-read acknowledgements (skelseg capture does:
// src/skelseg/capture/frame_read_ack.h) is paced by them; any other reader by OpenNI2's
// pokes (tryManualTrigger, sent while a reader waits with nothing unread), which can
// count a frame raised just before the poke as read. SKELSEG_SYNTH_LOCKSTEP=ack paces by
// acknowledgements only: a reader that sends none gets the first pair and no more.
// Field of view: 2 atan(w / (2 fx)) horizontally, likewise vertically, so a reader
// that takes the principal point at the image centre recovers the scan's intrinsics.
//
// OpenNI2 loads lib*.so.0 from OpenNI2/Drivers/ beside libOpenNI2.so.0; Debian ships
// the driver header without XnLib, whose XN_NEW/XN_DELETE ONI_EXPORT_DRIVER uses.
#define XN_NEW(type, arg) new type(arg)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <vector>

#include "skelseg/capture/frame_read_ack.h"
#include "skelseg/io/read_image_file.h"

namespace {

constexpr const char* kUriPrefix = "skelseg-synth:";

// A frame image, or an empty Mat when it is missing or bad (as cv::imread did): the frame is
// then not sent, and no exception leaves the driver's thread.
cv::Mat read_or_empty(const std::string& path) {
  try {
    return skelseg::read_image_file(path);
  } catch (const std::exception&) {
    return cv::Mat();
  }
}

struct ScanSource {
  std::string folder;
  int width = 0, height = 0;
  double fx = 0, fy = 0;
  std::vector<std::string> depth, color;  // absolute paths per frame
  std::vector<uint64_t> timestamp_us;
};

bool load_scan(const std::string& folder, ScanSource* out) {
  std::ifstream in(folder + "/scan.json");
  if (!in) return false;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("depth_intrinsics") || !j.contains("frames")) return false;
  ScanSource s;
  s.folder = folder;
  const auto& k = j["depth_intrinsics"];
  s.width = k.value("width", 0);
  s.height = k.value("height", 0);
  s.fx = k.value("fx", 0.0);
  s.fy = k.value("fy", 0.0);
  for (size_t i = 0; i < j["frames"].size(); ++i) {
    const auto& f = j["frames"][i];
    s.depth.push_back(folder + "/" + f.value("depth", std::string()));
    s.color.push_back(folder + "/" + f.value("color", std::string()));
    const double fps = std::getenv("SKELSEG_SYNTH_FPS") ? std::atof(std::getenv("SKELSEG_SYNTH_FPS")) : 30.0;
    const double t = f.contains("time") ? f["time"].get<double>() : i / fps;
    s.timestamp_us.push_back(static_cast<uint64_t>(std::llround(t * 1e6)));
  }
  if (s.width <= 0 || s.height <= 0 || s.fx <= 0 || s.fy <= 0) return false;
  *out = std::move(s);
  return true;
}

bool colour_enabled() {
  const char* s = std::getenv("SKELSEG_SYNTH_SENSORS");
  return !s || std::string(s).find("color") != std::string::npos;
}

class SynthStream : public oni::driver::StreamBase {
 public:
  SynthStream(OniSensorType type, const ScanSource& scan, int fps, std::atomic<long>* raised)
      : type_(type), scan_(scan), fps_(fps), raised_(raised) {}

  OniStatus start() override {
    running_ = true;
    return ONI_STATUS_OK;
  }
  void stop() override { running_ = false; }
  bool running() const { return running_; }

  OniVideoMode mode() const {
    OniVideoMode m;
    m.pixelFormat = type_ == ONI_SENSOR_DEPTH ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
    m.resolutionX = scan_.width;
    m.resolutionY = scan_.height;
    m.fps = fps_;
    return m;
  }

  OniBool isPropertySupported(int id) override {
    return id == ONI_STREAM_PROPERTY_VIDEO_MODE || id == ONI_STREAM_PROPERTY_HORIZONTAL_FOV ||
           id == ONI_STREAM_PROPERTY_VERTICAL_FOV || id == ONI_STREAM_PROPERTY_MIRRORING ||
           id == ONI_STREAM_PROPERTY_STRIDE || id == ONI_STREAM_PROPERTY_CROPPING ||
           (type_ == ONI_SENSOR_DEPTH && (id == ONI_STREAM_PROPERTY_MAX_VALUE || id == ONI_STREAM_PROPERTY_MIN_VALUE));
  }

  OniStatus getProperty(int id, void* data, int* size) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
        return put(mode(), data, size);
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
        return put(static_cast<float>(2.0 * std::atan(0.5 * scan_.width / scan_.fx)), data, size);
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
        return put(static_cast<float>(2.0 * std::atan(0.5 * scan_.height / scan_.fy)), data, size);
      case ONI_STREAM_PROPERTY_MIRRORING:
        return put(static_cast<OniBool>(FALSE), data, size);
      // OpenNI2's recorder stores these with the stream, and Debian's .oni player drops
      // every frame of a stream recorded without them.
      case ONI_STREAM_PROPERTY_STRIDE:
        return put(static_cast<int>(scan_.width * (type_ == ONI_SENSOR_DEPTH ? 2 : 3)), data, size);
      case ONI_STREAM_PROPERTY_CROPPING: {
        OniCropping none{};
        none.enabled = FALSE;
        return put(none, data, size);
      }
      case ONI_STREAM_PROPERTY_MAX_VALUE:
        return put(static_cast<int>(10000), data, size);
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        return put(static_cast<int>(0), data, size);
      default:
        return ONI_STATUS_NOT_SUPPORTED;
    }
  }

  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_STREAM_PROPERTY_VIDEO_MODE && size == sizeof(OniVideoMode)) {
      const auto* m = static_cast<const OniVideoMode*>(data);
      const OniVideoMode ours = mode();
      return m->pixelFormat == ours.pixelFormat && m->resolutionX == ours.resolutionX &&
                     m->resolutionY == ours.resolutionY
                 ? ONI_STATUS_OK
                 : ONI_STATUS_NOT_SUPPORTED;
    }
    if (id == ONI_STREAM_PROPERTY_MIRRORING && size == sizeof(OniBool)) {
      return *static_cast<const OniBool*>(data) ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }

  // Sends one frame of the scan (the image already decoded).
  void send(int index, const cv::Mat& image) {
    OniFrame* frame = getServices().acquireFrame();
    if (!frame) return;
    const int bpp = type_ == ONI_SENSOR_DEPTH ? 2 : 3;
    const size_t bytes = static_cast<size_t>(scan_.width) * scan_.height * bpp;
    if (static_cast<size_t>(frame->dataSize) >= bytes && image.isContinuous() &&
        image.total() * image.elemSize() == bytes) {
      std::memcpy(frame->data, image.data, bytes);
    }
    frame->dataSize = static_cast<int>(bytes);
    frame->sensorType = type_;
    frame->timestamp = scan_.timestamp_us[index];
    frame->frameIndex = index + 1;
    frame->width = scan_.width;
    frame->height = scan_.height;
    frame->videoMode = mode();
    frame->croppingEnabled = FALSE;
    frame->cropOriginX = frame->cropOriginY = 0;
    frame->stride = scan_.width * bpp;
    ++*raised_;  // before raising: a reader that has this frame sees the count include it
    raiseNewFrame(frame);
    getServices().releaseFrame(frame);
  }

 private:
  template <class T>
  static OniStatus put(const T& value, void* data, int* size) {
    if (*size < static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
    std::memcpy(data, &value, sizeof(T));
    *size = sizeof(T);
    return ONI_STATUS_OK;
  }

  OniSensorType type_;
  const ScanSource& scan_;
  int fps_;
  std::atomic<long>* raised_;
  std::atomic<bool> running_{false};
};

class SynthDevice : public oni::driver::DeviceBase {
 public:
  explicit SynthDevice(ScanSource scan) : scan_(std::move(scan)) {
    const char* f = std::getenv("SKELSEG_SYNTH_FPS");
    fps_ = f ? std::max(1, std::atoi(f)) : 30;
    with_color_ = colour_enabled();
    const char* lockstep = std::getenv("SKELSEG_SYNTH_LOCKSTEP");
    acks_only_ = lockstep && std::string(lockstep) == "ack";
    lockstep_ = acks_only_ || (lockstep && std::string(lockstep) == "1");
    depth_mode_ = stream_mode(ONI_PIXEL_FORMAT_DEPTH_1_MM);
    color_mode_ = stream_mode(ONI_PIXEL_FORMAT_RGB888);
    sensors_[0] = {ONI_SENSOR_DEPTH, 1, &depth_mode_};
    sensors_[1] = {ONI_SENSOR_COLOR, 1, &color_mode_};
    player_ = std::thread([this] { play(); });
  }
  ~SynthDevice() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    player_.join();
  }

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_;
    *count = with_color_ ? 2 : 1;
    return ONI_STATUS_OK;
  }

  oni::driver::StreamBase* createStream(OniSensorType type) override {
    if (type != ONI_SENSOR_DEPTH && !(type == ONI_SENSOR_COLOR && with_color_)) return nullptr;
    std::lock_guard<std::mutex> lock(mutex_);
    auto* s = new SynthStream(type, scan_, fps_, &raised_);
    (type == ONI_SENSOR_DEPTH ? depth_ : color_) = s;
    wake_.notify_all();
    return s;
  }

  void destroyStream(oni::driver::StreamBase* stream) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stream == depth_) depth_ = nullptr;
    if (stream == color_) color_ = nullptr;
    delete stream;
  }

  // OpenNI2 pokes the device while a reader waits for frames and none is unread.
  // The poke remembers how many frames had been raised: one that comes before the
  // last frame of a pair was out does not release the next pair.
  OniStatus tryManualTrigger() override {
    poked_at_ = raised_.load();
    wake_.notify_all();
    return ONI_STATUS_OK;
  }

  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode) override { return TRUE; }
  // A reader that asks about acknowledgements is taken at its word: from then on the
  // lockstep waits for them (it asks before it reads the first frame).
  OniBool isPropertySupported(int id) override {
    if (id == skelseg::kFrameReadAckProperty) {
      reader_acks_ = true;
      return TRUE;
    }
    return id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION;
  }
  OniStatus getProperty(int id, void* data, int* size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || *size < static_cast<int>(sizeof(OniImageRegistrationMode)))
      return ONI_STATUS_NOT_SUPPORTED;
    std::memcpy(data, &registration_, sizeof registration_);
    *size = sizeof registration_;
    return ONI_STATUS_OK;
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == skelseg::kFrameReadAckProperty && size == static_cast<int>(sizeof(int))) {
      int read = 0;
      std::memcpy(&read, data, sizeof read);
      frames_read_ = read;
      wake_.notify_all();
      return ONI_STATUS_OK;
    }
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || size != static_cast<int>(sizeof(OniImageRegistrationMode)))
      return ONI_STATUS_NOT_SUPPORTED;
    // The scan's depth is registered to its colour already; either mode serves it as is.
    std::memcpy(&registration_, data, sizeof registration_);
    return ONI_STATUS_OK;
  }

 private:
  OniVideoMode stream_mode(OniPixelFormat format) const {
    OniVideoMode m;
    m.pixelFormat = format;
    m.resolutionX = scan_.width;
    m.resolutionY = scan_.height;
    m.fps = fps_;
    return m;
  }

  // The device's clock: waits until every created stream runs, then serves the scan's
  // frames in order, one per 1/fps (pausing while a stream is stopped).
  void play() {
    std::unique_lock<std::mutex> lock(mutex_);
    size_t next = 0;
    auto due = std::chrono::steady_clock::now();
    while (!quit_ && next < scan_.depth.size()) {
      // A camera's streams start one after the other; frame 0 waits for all of them.
      const bool all = (depth_ || color_) && (!depth_ || depth_->running()) && (!color_ || color_->running());
      if (!all) {
        wake_.wait_for(lock, std::chrono::milliseconds(5));
        due = std::chrono::steady_clock::now();
        continue;
      }
      if (lockstep_) {
        // The next pair only once the reader has taken the last one (it acknowledged
        // every frame raised, or its wait poked us after both frames were out): a slow
        // reader loses nothing.
        auto taken = [this] {
          return (reader_acks_ || acks_only_ ? frames_read_.load() : poked_at_.load()) >= raised_.load();
        };
        if (next > 0 && !wake_.wait_for(lock, std::chrono::milliseconds(10), [&] { return quit_ || taken(); }))
          continue;
        if (quit_) break;
      } else if (wake_.wait_until(lock, due, [this] { return quit_; })) {
        break;
      }
      const int i = static_cast<int>(next++);
      due += std::chrono::microseconds(1000000 / fps_);
      if (depth_) {
        const cv::Mat d = read_or_empty(scan_.depth[i]);
        if (d.type() == CV_16UC1 && d.cols == scan_.width && d.rows == scan_.height) depth_->send(i, d);
      }
      if (color_) {
        const cv::Mat bgr = read_or_empty(scan_.color[i]);  // B,G,R for a colour PNG or JPEG
        if (bgr.type() == CV_8UC3 && bgr.cols == scan_.width && bgr.rows == scan_.height) {
          cv::Mat rgb(bgr.size(), CV_8UC3);
          for (int y = 0; y < bgr.rows; ++y) {
            const auto* s = bgr.ptr<cv::Vec3b>(y);
            auto* t = rgb.ptr<cv::Vec3b>(y);
            for (int x = 0; x < bgr.cols; ++x) t[x] = cv::Vec3b(s[x][2], s[x][1], s[x][0]);
          }
          color_->send(i, rgb);
        }
      }
    }
  }

  ScanSource scan_;
  int fps_ = 30;
  bool with_color_ = true;
  bool lockstep_ = false;
  bool acks_only_ = false;  // SKELSEG_SYNTH_LOCKSTEP=ack
  std::atomic<long> raised_{0}, poked_at_{-1};  // frames raised; raised_ at the last poke
  std::atomic<long> frames_read_{0};            // the reader's last acknowledgement
  std::atomic<bool> reader_acks_{false};        // the reader asked about acknowledgements
  OniVideoMode depth_mode_, color_mode_;
  OniSensorInfo sensors_[2];
  OniImageRegistrationMode registration_ = ONI_IMAGE_REGISTRATION_OFF;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false;
  SynthStream* depth_ = nullptr;
  SynthStream* color_ = nullptr;
  std::thread player_;
};

class SynthDriver : public oni::driver::DriverBase {
 public:
  explicit SynthDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state_changed, void* cookie) override {
    DriverBase::initialize(connected, disconnected, state_changed, cookie);
    if (const char* list = std::getenv("SKELSEG_SYNTH_SCANS")) {
      std::string all(list);
      size_t start = 0;
      while (start <= all.size()) {
        const size_t end = std::min(all.find(':', start), all.size());
        if (end > start) announce(all.substr(start, end - start));
        start = end + 1;
      }
    }
    return ONI_STATUS_OK;
  }

  OniStatus tryDevice(const char* uri) override {
    const std::string u(uri);
    if (u.rfind(kUriPrefix, 0) != 0) return ONI_STATUS_ERROR;
    return announce(u.substr(std::strlen(kUriPrefix))) ? ONI_STATUS_OK : ONI_STATUS_ERROR;
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    for (const auto& s : sources_) {
      if (kUriPrefix + s.folder == uri) return new SynthDevice(s);
    }
    return nullptr;
  }

  void deviceClose(oni::driver::DeviceBase* device) override { delete device; }

  void shutdown() override {}

 private:
  bool announce(const std::string& folder) {
    for (const auto& s : sources_)
      if (s.folder == folder) return true;
    ScanSource scan;
    if (!load_scan(folder, &scan)) return false;
    sources_.push_back(scan);
    infos_.push_back(OniDeviceInfo{});
    OniDeviceInfo& info = infos_.back();
    std::snprintf(info.uri, sizeof info.uri, "%s%s", kUriPrefix, folder.c_str());
    std::snprintf(info.vendor, sizeof info.vendor, "skelseg");
    std::snprintf(info.name, sizeof info.name, "synthetic scan");
    deviceConnected(&info);
    return true;
  }

  std::vector<ScanSource> sources_;
  std::deque<OniDeviceInfo> infos_;  // stable addresses
};

}  // namespace

ONI_EXPORT_DRIVER(SynthDriver)
