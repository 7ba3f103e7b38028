// A device property by which `skelseg capture` acknowledges each frame it has read: the
// total of frames read so far (depth and colour together), as an int, set after every
// readFrame. A device that paces itself by its reader (the project's synthetic OpenNI2
// camera in lockstep, tools/openni2_synth_driver) raises the next frame pair only once
// every frame it raised has been read. OpenNI2's own pacing signal, the poke a waiting
// reader sends (tryManualTrigger), comes after a check for unread frames that is not
// atomic with it: a frame raised in between is counted as read, and a stream holds only
// its latest frame, so the next pair can overwrite it (one lost frame seen under load,
// session 11). The capture sends acknowledgements only to a device that says it supports
// the property (isPropertySupported); a real camera is never sent them.
#pragma once

namespace skelseg {

// 'S' 'K' 0x0001: outside OpenNI2's and the PrimeSense drivers' property ranges.
constexpr int kFrameReadAckProperty = 0x534B0001;

}  // namespace skelseg
