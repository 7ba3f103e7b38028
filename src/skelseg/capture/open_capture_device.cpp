#include "skelseg/capture/open_capture_device.h"

#include <cmath>
#include <filesystem>
#include <mutex>

#include "skelseg/core/error.h"
#include "skelseg/core/log.h"

namespace skelseg {

namespace {

// OpenNI2 is initialised once per process and never shut down. Shutting down unloads
// the drivers, and a driver may still have a thread running: the .oni player's thread
// sets its own run flag when it first runs, so a device closed before that (a refusal
// right after opening, on a loaded machine) leaves the thread looping; OpenNI2 cancels
// it after 3 s, and its unwinding through the unloaded driver crashed the process
// (SIGSEGV at exit after the refusal's exit code 2 was due). A daemon reuses the one
// initialisation for every capture.
std::mutex g_openni_mutex;
bool g_openni_initialised = false;

const char* kRecordingNeedsCalibration =
    "a recording keeps no registration mode: give --calibration with depth_intrinsics and "
    "depth_to_color (capture --record-oni writes NAME.calibration.json beside NAME.oni)";

std::string openni_reason() {
  const char* e = openni::OpenNI::getExtendedError();
  return e && *e ? std::string(e) : std::string("no reason given");
}

Intrinsics intrinsics_of(const openni::VideoStream& stream) {
  const openni::VideoMode mode = stream.getVideoMode();
  Intrinsics k;
  k.width = mode.getResolutionX();
  k.height = mode.getResolutionY();
  k.fx = 0.5 * k.width / std::tan(0.5 * stream.getHorizontalFieldOfView());
  k.fy = 0.5 * k.height / std::tan(0.5 * stream.getVerticalFieldOfView());
  k.cx = 0.5 * (k.width - 1);
  k.cy = 0.5 * (k.height - 1);
  return k;
}

// The colour stream's resolution for depth too when the device offers it (registration
// maps depth into the colour image), preferring 1 mm depth.
void choose_depth_mode(openni::Device& device, openni::VideoStream& depth, const openni::VideoMode& color) {
  const openni::SensorInfo* info = device.getSensorInfo(openni::SENSOR_DEPTH);
  if (!info) return;
  const auto& modes = info->getSupportedVideoModes();
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < modes.getSize(); ++i) {
      const openni::VideoMode& m = modes[i];
      if (m.getResolutionX() != color.getResolutionX() || m.getResolutionY() != color.getResolutionY()) continue;
      if (pass == 0 && m.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM) continue;
      if (depth.setVideoMode(m) == openni::STATUS_OK) return;
    }
  }
}

}  // namespace

CaptureDevice::~CaptureDevice() {
  depth.stop();
  color.stop();
  if (is_recording) {
    // The .oni player's thread walks its list of streams without a lock, and destroying
    // a stream frees it (a use after free: SIGSEGV as a played capture ended, about 1 run
    // in 20 with jemalloc). Closing the device first stops that thread; the file driver
    // then cannot free its two stream objects (a few hundred bytes per recording played).
    device.close();
    depth.destroy();
    color.destroy();
    return;
  }
  depth.destroy();
  color.destroy();
  device.close();
}

