// Maps a device's own timestamps (e.g. OpenNI2 frame timestamps, microseconds since the device
// started) onto the steady clock of sensors/live/source.h, so that a depth camera, a colour camera
// and encoders on the same robot share one time base.
#pragma once

namespace tofslam {

// One-way clock mapping: stamp = device_s + offset, where offset tracks the smallest observed
// (arrival - device_s). The fastest-delivered frame is assumed to have had zero transport delay,
// so the mapped stamp is never later than the arrival (a frame cannot arrive before it was taken).
// The offset may rise by at most drift_per_s (default 100 ppm, more than a crystal drifts) so a
// device clock running slow is followed too; a delayed frame (USB hiccup) does not move it. One
// mapper serves every stream of a device (depth and colour share the device clock, so their
// relative timing is kept exactly); a lowered offset can move a stamp back by the jitter, so a
// caller that needs strictly increasing stamps per stream enforces it.
class DeviceClockMapper {
 public:
  explicit DeviceClockMapper(double drift_per_s = 1e-4) : drift_per_s_(drift_per_s) {}

  // device_s: the device's stamp in seconds; arrival_s: steady-clock time it was received.
  double Map(double device_s, double arrival_s);

  bool initialized() const { return initialized_; }
  double offset_s() const { return offset_s_; }

 private:
  double drift_per_s_;
  bool initialized_ = false;
  double offset_s_ = 0.0;
  double last_arrival_s_ = 0.0;
};

}  // namespace tofslam
