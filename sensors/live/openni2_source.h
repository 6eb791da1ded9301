// A depth camera through OpenNI2 (libopenni2-dev: Kinect v1 / Xtion / Orbbec and .oni recordings).
// Depth comes out in millimetres (DepthFrame.depth, so the run's depth_scale_per_m is 1000), colour
// (when the device has it and it is wanted) as RGB. Stamps are the device's frame timestamps
// mapped to the steady clock (sensors/live/device_clock.h). Debian's OpenCV has no OpenNI2 backend,
// hence the direct use of the OpenNI2 C++ API; no OpenNI type appears in this header.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "sensors/calibration.h"
#include "sensors/live/source.h"

namespace tofslam {

struct OpenNI2Options {
  std::string uri;    // "" = the first device found; a device URI or a .oni file path
  bool color = true;  // also stream colour when the device has a colour sensor
  int width_px = 0;   // requested depth (and colour) mode; 0 = the device's default
  int height_px = 0;
  int fps = 0;
  bool register_depth_to_color = false;  // hardware registration, when the device supports it
  double time_offset_s = 0.0;            // added to every mapped stamp
  std::string Validate() const;
};

// True when tofslam was built with OpenNI2 (TOFSLAM_HAVE_OPENNI2).
bool OpenNI2Available();

class OpenNI2Source : public Source {
 public:
  // Throws std::runtime_error: "openni2: no device found (...)" when there is no device (or the
  // URI cannot be opened), "openni2: tofslam was built without OpenNI2 ..." without the library.
  explicit OpenNI2Source(const OpenNI2Options& options = {});
  ~OpenNI2Source() override;
  OpenNI2Source(const OpenNI2Source&) = delete;
  OpenNI2Source& operator=(const OpenNI2Source&) = delete;

  std::string Name() const override;
  // Waits for the next depth or colour frame (polling every 50 ms for Stop()); false after Stop()
  // or when the device stops delivering (end of a .oni file without looping is not signalled by
  // OpenNI2, so such a replay simply blocks until Stop()).
  bool Next(SourceEvent* event) override;
  void Stop() override;
  bool ProvidesEncoders() const override { return false; }
  bool ProvidesDepth() const override { return true; }
  bool ProvidesColor() const override;

  // Pinhole intrinsics from the streams' fields of view (no distortion), for a live RunConfig.
  CameraIntrinsics DepthIntrinsics() const;
  CameraIntrinsics ColorIntrinsics() const;  // zero size when there is no colour stream

 private:
  struct Impl;  // OpenNI device and streams
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stopped_{false};
};

}  // namespace tofslam