std::unique_ptr<CaptureDevice> open_capture_device(const std::string& uri, bool require_registration) {
  const std::string name = uri.empty() ? std::string("--device") : uri;
  std::error_code ec;
  const bool names_recording =
      !uri.empty() && (std::filesystem::path(uri).extension() == ".oni" || std::filesystem::is_regular_file(uri, ec));
  if (std::filesystem::path(uri).extension() == ".oni" && !std::filesystem::is_regular_file(uri, ec)) {
    throw InputError(name, "", "the recording does not exist");
  }
  // Known before the file is opened: refused without starting its player at all.
  if (names_recording && require_registration) throw InputError(name, "registration", kRecordingNeedsCalibration);
  {
    std::lock_guard<std::mutex> lock(g_openni_mutex);
    if (!g_openni_initialised) {
      if (openni::OpenNI::initialize() != openni::STATUS_OK) {
        throw InternalError("OpenNI2 does not initialise: " + openni_reason());
      }
      g_openni_initialised = true;
    }
  }
  auto dev = std::make_unique<CaptureDevice>();

  if (uri.empty()) {
    openni::Array<openni::DeviceInfo> devices;
    openni::OpenNI::enumerateDevices(&devices);
    if (devices.getSize() == 0) {
      throw InputError(name, "", "no OpenNI2 device found: is the camera plugged in (and its driver in "
                                 "OpenNI2/Drivers/ beside libOpenNI2.so.0)? Name a device URI or an .oni file with --device");
    }
    dev->uri = devices[0].getUri();
  } else {
    dev->uri = uri;
  }
  if (dev->device.open(dev->uri.c_str()) != openni::STATUS_OK) {
    throw InputError(name, "", "the OpenNI2 device does not open: " + openni_reason());
  }
  dev->is_recording = dev->device.isFile();
  if (dev->is_recording) {
    openni::PlaybackControl* playback = dev->device.getPlaybackControl();
    if (playback) {
      playback->setRepeatEnabled(false);  // played once; its end ends the capture
      // Manual speed: the player sends a frame each time the reader waits for one, so a
      // recording is read whole (and as fast as the reader goes), never dropping frames.
      playback->setSpeed(-1.0f);
    }
  }
  if (!dev->device.hasSensor(openni::SENSOR_DEPTH)) throw InputError(name, "depth", "the device has no depth stream");
  if (!dev->device.hasSensor(openni::SENSOR_COLOR)) {
    throw InputError(name, "color", "the device has no colour stream: capture finds the marker board in colour frames");
  }
  if (dev->depth.create(dev->device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
    throw InputError(name, "depth", "the depth stream does not open: " + openni_reason());
  }
  if (dev->color.create(dev->device, openni::SENSOR_COLOR) != openni::STATUS_OK) {
    throw InputError(name, "color", "the colour stream does not open: " + openni_reason());
  }
  openni::VideoMode color_mode = dev->color.getVideoMode();
  if (!dev->is_recording) {
    color_mode.setPixelFormat(openni::PIXEL_FORMAT_RGB888);
    dev->color.setVideoMode(color_mode);
    color_mode = dev->color.getVideoMode();
    choose_depth_mode(dev->device, dev->depth, color_mode);
  }
  if (color_mode.getPixelFormat() != openni::PIXEL_FORMAT_RGB888) {
    throw InputError(name, "color", "the colour stream is not 8-bit RGB (pixel format " +
                                        std::to_string(static_cast<int>(color_mode.getPixelFormat())) + ")");
  }
  const openni::PixelFormat depth_format = dev->depth.getVideoMode().getPixelFormat();
  if (depth_format == openni::PIXEL_FORMAT_DEPTH_1_MM) {
    dev->depth_scale = 1000.0;
  } else if (depth_format == openni::PIXEL_FORMAT_DEPTH_100_UM) {
    dev->depth_scale = 10000.0;
  } else {
    throw InputError(name, "depth", "the depth stream's pixel format (" + std::to_string(static_cast<int>(depth_format)) +
                                        ") is neither 1 mm nor 100 um");
  }

  if (require_registration) {
    if (!dev->is_recording &&
        dev->device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
      dev->device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    }
    dev->registered = dev->device.getImageRegistrationMode() == openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR;
    if (!dev->registered) {
      throw InputError(name, "registration",
                       dev->is_recording
                           ? kRecordingNeedsCalibration
                           : "the device cannot register depth to colour: give --calibration with "
                             "depth_intrinsics and depth_to_color");
    }
  }
  dev->device.setDepthColorSyncEnabled(true);  // best effort: pairs are matched by timestamp anyway
  dev->color_intrinsics = intrinsics_of(dev->color);
  dev->depth_intrinsics = dev->registered ? dev->color_intrinsics : intrinsics_of(dev->depth);
  if (dev->is_recording && dev->device.getPlaybackControl()) {
    dev->recorded_frames = dev->device.getPlaybackControl()->getNumberOfFrames(dev->depth);
  }
  log_info("capture_device", "opened OpenNI2 device",
           {{"uri", dev->uri}, {"recording", dev->is_recording}, {"registered", dev->registered},
            {"width", dev->color_intrinsics.width}, {"height", dev->color_intrinsics.height},
            {"fx", dev->color_intrinsics.fx}, {"fy", dev->color_intrinsics.fy}, {"depth_scale", dev->depth_scale}});
  return dev;
}

}  // namespace skelseg
