// odometry_increments.txt (datasets/README.md): an odometry that reports motion instead of ticks
// (nav_msgs/Odometry, a visual or laser odometry), as the base's motion between consecutive
// readings: "stamp dx dy dz qx qy qz qw [var_x var_y var_z var_roll var_pitch var_yaw]". The first
// line is the first reading's pose; the variances are those of the increment (tangent of the
// later base, sensors/geometry.h order), all zero or absent when the source gave none.
#pragma once

#include <string>
#include <vector>

#include "sensors/measurements.h"

namespace tofslam {

// One line (no newline), every number with round-trip precision.
std::string FormatOdometryIncrementLine(double stamp, const Eigen::Isometry3d& T_prev_curr,
                                        const Matrix6d& increment_covariance);

// Reads the file and composes the increments into poses. Throws InputError naming file, line and
// field: a count other than 8 or 14, a non-finite number, a quaternion not of unit norm within
// 1e-3, a negative variance, a stamp that does not increase, or an empty file.
std::vector<OdometryPoseSample> ReadOdometryIncrements(const std::string& path);

}  // namespace tofslam
