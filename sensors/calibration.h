// Calibration and sensor parameters of a run (what run.yaml holds). Plain structs with in-class
// defaults; units are in every field name. Validate() returns an empty string or what is wrong.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace tofslam {

// Speed of light, m/s.
constexpr double kSpeedOfLight = 299792458.0;

// Pinhole intrinsics with Brown-Conrady distortion (OpenCV order k1 k2 p1 p2 k3).
// Validate() accepts physically plausible cameras only: sides up to kMaxImageSidePx, a field of
// view in [kMinFovDeg, kMaxFovDeg] both ways, the principal point inside the image.
struct CameraIntrinsics {
  static constexpr int kMaxImageSidePx = 16384;
  static constexpr double kMinFovDeg = 1.0;
  static constexpr double kMaxFovDeg = 175.0;

  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};

  std::string Validate() const;
  bool HasDistortion() const;
  // Horizontal / vertical field of view, radians (undistorted pinhole).
  double HorizontalFovRad() const;
  double VerticalFovRad() const;
  // Kinect v1 defaults used for TUM RGB-D folders (fr1: fx 525, cx 319.5, cy 239.5).
  static CameraIntrinsics KinectDefault();
};

// Time-of-flight (PMD) camera parameters. Depth from phase, eq. (1): d = c * phi / (4 pi f_mod).
struct TofParameters {
  CameraIntrinsics intrinsics;
  double modulation_frequency_hz = 20.0e6;
  double depth_scale_per_m = 1000.0;  // PNG value per metre (1000: millimetres)
  double amplitude_threshold = 0.0;   // pixels with amplitude below this are invalid
  double min_range_m = 0.1;
  double max_range_m = 7.5;
  double rate_hz = 20.0;  // nominal frame rate

  // Unambiguous range c / (2 f_mod): 7.49 m at 20 MHz.
  double UnambiguousRangeM() const;
  std::string Validate() const;
};

struct ColorCameraParameters {
  CameraIntrinsics intrinsics;
  double rate_hz = 15.0;
  std::string Validate() const;
};

enum class WheelModelType { kDifferential, kAckermann };

// Wheel encoders and kinematics. For Ackermann (car-like) robots the encoders sit on the rear
// wheels and the front wheels are steered by steering_rad (the virtual centre wheel's angle).
struct WheelParameters {
  WheelModelType model = WheelModelType::kDifferential;
  double ticks_per_revolution = 1024.0;
  double left_wheel_radius_m = 0.1;
  double right_wheel_radius_m = 0.1;
  double track_width_m = 0.5;  // distance between the left and right (encoder) wheels
  double wheelbase_m = 0.0;    // rear axle to front axle (Ackermann only)
  double rate_hz = 100.0;      // nominal encoder sample rate
  // Noise model: the standard deviation of each wheel's travelled distance is
  // noise_fraction * |distance| (+ a floor), i.e. variance proportional to distance (see odometry).
  double noise_fraction = 0.02;
  // Standard deviation of one steering reading (white; frontend/wheel_odometry.h), rad.
  double steering_noise_rad = 0.005;
  // Width of the encoder boards' tick counters: 16 or 32 for counters that wrap around (their
  // ticks are unwrapped, sensors/encoder_ticks.h), 64 for counters that never do.
  int counter_bits = 64;
  // Fastest a wheel can turn (rim speed, m/s); a tick jump beyond it is a glitch and rejected.
  double max_wheel_speed_mps = 10.0;

  double MetresPerTickLeft() const;
  double MetresPerTickRight() const;
  std::string Validate() const;
};

std::string ToString(WheelModelType t);
bool ParseWheelModelType(const std::string& s, WheelModelType* out);

// Which frame the run's groundtruth.txt describes.
enum class GroundTruthFrame { kBase, kCamera };

// Everything a run directory's run.yaml describes.
struct RunConfig {
  std::string name = "run";
  GroundTruthFrame groundtruth_frame = GroundTruthFrame::kBase;
  TofParameters tof;
  bool has_rgb = false;
  ColorCameraParameters rgb;
  bool has_wheels = false;
  WheelParameters wheels;
  // Not a run.yaml key: set by the run reader when the run has odometry_increments.txt (reported
  // odometry instead of, or besides, wheel ticks).
  bool has_odometry_increments = false;
  Eigen::Isometry3d T_base_cam = Eigen::Isometry3d::Identity();  // ToF camera in the robot base
  Eigen::Isometry3d T_cam_rgb = Eigen::Isometry3d::Identity();   // colour camera in the ToF frame

  std::string Validate() const;
};

}  // namespace tofslam
