// Stamped sensor measurements (what sources emit) and the per-keyframe measurements the frontend
// hands to the estimator. Stamps are seconds; poses are Eigen::Isometry3d; 6x6 information
// matrices use the tangent order of sensors/geometry.h ([δp, δθ], right perturbation).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sensors/geometry.h"
#include "sensors/image.h"

namespace tofslam {

// One raw wheel-encoder reading: cumulative ticks of the left and right (rear) wheels, and for
// Ackermann robots the steering angle in radians (positive = turning left).
struct EncoderSample {
  double stamp = 0.0;
  int64_t left_ticks = 0;
  int64_t right_ticks = 0;
  bool has_steering = false;
  double steering_rad = 0.0;
};

// One reading of an odometry that reports poses instead of ticks (nav_msgs/Odometry; a run's
// odometry_increments.txt composed from its first line): the pose of the base in the odometry's
// own frame, and the covariance of the increment since the previous reading (tangent of the base
// at this stamp). An all-zero covariance means the source gave none (a configured model is used).
struct OdometryPoseSample {
  double stamp = 0.0;
  Eigen::Isometry3d T_odom_base = Eigen::Isometry3d::Identity();
  Matrix6d increment_covariance = Matrix6d::Zero();
};

// One ToF frame: depth in PNG units (metres = value / depth_scale_per_m, 0 = invalid) and the
// optional amplitude image of the same size.
struct DepthFrame {
  double stamp = 0.0;
  ImageU16 depth;
  ImageU16 amplitude;  // empty when the run has none
};

struct ColorImage {
  double stamp = 0.0;
  ImageRgb8 image;
};

// A relative pose between two keyframes of the robot base: T_a_b maps points of keyframe b's base
// frame into keyframe a's (a is the earlier keyframe). Information is in b's tangent space.
struct RelativePoseMeasurement {
  Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();
  Matrix6d information = Matrix6d::Identity();
  // Odometry only: the first-order effect of its calibration offsets (constant over a run), one
  // prior sigma per column: T_true = T_a_b Exp(calibration_jacobian c), c ~ N(0, I).
  // `information` treats them as noise of this measurement alone; `information_given_calibration`
  // leaves them out, for estimators that estimate c (the window and the global graph).
  Eigen::Matrix<double, 6, 3> calibration_jacobian = Eigen::Matrix<double, 6, 3>::Zero();
  Matrix6d information_given_calibration = Matrix6d::Zero();
  bool HasCalibration() const { return !calibration_jacobian.isZero(0.0); }
};

// An AprilTag seen from the ToF camera: T_cam_tag with its 6x6 information (tangent of the tag
// frame), the tag id and family.
struct LandmarkObservation {
  int tag_id = -1;
  Eigen::Isometry3d T_cam_tag = Eigen::Isometry3d::Identity();
  Matrix6d information = Matrix6d::Identity();
  std::string source;  // "rgb" or "amplitude", for reports
};

// A planar range-bearing sighting of a point landmark (MR.CLAM-style robots), in the base frame.
struct RangeBearingObservation {
  int landmark_id = -1;
  double range_m = 0.0;
  double bearing_rad = 0.0;
  double sigma_range_m = 0.1;
  double sigma_bearing_rad = 0.05;
};

// Everything the frontend measured for one keyframe. The relative measurements connect this
// keyframe to the previous one (absent for the first keyframe or when the sensor failed).
struct KeyframeMeasurements {
  int64_t keyframe_id = 0;
  double stamp = 0.0;
  std::optional<RelativePoseMeasurement> odometry;  // wheel encoders, T_prev_curr of the base
  std::optional<RelativePoseMeasurement> icp;  // ICP, already expressed for the base: T_prev_curr
  std::vector<LandmarkObservation> landmarks;
  std::vector<RangeBearingObservation> range_bearing;
};

}  // namespace tofslam
