#include "sensors/live/device_clock.h"

#include <algorithm>

namespace tofslam {

double DeviceClockMapper::Map(double device_s, double arrival_s) {
  const double observed = arrival_s - device_s;
  if (!initialized_) {
    initialized_ = true;
    offset_s_ = observed;
  } else {
    const double dt = std::max(0.0, arrival_s - last_arrival_s_);
    offset_s_ = std::min(offset_s_ + drift_per_s_ * dt, observed);
  }
  last_arrival_s_ = arrival_s;
  return device_s + offset_s_;
}

}  // namespace tofslam
