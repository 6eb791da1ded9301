// Robot-camera calibration (paper section 2, eqs. 2-3): the rotation R_base_cam from two
// directions measured in the ToF frame while the robot drives straight at zero steering:
//   z_base (in cam) = the floor's normal, from a RANSAC plane in every depth frame;
//   x_base (in cam) = the direction of the camera's own motion, from a fixed object (an AprilTag
//                     landmark, posed from the ToF data) tracked over the drive: it moves by
//                     -motion in the camera frame;
//   y_base = z_base x x_base (eq. 3).  The translation stays the mechanical one of run.yaml.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "frontend/plane_ransac.h"
#include "sensors/io/run_reader.h"

namespace tofslam::frontend {

struct RobotCameraCalibrationConfig {
  int frame_step = 2;                 // use every n-th depth frame
  double max_floor_angle_deg = 25.0;  // floor normal vs the nominal base z
  PlaneRansacConfig ransac;           // floor plane (2 cm inliers)
  int min_floor_inliers = 200;
  double min_track_length_m = 0.5;  // the tag must be followed over at least this
  std::string Validate() const;
};

struct RobotCameraCalibrationResult {
  bool ok = false;
  std::string reason;
  Eigen::Isometry3d T_base_cam = Eigen::Isometry3d::Identity();
  Eigen::Vector3d z_base_in_cam = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d x_base_in_cam = Eigen::Vector3d::UnitX();
  int floor_frames = 0;
  double floor_rms_m = 0.0;              // mean RMS of the floor planes
  double floor_normal_spread_deg = 0.0;  // RMS angle of the per-frame normals to their mean
  int track_points = 0;
  double track_length_m = 0.0;
  double track_line_rms_m = 0.0;  // RMS distance of the tag positions from the fitted line
  double x_z_angle_deg = 0.0;     // angle between measured x and z (90 ideally)
};

RobotCameraCalibrationResult CalibrateRobotCamera(const RunReader& run,
                                                  const RobotCameraCalibrationConfig& config);

}  // namespace tofslam::frontend
