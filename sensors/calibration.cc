#include "sensors/calibration.h"

#include <cmath>
#include <cstdio>

namespace tofslam {

std::string CameraIntrinsics::Validate() const {
  if (width_px <= 0 || height_px <= 0) return "width_px and height_px must be positive";
  if (width_px > kMaxImageSidePx || height_px > kMaxImageSidePx) {
    return "width_px and height_px must be at most " + std::to_string(kMaxImageSidePx);
  }
  if (!(fx_px > 0) || !(fy_px > 0) || !std::isfinite(fx_px) || !std::isfinite(fy_px)) {
    return "fx_px and fy_px must be positive and finite";
  }
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px)) return "cx_px and cy_px must be finite";
  // Physically plausible pinhole cameras only: libapriltag asserts inside its SVD for focal
  // lengths of 1e5 px or 1e-200 px, and ICP rejects every frame of a camera with fx = 1e-3.
  const double kMinFovRad = kMinFovDeg * M_PI / 180.0, kMaxFovRad = kMaxFovDeg * M_PI / 180.0;
  const double hfov = HorizontalFovRad(), vfov = VerticalFovRad();
  if (hfov < kMinFovRad || hfov > kMaxFovRad || vfov < kMinFovRad || vfov > kMaxFovRad) {
    char buf[200];
    std::snprintf(buf, sizeof(buf),
                  "fx_px %.6g and fy_px %.6g give a field of view of %.3g x %.3g deg, outside "
                  "[%.0f, %.0f] deg",
                  fx_px, fy_px, hfov * 180.0 / M_PI, vfov * 180.0 / M_PI, kMinFovDeg, kMaxFovDeg);
    return buf;
  }
  if (cx_px < 0 || cx_px > width_px || cy_px < 0 || cy_px > height_px) {
    return "cx_px and cy_px must lie inside the image (0..width_px, 0..height_px)";
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) return "distortion coefficients must be finite";
  }
  return "";
}

bool CameraIntrinsics::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

double CameraIntrinsics::HorizontalFovRad() const {
  return 2.0 * std::atan2(0.5 * width_px, fx_px);
}
double CameraIntrinsics::VerticalFovRad() const { return 2.0 * std::atan2(0.5 * height_px, fy_px); }

CameraIntrinsics CameraIntrinsics::KinectDefault() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = 525.0;
  k.fy_px = 525.0;
  k.cx_px = 319.5;
  k.cy_px = 239.5;
  return k;
}

double TofParameters::UnambiguousRangeM() const {
  return kSpeedOfLight / (2.0 * modulation_frequency_hz);
}

std::string TofParameters::Validate() const {
  std::string e = intrinsics.Validate();
  if (!e.empty()) return "intrinsics: " + e;
  if (!(modulation_frequency_hz > 0)) return "modulation_frequency_hz must be positive";
  if (!(depth_scale_per_m > 0)) return "depth_scale_per_m must be positive";
  if (!(min_range_m >= 0) || !(max_range_m > min_range_m)) {
    return "need 0 <= min_range_m < max_range_m";
  }
  if (!(rate_hz > 0)) return "rate_hz must be positive";
  if (!std::isfinite(amplitude_threshold)) return "amplitude_threshold must be finite";
  return "";
}

std::string ColorCameraParameters::Validate() const {
  std::string e = intrinsics.Validate();
  if (!e.empty()) return "intrinsics: " + e;
  if (!(rate_hz > 0)) return "rate_hz must be positive";
  return "";
}

double WheelParameters::MetresPerTickLeft() const {
  return 2.0 * M_PI * left_wheel_radius_m / ticks_per_revolution;
}
double WheelParameters::MetresPerTickRight() const {
  return 2.0 * M_PI * right_wheel_radius_m / ticks_per_revolution;
}

std::string WheelParameters::Validate() const {
  if (!(ticks_per_revolution > 0)) return "ticks_per_revolution must be positive";
  if (!std::isfinite(ticks_per_revolution)) return "ticks_per_revolution must be finite";
  if (!(left_wheel_radius_m > 0) || !(right_wheel_radius_m > 0)) {
    return "wheel radii must be positive";
  }
  if (!(track_width_m > 0)) return "track_width_m must be positive";
  if (model == WheelModelType::kAckermann && !(wheelbase_m > 0)) {
    return "wheelbase_m must be positive for the ackermann model";
  }
  if (!(rate_hz > 0)) return "rate_hz must be positive";
  if (!(noise_fraction >= 0) || !(steering_noise_rad >= 0)) return "noise must be >= 0";
  if (counter_bits < 8 || counter_bits > 64) return "counter_bits must be in 8..64";
  if (!(max_wheel_speed_mps > 0) || !std::isfinite(max_wheel_speed_mps)) {
    return "max_wheel_speed_mps must be positive and finite";
  }
  return "";
}

std::string ToString(WheelModelType t) {
  return t == WheelModelType::kAckermann ? "ackermann" : "differential";
}

bool ParseWheelModelType(const std::string& s, WheelModelType* out) {
  if (s == "differential") {
    *out = WheelModelType::kDifferential;
    return true;
  }
  if (s == "ackermann") {
    *out = WheelModelType::kAckermann;
    return true;
  }
  return false;
}

std::string RunConfig::Validate() const {
  std::string e = tof.Validate();
  if (!e.empty()) return "tof." + e;
  if (has_rgb) {
    e = rgb.Validate();
    if (!e.empty()) return "rgb." + e;
  }
  if (has_wheels) {
    e = wheels.Validate();
    if (!e.empty()) return "wheels." + e;
  }
  return "";
}

}  // namespace tofslam
