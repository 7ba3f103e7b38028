// Opens an OpenNI2 device (or an .oni recording) for capture: depth and colour
// streams created (not started: the caller attaches its listeners first, so no frame
// goes by unseen), depth registered to colour when asked, and what the device says
// about its cameras.
//
// In : a device URI (empty: the first device OpenNI2 finds; a path ending in .oni or
//      naming an existing file: that recording, played once, one frame each time the reader
//      waits for one: none is dropped), whether
//      depth must be registered to colour by the device (false when a calibration
//      file gives the depth camera's own intrinsics and depth_to_color).
// Out: CaptureDevice: the open device and its streams; the colour stream's
//      intrinsics from its fields of view (fx = w / (2 tan(hfov / 2)), likewise fy;
//      principal point at the image centre; no distortion: OpenNI2 reports none);
//      the depth stream's intrinsics likewise; depth_scale from the depth pixel format
//      (1000 for 1 mm, 10000 for 100 um). Destroying it stops the streams, closes the
//      device (OpenNI2 itself stays initialised for the process: see the .cpp).
// Errors (InputError, exit code 2, naming the device): no device found, the device
//      does not open, it has no colour (or no depth) stream, a stream does not start,
//      depth-to-colour registration is needed but not supported (for a recording,
//      refused before the file is opened).
//      (A stream that does not start is the caller's to report.)
#pragma once

#include <OpenNI.h>

#include <memory>
#include <string>

#include "skelseg/core/camera.h"

namespace skelseg {

struct CaptureDevice {
  openni::Device device;
  openni::VideoStream depth, color;
  std::string uri;           // as opened (the device's own URI when none was given)
  bool is_recording = false;  // an .oni file
  bool registered = false;    // depth registered to colour (by the device or the recording)
  Intrinsics depth_intrinsics, color_intrinsics;
  double depth_scale = 1000.0;
  int recorded_frames = -1;   // a recording's depth frame count (-1: a live device)

  CaptureDevice() = default;
  CaptureDevice(const CaptureDevice&) = delete;
  CaptureDevice& operator=(const CaptureDevice&) = delete;
  ~CaptureDevice();
};

std::unique_ptr<CaptureDevice> open_capture_device(const std::string& uri, bool require_registration);

}  // namespace skelseg
